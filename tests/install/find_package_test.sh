#!/usr/bin/env bash
# The installed CMake package: `cmake --install` into a temporary prefix, then a project of
# its own (tests/install/consumer) finds it with find_package(calib), links
# calib::registration, and prints the same robot_from_camera for data/calibration.txt as
# the installed calib_handeye. Usage: find_package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build_dir="$1"
source_dir="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "find_package_test: $*" >&2; exit 1; }

cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$source_dir/tests/install/consumer" -B "$work/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" "${launcher[@]}" >"$work/configure.log" 2>&1 ||
  fail "configure failed: $(tail -n 20 "$work/configure.log")"
cmake --build "$work/build" -j 2 >"$work/build.log" 2>&1 ||
  fail "build failed: $(tail -n 20 "$work/build.log")"
cd "$source_dir"
"$work/prefix/bin/calib_handeye" --mode=points --input=data/calibration.txt >"$work/app.txt"
expected="$(head -n 4 "$work/app.txt")"
got="$("$work/build/consumer" data/calibration.txt)"
[[ "$got" == "$expected" ]] || fail "consumer printed
$got
calib_handeye printed
$expected"
echo "find_package(calib): ok"
