// calib_synth: synthetic data with known ground truth, for demos, tests and
// benchmarks.
// --kind=point_pairs writes a calibration.txt and its ground truth
// (docs/handeye.md).
// --kind=board_images writes rendered chessboard views of a camera with known
// intrinsics, their poses and true corners, and optionally a video
// (docs/formats.md, "Synthetic board images").
// --kind=thermal_frames writes RGB + depth + thermal triplets of a heated
// chessboard seen by an RGB-D camera and a thermal camera of known intrinsics
// and thermal_from_rgb, with the lab's text files of the truth
// (docs/formats.md, "Synthetic thermal frames").
// --kind=robot_motions writes hand-eye stations (robot and camera poses) of
// known X and Y, optionally with a board image per station (docs/formats.md,
// "Synthetic robot motions").
// --kind=clouds writes a source and a target point cloud of one shape and
// their true target_from_source, for calib_register (docs/formats.md,
// "Synthetic point clouds").
//
// main() parses the command line, checks the flags every kind shares (--kind,
// --out_dir) and runs the kind through kKinds; each kind is a file of
// apps/calib_synth/.

#include "apps/app_util.h"
#include "apps/calib_synth/synth_kinds.h"

#include <gflags/gflags.h>

#include <exception>
#include <iterator>
#include <string>

DEFINE_string(kind,
              "point_pairs",
              "What to make: point_pairs (a calibration.txt for "
              "calib_handeye), board_images (rendered chessboard views "
              "for calib_camera), thermal_frames (RGB + depth + thermal "
              "triplets for calib_thermal), robot_motions (robot and "
              "camera poses of hand-eye stations) or clouds (a source and a "
              "target point cloud for calib_register).");
DEFINE_string(out_dir,
              "",
              "Folder to write into (created if needed). Required.");
DEFINE_int32(num_pairs, 40, "Number of point pairs.");
DEFINE_double(noise_m,
              0.001,
              "1-sigma Gaussian noise added to each camera coordinate (m). "
              "clouds: to every coordinate of every point of both clouds "
              "(0 to 1).");
DEFINE_double(outlier_fraction,
              0.1,
              "Fraction of pairs given a gross error (0 to 1). clouds: "
              "fraction of each cloud replaced by points uniform in its "
              "bounding box grown by 20 % of its diagonal on each side (0 to "
              "0.99), 0 when not given.");
DEFINE_double(outlier_min_m, 0.02, "Smallest gross error (m).");
DEFINE_double(outlier_max_m, 0.10, "Largest gross error (m).");
DEFINE_string(truth,
              "",
              "Ground-truth robot_from_camera as x,y,z,qx,qy,qz,qw (m, "
              "quaternion) or x,y,z,rx,ry,rz (m, rotation vector in "
              "degrees); empty = the lab's example matrix. clouds: the "
              "target_from_source, the same forms; empty = 20 deg about "
              "(1,2,3), translation (0.08,-0.05,0.06) m.");
DEFINE_uint64(
    seed,
    1,
    "Seed of the random generator: the same seed gives the same files.");

// --kind=board_images.
DEFINE_int32(num_views,
             20,
             "board_images: number of views (1 to 1000). thermal_frames: "
             "number of frames (1 to 1000), 6 when not given.");
DEFINE_string(model,
              "radtan5",
              "board_images: camera model: pinhole, radtan5, rational8, "
              "kannala_brandt4 or double_sphere.");
DEFINE_string(intrinsics,
              "",
              "board_images: the model's parameters as a comma list in the "
              "model's order (fx,fy,cx,cy, then the distortion in OpenCV's "
              "order). Empty = a 640x480 camera with fx=fy=520, cx=319.5, "
              "cy=239.5 and radtan5: k1=-0.25 k2=0.08; rational8: k1=-0.1 "
              "k2=0.02 k4=0.15; kannala_brandt4: fx=fy=360 "
              "k1..k4=-0.02,0.01,-0.005,0.001; double_sphere: fx=fy=250 "
              "xi=-0.2 alpha=0.6; pinhole: none. For another "
              "--image_size the default focal lengths scale with the width "
              "and the centre is the image's middle.");
