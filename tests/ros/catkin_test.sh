#!/usr/bin/env bash
# calib in a catkin workspace (docs/ros.md): src/calib and the downstream package
# examples/hand_eye_calibration, built by catkin_make; then `rosrun calib calib_camera --help`
# and the downstream node on data/calibration.txt, with its own roscore on 127.0.0.1, print
# what calib_handeye prints. Usage: catkin_test.sh SOURCE_DIR CALIB_HANDEYE
set -euo pipefail
source_dir="$1"
handeye="$2"
work="$(mktemp -d)"
roscore_pid=""
cleanup() {
  if [[ -n "$roscore_pid" ]]; then kill "$roscore_pid" 2>/dev/null || true; wait "$roscore_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "catkin_test: $*" >&2; exit 1; }

mkdir -p "$work/ws/src"
ln -s "$source_dir" "$work/ws/src/calib"
ln -s "$source_dir/examples/hand_eye_calibration" "$work/ws/src/hand_eye_calibration"
# (catkin does not look for packages inside a package: the example in calib/examples is
# found through its own link only.)
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  # Paths relative to the workspace, so that the next run's (another temporary folder) hit.
  export CCACHE_BASEDIR="$work/ws"
fi
cd "$work/ws"
# Only the targets the test runs (catkin_make passes them to make): the rest of calib is
# the Release build's.
catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" \
  -j2 calib_camera hand_eye_calibration_node >"$work/catkin.log" 2>&1 ||
  fail "catkin_make failed: $(tail -n 30 "$work/catkin.log")"
[[ -x devel/lib/calib/calib_camera ]] || fail "no devel/lib/calib/calib_camera"

set +u
# shellcheck disable=SC1091
source devel/setup.bash
set -u
rosrun calib calib_camera --help >"$work/help.txt" 2>&1 || true
grep -q -- "--images" "$work/help.txt" || fail "rosrun calib calib_camera --help: $(head -n 5 "$work/help.txt")"

# A roscore of our own on a free port of 127.0.0.1.
port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOSTNAME=127.0.0.1 ROS_IP=127.0.0.1
export ROS_LOG_DIR="$work/log" ROS_HOME="$work/ros_home"
roscore -p "$port" >"$work/roscore.log" 2>&1 &
roscore_pid=$!
for _ in $(seq 1 100); do
  rosparam list >/dev/null 2>&1 && break
  sleep 0.2
done
rosparam list >/dev/null 2>&1 || fail "roscore did not start: $(tail -n 10 "$work/roscore.log")"

got="$(rosrun hand_eye_calibration hand_eye_calibration_node \
  _calibration_file:="$source_dir/data/calibration.txt" 2>"$work/node.err")" ||
  fail "the node failed: $(cat "$work/node.err")"
(cd "$source_dir" && "$handeye" --mode=points --input=data/calibration.txt >"$work/app.txt")
expected="$(head -n 5 "$work/app.txt")"
[[ "$got" == "$expected" ]] || fail "the node printed
$got
calib_handeye printed
$expected"
echo "catkin workspace: ok"
