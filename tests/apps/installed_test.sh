#!/usr/bin/env bash
# End-to-end on the INSTALLED apps: `cmake --install` into a temporary prefix, then run
# calib_synth and calib_handeye from there as a user would (working folder = the source tree,
# so data/ is found). Usage: installed_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build_dir="$1"
source_dir="$2"
prefix="$(mktemp -d)"
trap 'rm -rf "$prefix"' EXIT
fail() { echo "installed_test: $*" >&2; exit 1; }

cmake --install "$build_dir" --prefix "$prefix" >/dev/null
for app in calib_camera calib_handeye calib_register calib_synth calib_thermal; do
  [[ -x "$prefix/bin/$app" ]] || fail "$app was not installed to $prefix/bin"
done
cd "$source_dir"

# The sample: the matrix first (the README shows it), its direction in words.
out="$("$prefix/bin/calib_handeye" --mode=points --input=data/calibration.txt)"
first="$(head -n 1 <<<"$out")"
[[ "$first" == "[[ 0.005227"*" 0.46042"*"]," ]] || fail "unexpected first line: $first"
grep -qx "p_in_robot = robot_from_camera \* p_in_camera" <<<"$out" || fail "no direction line"
grep -q "data/calibration.txt:17 " <<<"$out" || fail "outlier at line 17 not listed"

# Bad usage and bad data: exit statuses 2 and 1, nothing on stdout.
set +e
"$prefix/bin/calib_handeye" --input=/nonexistent/calibration.txt >"$prefix/o.txt" 2>/dev/null
rc=$?
set -e
[[ $rc -eq 2 && ! -s "$prefix/o.txt" ]] || fail "missing input: exit $rc, expected 2 and no output"
printf '0 0 1 0 0 1\n1 0 1 1 0\n' >"$prefix/bad.txt"
set +e
"$prefix/bin/calib_handeye" --input="$prefix/bad.txt" --out_dir="$prefix/never" 2>"$prefix/e.txt" >/dev/null
rc=$?
set -e
[[ $rc -eq 1 ]] || fail "malformed line: exit $rc, expected 1"
grep -q "bad.txt:2:" "$prefix/e.txt" || fail "message does not name the line: $(cat "$prefix/e.txt")"
[[ ! -e "$prefix/never" ]] || fail "output written on failure"

# A synthetic set made and solved by the installed apps, with every output file.
"$prefix/bin/calib_synth" --kind=point_pairs --out_dir="$prefix/synth" >/dev/null
"$prefix/bin/calib_handeye" --input="$prefix/synth/calibration.txt" --out_dir="$prefix/out" >/dev/null
for f in handeye.yaml report.json report.html; do
  [[ -s "$prefix/out/$f" ]] || fail "$f not written"
done

# Camera intrinsics from rendered images, by the installed apps.
"$prefix/bin/calib_synth" --kind=board_images --num_views=6 --seed=5 --out_dir="$prefix/views" >/dev/null
"$prefix/bin/calib_camera" --images="$prefix/views" --board=chessboard:9x6:0.025 \
  --out_dir="$prefix/camera" >"$prefix/camera.txt" 2>/dev/null || fail "calib_camera failed"
for f in ost.yaml camera.yaml report.json report.html uncertainty.png; do
  [[ -s "$prefix/camera/$f" ]] || fail "calib_camera: $f not written"
done
grep -q "^distortion_model: plumb_bob$" "$prefix/camera/ost.yaml" || fail "ost.yaml: no plumb_bob model"

# Thermal-to-RGB from rendered frames, by the installed apps (3 frames: Zhang's seed).
"$prefix/bin/calib_synth" --kind=thermal_frames --num_views=3 --seed=5 --supersampling=1 \
  --out_dir="$prefix/tf" >/dev/null
"$prefix/bin/calib_thermal" --rgb_intrinsics="$prefix/tf/rgb_intrinsic.txt" \
  --frames_list="$prefix/tf/frames.txt" --board=chessboard:6x5:0.0205 \
  --ground_truth="$prefix/tf/camera_model_truth.txt" --out_dir="$prefix/thermal" \
  >"$prefix/thermal.txt" 2>/dev/null || fail "calib_thermal failed"
for f in camera_model.txt thermal.yaml thermal_to_rgb.png combined.png report.json report.html; do
  [[ -s "$prefix/thermal/$f" ]] || fail "calib_thermal: $f not written"
done
grep -q "^quaternion: \[" "$prefix/thermal/camera_model.txt" || fail "camera_model.txt: no quaternion line"
# Every pose component within 4 of its reported sigmas of the truth.
truth_line="$(grep '^against the ground truth' "$prefix/thermal.txt")" || fail "calib_thermal: no ground-truth line"
sigmas="$(sed -n 's/.*per axis in sigmas: \([^)]*\)).*/\1/p' <<<"$truth_line")"
[[ -n "$sigmas" ]] || fail "calib_thermal: no sigmas in: $truth_line"
for s in $sigmas; do
  awk -v s="$s" 'BEGIN { exit !(s < 4 && s > -4) }' || fail "calib_thermal: $s sigma off the truth: $truth_line"
done
# Hand-eye from robot and camera poses (the bundled stations), by the installed app: the
# camera's 4x4 first, both corrupted stations flagged by line.
"$prefix/bin/calib_handeye" --mode=axxb --input=data/handeye_poses/poses.txt \
  --out_dir="$prefix/axxb" >"$prefix/axxb.txt" || fail "calib_handeye --mode=axxb failed"
first="$(head -n 1 "$prefix/axxb.txt")"
[[ "$first" == "[[ 0.86568"*"]," ]] || fail "axxb: unexpected first line: $first"
grep -q "^p_in_gripper = gripper_from_camera \* p_in_camera" "$prefix/axxb.txt" || fail "axxb: no direction line"
for line in 7 24; do
  grep -q "data/handeye_poses/poses.txt:$line " "$prefix/axxb.txt" || fail "axxb: station at line $line not flagged"
done
for f in handeye.yaml report.json report.html station_residuals.png stations_3d.png; do
  [[ -s "$prefix/axxb/$f" ]] || fail "calib_handeye --mode=axxb: $f not written"
done
# Point clouds made and registered by the installed apps (2000 points: well under a second):
# the 4x4 first, its translation the default truth's (0.08, -0.05, 0.06) m within 2 mm (~10
# sigma), then its direction.
"$prefix/bin/calib_synth" --kind=clouds --num_points=2000 --out_dir="$prefix/clouds" >/dev/null
"$prefix/bin/calib_register" --source="$prefix/clouds/source.ply" --target="$prefix/clouds/target.ply" \
  >"$prefix/register.txt" 2>/dev/null || fail "calib_register failed"
[[ "$(sed -n 4p "$prefix/register.txt")" == " [ 0.00000000,  0.00000000,  0.00000000,  1.00000000]]" ]] ||
  fail "calib_register: no 4x4 printed first: $(head -n 5 "$prefix/register.txt")"
head -n 3 "$prefix/register.txt" | tr -d '[],' | awk 'BEGIN { split("0.08 -0.05 0.06", t, " ") }
  { if (NF != 4 || ($4 - t[NR]) > 0.002 || ($4 - t[NR]) < -0.002) exit 1 }' ||
  fail "calib_register: unexpected matrix: $(head -n 4 "$prefix/register.txt")"
[[ "$(sed -n 5p "$prefix/register.txt")" == "p_in_target = target_from_source * p_in_source" ]] ||
  fail "calib_register: no direction line"
echo "installed apps: ok"