DEFINE_string(image_size, "640x480", "board_images: image size WxH (px).");
DEFINE_string(board,
              "chessboard:9x6:0.025",
              "board_images: the board, chessboard:COLSxROWS:SQUARE_M (inner "
              "corners, square side in metres). thermal_frames: the same, "
              "the lab's chessboard:6x5:0.0205 when not given.");
DEFINE_double(noise,
              2.0,
              "board_images: 1-sigma Gaussian image noise (grey levels of "
              "0..255). thermal_frames: the same, in the RGB and the thermal "
              "image.");
DEFINE_double(blur_px,
              0.5,
              "board_images: sigma of the Gaussian blur (px); 0 = none. "
              "thermal_frames: the same, of the RGB image.");
DEFINE_int32(supersampling,
             4,
             "board_images, thermal_frames: anti-aliasing, subsamples per "
             "pixel along each axis (1 to 16).");
DEFINE_string(video,
              "",
              "board_images: also write the views as an MJPG .avi video, with "
              "the board held still at each view and moving between views "
              "(some moves fast); empty = no video.");
DEFINE_int32(video_fps, 15, "board_images: frame rate of --video.");

// --kind=thermal_frames (also --num_views, --seed, --board, --noise,
// --blur_px, --supersampling; --model, --intrinsics, --image_size and --video
// are refused: the rig is DefaultThermalRig()).
DEFINE_double(thermal_blur_px,
              1.0,
              "thermal_frames: sigma of the Gaussian blur of the thermal image "
              "(px); 0 = none.");
DEFINE_double(depth_noise_m,
              0.0005,
              "thermal_frames: 1-sigma Gaussian noise of the depth (m, before "
              "rounding to millimetres; 0 to 0.1, default 0.5 mm).");
DEFINE_int32(depth_holes_at_corners,
             1,
             "thermal_frames: per frame, this many zero-depth discs (radius "
             "0.3 squares) centred on random inner corners (0 to "
             "cols*rows).");
DEFINE_double(depth_hole_fraction,
              0.02,
              "thermal_frames: random zero-depth blobs (radius 0.6 squares) "
              "on the board, their summed area this fraction of the board's "
              "(0 to 1).");
DEFINE_double(depth_background_m,
              0.8,
              "thermal_frames: depth (m) of a wall behind the board, 0.62 to "
              "60 (default 0.8 m); 0 = no depth off the board.");

// --kind=robot_motions (also --seed, --out_dir; with --board_images also
// --model, --intrinsics, --image_size, --board, --noise, --blur_px,
// --supersampling).
DEFINE_string(setup,
              "eye_in_hand",
              "robot_motions: eye_in_hand (camera on the gripper) or "
              "eye_to_hand (camera fixed, target on the gripper).");
DEFINE_string(motion,
              "general",
              "robot_motions: general (rotations about varied axes), "
              "single_axis (all about the gripper z: degenerate) or "
              "pure_translation (one orientation: degenerate).");
DEFINE_int32(num_stations,
             20,
             "robot_motions: number of stations (1 to 10000).");
DEFINE_double(rotation_noise_deg,
              0.1,
              "robot_motions: 1-sigma noise of each rotation-vector component "
              "of the camera poses (deg, 0 to 10).");
DEFINE_double(translation_noise_m,
              0.001,
              "robot_motions: 1-sigma noise of each translation component of "
              "the camera poses (m, 0 to 1).");
DEFINE_double(robot_rotation_noise_deg,
              0.0,
              "robot_motions: the same as --rotation_noise_deg for the robot "
              "poses.");
DEFINE_double(robot_translation_noise_m,
              0.0,
              "robot_motions: the same as --translation_noise_m for the robot "
              "poses.");
DEFINE_double(corrupted_fraction,
              0.0,
              "robot_motions: fraction of stations (0 to 1) whose camera pose "
              "gets a gross error (5-20 deg, 30-100 mm).");
DEFINE_bool(board_images,
            false,
            "robot_motions: also render the board seen at each station "
            "(images/station_NNN.png), the camera's ost.yaml and a robot-only "
            "robot_poses.txt.");

// --kind=clouds (also --noise_m, --outlier_fraction, --truth, --seed,
// --out_dir).
DEFINE_string(shape,
              "structured",
              "clouds: structured (a 1 m x 0.6 m height field with bumps, a "
              "ridge, a box and a half ball: all six directions constrained), "
              "plane (1 m x 0.8 m: three directions free) or cylinder "
              "(radius 0.2 m, length 1 m: two directions free).");
DEFINE_int32(num_points,
             20000,
             "clouds: points sampled on the shape for each cloud, before the "
             "overlap cut (1 to 10000000).");
DEFINE_double(overlap,
              1.0,
              "clouds: fraction of the shape's area seen by both clouds (0 to "
              "1, 0 excluded): the target keeps the low-x (1 + overlap) / 2 "
              "of it, the source the high-x (1 + overlap) / 2.");
DEFINE_bool(paired,
            false,
            "clouds: the same samples in both clouds, point i of the source "
            "corresponding to point i of the target (needs --overlap=1).");
DEFINE_double(scale,
              1.0,
              "clouds: every length of the shape multiplied by this (0 to "
              "1000, 0 excluded).");
DEFINE_string(format,
              "ply",
              "clouds: file format of source and target: ply or xyz.");
DEFINE_bool(binary,
            false,
            "clouds: binary little-endian PLY instead of ASCII (with "
            "--format=ply).");

namespace calib {
namespace {

// --kind: its name, what it runs, and its part of --help; in the order --help
// and the --kind error list them.
struct SynthKind {
  const char* name;
  int (*run)();
  const char* usage;
};

const SynthKind kKinds[] = {
    {"point_pairs", synth::RunPointPairs, synth::kPointPairsUsage},
    {"board_images", synth::RunBoardImages, synth::kBoardImagesUsage},
    {"thermal_frames", synth::RunThermalFrames, synth::kThermalFramesUsage},
    {"robot_motions", synth::RunRobotMotions, synth::kRobotMotionsUsage},
    {"clouds", synth::RunClouds, synth::kCloudsUsage},
};

int Run(int argc, char** argv) {
  std::string usage;
  std::string names;  // "a, b, c or d"
  const int num_kinds = static_cast<int>(std::size(kKinds));
  for (int i = 0; i < num_kinds; ++i) {
    usage += std::string(i > 0 ? "\n" : "") + kKinds[i].usage;
    names += std::string(i == 0              ? ""
                         : i + 1 < num_kinds ? ", "
                                             : " or ") +
             kKinds[i].name;
  }
  ParseAppCommandLine(usage, &argc, &argv);
  for (const SynthKind& kind : kKinds) {
    if (FLAGS_kind != kind.name) continue;
    if (FLAGS_out_dir.empty())
      return Fail(kExitUsageError, "--out_dir is required");
    // Before any rendering: a folder that cannot take files fails now.
    if (const int status = CheckOutDirWritable("--out_dir", FLAGS_out_dir))
      return status;
    return kind.run();
  }
  return Fail(kExitUsageError,
              "--kind must be " + names + ", got '" + FLAGS_kind + "'");
}

}  // namespace
}  // namespace calib

int main(int argc, char** argv) {
  // OpenCV's encoders are the only code here that throws (DESIGN.md: catch in
  // main only).
  try {
    return calib::Run(argc, argv);
  } catch (const std::exception& e) {
    return calib::Fail(calib::kExitDataError,
                       std::string("unexpected error: ") + e.what());
  }
}
