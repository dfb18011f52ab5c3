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
#include "apps/app_util.h"
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/geometry/rigid3.h"
#include "core/io/atomic_file.h"
#include "core/io/camera_yaml.h"
#include "core/io/corners_io.h"
#include "core/io/frame_list.h"
#include "core/io/lab_text.h"
#include "core/io/point_cloud_io.h"
#include "core/io/point_pairs_io.h"
#include "core/io/station_poses_io.h"
#include "core/io/text_parsing.h"
#include "core/io/transform_yaml.h"
#include "core/io/yaml_text.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/clouds.h"
#include "core/synthetic/point_pairs.h"
#include "core/synthetic/robot_motions.h"
#include "core/synthetic/thermal_frames.h"

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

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

constexpr char kUsage[] =
    "calib_synth --kind=point_pairs --out_dir=DIR [--num_pairs=40 "
    "--noise_m=0.001 ...]\n"
    "Writes DIR/calibration.txt (camera and robot points of known "
    "robot_from_camera, with noise\n"
    "and gross outliers) and DIR/calibration_ground_truth.yaml.\n"
    "calib_synth --kind=board_images --out_dir=DIR [--num_views=20 "
    "--model=radtan5 --video=FILE.avi ...]\n"
    "Writes DIR/view_000.png ... (rendered chessboard views), "
    "DIR/ground_truth.yaml (camera,\n"
    "board, poses) and DIR/corners_truth.vnl (true corners).\n"
    "calib_synth --kind=thermal_frames --out_dir=DIR [--num_views=6 "
    "--depth_noise_m=0.0005 ...]\n"
    "Writes DIR/rgb_0000.png, depth_0000.png (16-bit, mm), thermal_0000.png "
    "..., DIR/frames.txt,\n"
    "the lab's rgb_intrinsic.txt and thermal_intrinsic.txt, "
    "camera_model_truth.txt (true thermal\n"
    "intrinsics and thermal_from_rgb), ground_truth.yaml and the true "
    "corners.\n"
    "calib_synth --kind=robot_motions --out_dir=DIR [--setup=eye_in_hand "
    "--motion=general --num_stations=20\n"
    "--board_images ...]\n"
    "Writes DIR/poses.txt (noisy robot and camera poses of known X and Y), "
    "DIR/ground_truth.yaml\n"
    "and DIR/corrupted.txt; with --board_images also DIR/images/"
    "station_000.png ..., DIR/ost.yaml\n"
    "and DIR/robot_poses.txt.\n"
    "calib_synth --kind=clouds --out_dir=DIR [--shape=structured "
    "--num_points=20000 --overlap=1 --paired\n"
    "--noise_m=0.001 --outlier_fraction=0 --format=ply --binary ...]\n"
    "Writes DIR/source.ply and DIR/target.ply (or .xyz: point clouds of one "
    "shape, noisy, with\n"
    "outliers), DIR/ground_truth.yaml (the true target_from_source) and "
    "DIR/source_outliers.txt,\n"
    "DIR/target_outliers.txt (0-based indices of the outliers).";

// --truth: x,y,z,qx,qy,qz,qw (the quaternion normalised) or x,y,z,rx,ry,rz
// (a rotation vector in degrees). kExitSuccess, or the usage error printed.
int TruthFromFlag(Rigid3* truth) {
  std::vector<double> v;
  for (const std::string_view token : TokenizeNumericLine(FLAGS_truth)) {
    double value;
    if (!ParseFiniteDouble(token, &value)) {
      return Fail(kExitUsageError,
                  "--truth: '" + std::string(token) + "' is not a number");
    }
    v.push_back(value);
  }
  if (v.size() == 6) {
    constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
    *truth = Rigid3(QuaternionFromRotationVector(
                        Eigen::Vector3d(v[3], v[4], v[5]) * kDegToRad),
                    Eigen::Vector3d(v[0], v[1], v[2]));
    return kExitSuccess;
  }
  if (v.size() != 7) {
    return Fail(kExitUsageError,
                "--truth needs 7 numbers x,y,z,qx,qy,qz,qw (or 6: x,y,z and a "
                "rotation vector rx,ry,rz in degrees), got " +
                    std::to_string(v.size()));
  }
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(q.norm() > 1e-9))
    return Fail(kExitUsageError, "--truth: the quaternion is zero");
  *truth = Rigid3(q, Eigen::Vector3d(v[0], v[1], v[2]));
  return kExitSuccess;
}

int RunPointPairs() {
  if (FLAGS_out_dir.empty())
    return Fail(kExitUsageError, "--out_dir is required");
  if (FLAGS_num_pairs < 1)
    return Fail(kExitUsageError, "--num_pairs must be at least 1");
  if (FLAGS_num_pairs > 10000000)
    return Fail(kExitUsageError, "--num_pairs must be at most 10000000");
  if (!(FLAGS_noise_m >= 0.0 && FLAGS_noise_m <= 1.0))
    return Fail(kExitUsageError, "--noise_m must be between 0 and 1 metre");
  if (!(FLAGS_outlier_fraction >= 0.0 && FLAGS_outlier_fraction <= 1.0)) {
    return Fail(kExitUsageError, "--outlier_fraction must be between 0 and 1");
  }
  if (!(FLAGS_outlier_min_m >= 0.0 &&
        FLAGS_outlier_max_m >= FLAGS_outlier_min_m &&
        FLAGS_outlier_max_m <= 100.0)) {
    return Fail(kExitUsageError,
                "--outlier_min_m and --outlier_max_m must satisfy 0 <= min <= "
                "max <= 100 metres");
  }
  SyntheticPointPairsOptions options;
  options.num_pairs = FLAGS_num_pairs;
  if (!FLAGS_truth.empty()) {
    if (const int status = TruthFromFlag(&options.target_from_source);
        status != kExitSuccess) {
      return status;
    }
  }
  PointPairNoiseOptions noise;
  noise.noise_sigma_m = FLAGS_noise_m;
  noise.outlier_fraction = FLAGS_outlier_fraction;
  noise.outlier_min_m = FLAGS_outlier_min_m;
  noise.outlier_max_m = FLAGS_outlier_max_m;

  std::mt19937_64 rng(FLAGS_seed);
  PointPairs pairs = SynthesizePointPairs(options, &rng);
  std::vector<bool> is_outlier;
  SynthesizePointPairNoise(noise, &rng, &pairs, &is_outlier);

  std::ostringstream header;
  header
      << "calibration.txt made by calib_synth --kind=point_pairs --num_pairs="
      << FLAGS_num_pairs << " --noise_m=" << FLAGS_noise_m
      << " --outlier_fraction=" << FLAGS_outlier_fraction
      << " --outlier_min_m=" << FLAGS_outlier_min_m
      << " --outlier_max_m=" << FLAGS_outlier_max_m << " --seed=" << FLAGS_seed
      << (FLAGS_truth.empty() ? "" : " --truth=" + FLAGS_truth) << "\n"
      << "Columns: camera point (m), then the same point in the robot frame "
         "(m).\n"
      << "Ground truth: calibration_ground_truth.yaml next to this file.";
  // Write once to learn each pair's line, then name the outlier lines in the
  // header.
  std::string text = FormatPointPairs(
      pairs, header.str() + "\nGross outliers at lines: (below)");
  PointPairs reread;
  ParseError parse_error;
  if (!ParsePointPairs(text,
                       "calibration.txt",
                       PairColumns::kSourceFirst,
                       &reread,
                       &parse_error)) {
    return Fail(kExitDataError, "internal: " + parse_error.ToString());
  }
  std::string lines;
  for (int i = 0; i < pairs.size(); ++i) {
    if (is_outlier[i])
      lines +=
          (lines.empty() ? "" : " ") + std::to_string(reread.line_numbers[i]);
  }
  text = FormatPointPairs(pairs,
                          header.str() + "\nGross outliers at lines: " +
                              (lines.empty() ? "none" : lines));

  TransformRecord truth;
  truth.name = "robot_from_camera";
  truth.description =
      "p_in_robot = robot_from_camera * p_in_camera (ground truth)";
  truth.transform = options.target_from_source;

  AtomicFileSet files;
  const std::filesystem::path dir(FLAGS_out_dir);
  files.Add((dir / "calibration.txt").string(), text);
  files.Add((dir / "calibration_ground_truth.yaml").string(),
            TransformRecordsToYaml({truth}));
  std::string error;
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  std::cout << "wrote " << (dir / "calibration.txt").string() << " ("
            << pairs.size() << " pairs, "
            << std::count(is_outlier.begin(), is_outlier.end(), true)
            << " gross outliers at lines " << (lines.empty() ? "none" : lines)
            << ") and " << (dir / "calibration_ground_truth.yaml").string()
            << "\n";
  return kExitSuccess;
}

// ---- --kind=board_images ---------------------------------------------------

// The default intrinsics of --intrinsics for a 640x480 image, in model order
// (each model's kTypicalParams640x480).
std::vector<double> DefaultIntrinsics640x480(CameraModelType type) {
  return VisitCameraModel(type, [](auto model) {
    const auto& params = decltype(model)::kTypicalParams640x480;
    return std::vector<double>(params.begin(), params.end());
  });
}

// "WxH" with 16 <= W, H <= 8192.
bool ParseImageSize(const std::string& text, Eigen::Vector2i* size) {
  const size_t x = text.find('x');
  if (x == std::string::npos) return false;
  double w, h;
  if (!ParseFiniteDouble(std::string_view(text).substr(0, x), &w) ||
      !ParseFiniteDouble(std::string_view(text).substr(x + 1), &h)) {
    return false;
  }
  if (w != static_cast<int>(w) || h != static_cast<int>(h)) return false;
  if (!(w >= 16 && w <= 8192 && h >= 16 && h <= 8192)) return false;
  *size = Eigen::Vector2i(static_cast<int>(w), static_cast<int>(h));
  return true;
}

std::string FormatList(const double* values, size_t n) {
  std::string text = "[";
  for (size_t i = 0; i < n; ++i) {
    text += (i == 0 ? "" : ", ") + FormatDouble(values[i]);
  }
  return text + "]";
}

// The video of the views: each view held still for kStillFrames frames (fresh
// noise in each, as a camera would record it), then a move to the next view
// over a random number of in-between frames, with ease-in/ease-out
// (smoothstep) so the board starts and stops smoothly. A quarter of the moves
// take only kFastMoveFrames frames: those frames move fast, for testing frame
// selection (a selector should keep the still frames and reject the fast
// ones). *still_ranges gets the first and last frame index of each view.
constexpr int kStillFrames = 3;
constexpr int kFastMoveFrames = 1;
constexpr int kMinSlowMoveFrames = 5;
constexpr int kMaxSlowMoveFrames = 12;

bool RenderVideo(const BoardRenderer& renderer,
                 const std::vector<Rigid3>& views,
                 std::mt19937_64* rng,
                 cv::VideoWriter* writer,
                 int* num_frames,
                 std::vector<std::pair<int, int>>* still_ranges,
                 std::vector<int>* move_frames) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int> slow(kMinSlowMoveFrames,
                                          kMaxSlowMoveFrames);
  auto add_frame = [&](const Rigid3& pose) {
    cv::Mat gray = renderer.Render(pose, rng), bgr;
    cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    writer->write(bgr);
    ++*num_frames;
    return true;
  };
  for (size_t k = 0; k < views.size(); ++k) {
    const int first = *num_frames;
    for (int i = 0; i < kStillFrames; ++i) {
      if (!add_frame(views[k])) return false;
    }
    still_ranges->emplace_back(first, first + kStillFrames - 1);
    if (k + 1 == views.size()) break;
    const int moves = uniform(*rng) < 0.25 ? kFastMoveFrames : slow(*rng);
    move_frames->push_back(moves);
    for (int m = 1; m <= moves; ++m) {
      const double t = static_cast<double>(m) / (moves + 1);
      const double eased = t * t * (3.0 - 2.0 * t);
      if (!add_frame(InterpolatePose(views[k], views[k + 1], eased))) {
        return false;
      }
    }
  }
  return true;
}

std::string ViewName(int k) {
  char name[32];
  std::snprintf(name, sizeof(name), "view_%03d.png", k);
  return name;
}

// The camera of --model, --intrinsics and --image_size (board_images,
// robot_motions --board_images): kExitSuccess, or the status of Fail() after
// its message.
int CameraFromFlags(CameraSpec* camera) {
  const std::optional<CameraModelType> type =
      CameraModelTypeFromName(FLAGS_model);
  if (!type) {
    return Fail(kExitUsageError,
                "--model must be " + CameraModelNamesText() + ", got '" +
                    FLAGS_model + "'");
  }
  Eigen::Vector2i image_size;
  if (!ParseImageSize(FLAGS_image_size, &image_size)) {
    return Fail(kExitUsageError,
                "--image_size must be WxH with whole numbers from 16 to 8192, "
                "got '" +
                    FLAGS_image_size + "'");
  }
  std::vector<double> params;
  if (FLAGS_intrinsics.empty()) {
    // The 640x480 default scaled to the image: same field of view, centre in
    // the middle.
    params = DefaultIntrinsics640x480(*type);
    params[0] *= image_size.x() / 640.0;
    params[1] *= image_size.x() / 640.0;
    params[2] = (image_size.x() - 1) / 2.0;
    params[3] = (image_size.y() - 1) / 2.0;
  } else {
    for (const std::string_view token : TokenizeNumericLine(FLAGS_intrinsics)) {
      double value;
      if (!ParseFiniteDouble(token, &value)) {
        return Fail(
            kExitUsageError,
            "--intrinsics: '" + std::string(token) + "' is not a number");
      }
      params.push_back(value);
    }
    if (static_cast<int>(params.size()) != NumParams(*type)) {
      std::string names;
      for (const std::string& name : ParamNames(*type)) {
        names += (names.empty() ? "" : ",") + name;
      }
      return Fail(kExitUsageError,
                  "--intrinsics needs " + std::to_string(NumParams(*type)) +
                      " numbers for --model=" + FLAGS_model + " (" + names +
                      "), got " + std::to_string(params.size()));
    }
    if (!(params[0] > 0.0 && params[1] > 0.0)) {
      return Fail(kExitUsageError, "--intrinsics: fx and fy must be positive");
    }
  }
  camera->type = *type;
  camera->params = params;
  camera->image_size = image_size;
  return kExitSuccess;
}

int RunBoardImages() {
  if (FLAGS_out_dir.empty())
    return Fail(kExitUsageError, "--out_dir is required");
  if (FLAGS_num_views < 1 || FLAGS_num_views > 1000)
    return Fail(kExitUsageError, "--num_views must be between 1 and 1000");
  CameraSpec camera;
  if (const int status = CameraFromFlags(&camera); status != kExitSuccess)
    return status;
  const std::optional<CameraModelType> type = camera.type;
  const Eigen::Vector2i image_size = camera.image_size;
  const std::vector<double> params = camera.params;
  BoardSpec spec;
  std::string error;
  if (!ParseBoardSpec(FLAGS_board, &spec, &error))
    return Fail(kExitUsageError, "--board: " + error);
  if (spec.kind != BoardKind::kChessboard) {
    return Fail(kExitUsageError,
                "--board: only chessboard boards can be rendered, got '" +
                    FLAGS_board + "'");
  }
  if (!(FLAGS_noise >= 0.0 && FLAGS_noise <= 100.0))
    return Fail(kExitUsageError, "--noise must be between 0 and 100");
  if (!(FLAGS_blur_px >= 0.0 && FLAGS_blur_px <= 20.0))
    return Fail(kExitUsageError, "--blur_px must be between 0 and 20");
  if (FLAGS_supersampling < 1 || FLAGS_supersampling > 16)
    return Fail(kExitUsageError, "--supersampling must be between 1 and 16");
  if (!FLAGS_video.empty() &&
      std::filesystem::path(FLAGS_video).extension() != ".avi") {
    return Fail(kExitUsageError,
                "--video must name an .avi file, got '" + FLAGS_video + "'");
  }
  if (FLAGS_video_fps < 1 || FLAGS_video_fps > 240)
    return Fail(kExitUsageError, "--video_fps must be between 1 and 240");

  BoardImageOptions options;
  options.board.cols = spec.cols;
  options.board.rows = spec.rows;
  options.board.square_size_m = spec.square_m;
  options.supersampling = FLAGS_supersampling;
  options.blur_sigma_px = FLAGS_blur_px;
  options.noise_sigma = FLAGS_noise;
  CHECK(options.Check(&error)) << error;

  std::mt19937_64 rng(FLAGS_seed);
  RandomBoardPoseOptions pose_options;
  pose_options.num_poses = FLAGS_num_views;
  const std::optional<std::vector<Rigid3>> poses = RandomBoardPoses(
      *type, params, image_size, options.board, pose_options, &rng);
  if (!poses) {
    return Fail(kExitUsageError,
                "--board/--intrinsics/--image_size: cannot place the whole "
                "board in view of this camera (board too large, or the lens "
                "not invertible over the image)");
  }

  const BoardRenderer renderer(*type, params, image_size, options);
  const std::filesystem::path dir(FLAGS_out_dir);
  AtomicFileSet files;
  BoardDetections truth;
  for (int k = 0; k < FLAGS_num_views; ++k) {
    const cv::Mat image = renderer.Render((*poses)[k], &rng);
    std::vector<uchar> png;
    if (!cv::imencode(".png", image, png))
      return Fail(kExitDataError, "could not encode " + ViewName(k));
    files.Add((dir / ViewName(k)).string(),
              std::string(png.begin(), png.end()));
    ImageCorners corners;
    corners.filename = ViewName(k);
    std::vector<Eigen::Vector2d> pixels;
    CHECK(ProjectBoardCorners(
        *type, params, options.board, (*poses)[k], &pixels));
    for (const Eigen::Vector2d& pixel : pixels) {
      corners.corners.push_back(pixel);
      corners.weights.push_back(1.0);
    }
    truth.images.push_back(std::move(corners));
  }
  std::string corners_text;
  if (!FormatCorners(truth, spec.cols, spec.rows, &corners_text, &error))
    return Fail(kExitDataError, "internal: " + error);

  // The video, after the views, so that adding --video changes no view.
  std::vector<std::pair<int, int>> still_ranges;
  std::vector<int> move_frames;
  int num_video_frames = 0;
  if (!FLAGS_video.empty()) {
    // cv::VideoWriter (OpenCV's own MJPG/AVI writer) writes a temporary
    // next to the target; its bytes then go through AtomicFileSet with the
    // other outputs, so a failure leaves no half-written video.
    const std::filesystem::path target(FLAGS_video);
    std::filesystem::path folder = target.parent_path();
    if (folder.empty()) folder = ".";
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    const std::filesystem::path temporary =
        folder / ("." + target.stem().string() + ".tmp." +
                  std::to_string(::getpid()) + ".avi");
    std::string avi;
    {
      cv::VideoWriter writer;
      try {
        writer.open(temporary.string(),
                    cv::CAP_OPENCV_MJPEG,
                    cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                    FLAGS_video_fps,
                    cv::Size(image_size.x(), image_size.y()));
      } catch (const cv::Exception&) {
      }
      if (!writer.isOpened()) {
        std::filesystem::remove(temporary, ec);
        return Fail(kExitUsageError,
                    "--video: cannot write '" + temporary.string() + "'");
      }
      RenderVideo(renderer,
                  *poses,
                  &rng,
                  &writer,
                  &num_video_frames,
                  &still_ranges,
                  &move_frames);
      writer.release();
      std::ifstream in(temporary, std::ios::binary);
      std::ostringstream bytes;
      bytes << in.rdbuf();
      avi = bytes.str();
      std::filesystem::remove(temporary, ec);
    }
    if (avi.empty()) {
      return Fail(kExitUsageError, "--video: OpenCV wrote no video");
    }
    files.Add(FLAGS_video, std::move(avi));
  }

  CameraInfo info;
  info.camera_name = "calib_synth";
  info.image_width = image_size.x();
  info.image_height = image_size.y();
  info.distortion_model = RosDistortionModelName(*type);
  info.camera_matrix = K(params.data());
  info.distortion_coefficients = OpenCVDistortion(*type, params.data());
  info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
  std::ostringstream yaml;
  yaml << "# Ground truth of calib_synth --kind=board_images "
          "(docs/formats.md, \"Synthetic board images\").\n"
       << "# The keys above calib_model are a ROS camera_info (ost.yaml).\n"
       << CameraInfoToRosYaml(info) << "calib_model: " << FLAGS_model << "\n";
  std::string names;
  for (const std::string& name : ParamNames(*type)) {
    names += (names.empty() ? "" : ", ") + name;
  }
  yaml << "calib_param_names: [" << names << "]\n"
       << "calib_params: " << FormatList(params.data(), params.size()) << "\n"
       << "board: \"" << BoardSpecToString(spec) << "\"\n"
       << "board_cols: " << spec.cols << "\n"
       << "board_rows: " << spec.rows << "\n"
       << "square_size_m: " << FormatDouble(spec.square_m) << "\n"
       << "noise_grey_levels: " << FormatDouble(FLAGS_noise) << "\n"
       << "blur_px: " << FormatDouble(FLAGS_blur_px) << "\n"
       << "supersampling: " << FLAGS_supersampling << "\n"
       << "seed: " << FLAGS_seed << "\n"
       << "corners: corners_truth.vnl\n"
       << "views:\n";
  for (int k = 0; k < FLAGS_num_views; ++k) {
    const Rigid3& pose = (*poses)[k];
    yaml << "  - image: " << ViewName(k) << "\n"
         << "    camera_from_board:\n"
         << "      quaternion: " << FormatList(pose.rotation.coeffs().data(), 4)
         << "\n"
         << "      translation: " << FormatList(pose.translation.data(), 3)
         << "\n";
  }
  if (!FLAGS_video.empty()) {
    yaml << "video:\n"
         << "  file: \""
         << std::filesystem::path(FLAGS_video).filename().string() << "\"\n"
         << "  fps: " << FLAGS_video_fps << "\n"
         << "  frames: " << num_video_frames << "\n"
         << "  still_frames: [";
    for (size_t k = 0; k < still_ranges.size(); ++k) {
      yaml << (k == 0 ? "" : ", ") << "[" << still_ranges[k].first << ", "
           << still_ranges[k].second << "]";
    }
    yaml << "]\n  move_frames: [";
    for (size_t k = 0; k < move_frames.size(); ++k) {
      yaml << (k == 0 ? "" : ", ") << move_frames[k];
    }
    yaml << "]\n";
  }
  files.Add((dir / "ground_truth.yaml").string(), yaml.str());
  files.Add((dir / "corners_truth.vnl").string(), corners_text);
  if (!files.Commit(&error)) {
    return Fail(
        kExitUsageError,
        (FLAGS_video.empty() ? "--out_dir: " : "--out_dir/--video: ") + error);
  }
  std::cout << "wrote " << FLAGS_num_views << " views (" << image_size.x()
            << "x" << image_size.y() << ", " << FLAGS_model << ") to "
            << dir.string() << ": view_000.png ... "
            << ViewName(FLAGS_num_views - 1)
            << ", ground_truth.yaml, corners_truth.vnl";
  if (!FLAGS_video.empty()) {
    std::cout << "; video " << FLAGS_video << " (" << num_video_frames
              << " frames at " << FLAGS_video_fps << " fps)";
  }
  std::cout << "\n";
  return kExitSuccess;
}

// ---- --kind=thermal_frames -------------------------------------------------

std::string FrameFileName(const char* prefix, int k) {
  char name[48];
  std::snprintf(name, sizeof(name), "%s_%04d.png", prefix, k);
  return name;
}

bool FlagGiven(const char* name) {
  return !gflags::GetCommandLineFlagInfoOrDie(name).is_default;
}

std::string PoseYaml(const std::string& indent, const Rigid3& pose) {
  return indent +
         "quaternion: " + FormatList(pose.rotation.coeffs().data(), 4) + "\n" +
         indent + "translation: " + FormatList(pose.translation.data(), 3) +
         "\n";
}

std::string CameraYaml(const std::string& indent, const CameraSpec& camera) {
  std::string names;
  for (const std::string& name : ParamNames(camera.type)) {
    names += (names.empty() ? "" : ", ") + name;
  }
  return indent + "model: " + CameraModelName(camera.type) + "\n" + indent +
         "param_names: [" + names + "]\n" + indent +
         "params: " + FormatList(camera.params.data(), camera.params.size()) +
         "\n" + indent + "image_size: [" +
         std::to_string(camera.image_size.x()) + ", " +
         std::to_string(camera.image_size.y()) + "]\n";
}

int RunThermalFrames() {
  if (FLAGS_out_dir.empty())
    return Fail(kExitUsageError, "--out_dir is required");
  for (const char* name :
       {"model", "intrinsics", "image_size", "video", "video_fps"}) {
    if (FlagGiven(name)) {
      return Fail(kExitUsageError,
                  std::string("--") + name +
                      " is not used by --kind=thermal_frames (the cameras "
                      "are those of DefaultThermalRig, docs/formats.md)");
    }
  }
  const int num_frames = FlagGiven("num_views") ? FLAGS_num_views : 6;
  if (num_frames < 1 || num_frames > 1000)
    return Fail(kExitUsageError, "--num_views must be between 1 and 1000");
  const std::string board_text =
      FlagGiven("board") ? FLAGS_board : "chessboard:6x5:0.0205";
  BoardSpec spec;
  std::string error;
  if (!ParseBoardSpec(board_text, &spec, &error))
    return Fail(kExitUsageError, "--board: " + error);
  if (spec.kind != BoardKind::kChessboard) {
    return Fail(kExitUsageError,
                "--board: only chessboard boards can be rendered, got '" +
                    board_text + "'");
  }
  if (!(FLAGS_noise >= 0.0 && FLAGS_noise <= 100.0))
    return Fail(kExitUsageError, "--noise must be between 0 and 100");
  if (!(FLAGS_blur_px >= 0.0 && FLAGS_blur_px <= 20.0))
    return Fail(kExitUsageError, "--blur_px must be between 0 and 20");
  if (!(FLAGS_thermal_blur_px >= 0.0 && FLAGS_thermal_blur_px <= 20.0))
    return Fail(kExitUsageError, "--thermal_blur_px must be between 0 and 20");
  if (FLAGS_supersampling < 1 || FLAGS_supersampling > 16)
    return Fail(kExitUsageError, "--supersampling must be between 1 and 16");
  if (!(FLAGS_depth_noise_m >= 0.0 && FLAGS_depth_noise_m <= 0.1))
    return Fail(kExitUsageError, "--depth_noise_m must be between 0 and 0.1");
  if (FLAGS_depth_holes_at_corners < 0 ||
      FLAGS_depth_holes_at_corners > spec.cols * spec.rows) {
    return Fail(kExitUsageError,
                "--depth_holes_at_corners must be between 0 and " +
                    std::to_string(spec.cols * spec.rows) +
                    " (the board's inner corners)");
  }
  if (!(FLAGS_depth_hole_fraction >= 0.0 && FLAGS_depth_hole_fraction <= 1.0))
    return Fail(kExitUsageError,
                "--depth_hole_fraction must be between 0 and 1");

  ThermalFrameOptions options;
  options.board.cols = spec.cols;
  options.board.rows = spec.rows;
  options.board.square_size_m = spec.square_m;
  options.num_frames = num_frames;
  options.supersampling = FLAGS_supersampling;
  options.rgb_noise_sigma = FLAGS_noise;
  options.thermal_noise_sigma = FLAGS_noise;
  options.rgb_blur_sigma_px = FLAGS_blur_px;
  options.thermal_blur_sigma_px = FLAGS_thermal_blur_px;
  options.depth_noise_m = FLAGS_depth_noise_m;
  options.num_corner_holes = FLAGS_depth_holes_at_corners;
  options.depth_blob_fraction = FLAGS_depth_hole_fraction;
  if (!(FLAGS_depth_background_m == 0.0 ||
        (FLAGS_depth_background_m >= options.max_distance_m + 0.2 &&
         FLAGS_depth_background_m <= 60.0))) {
    return Fail(kExitUsageError,
                "--depth_background_m must be 0 or between " +
                    FormatDouble(options.max_distance_m + 0.2) +
                    " (behind the farthest board) and 60");
  }
  options.background_depth_m = FLAGS_depth_background_m;
  if (!options.Check(&error)) return Fail(kExitUsageError, error);

  const ThermalRig rig = DefaultThermalRig();
  std::mt19937_64 rng(FLAGS_seed);
  const std::optional<std::vector<ThermalFrame>> frames =
      RenderThermalFrames(rig, options, &rng);
  if (!frames) {
    return Fail(kExitUsageError,
                "--board: cannot place the whole board in view of both "
                "cameras (board too large for the images at 0.28-0.42 m)");
  }

  const std::filesystem::path dir(FLAGS_out_dir);
  AtomicFileSet files;
  std::vector<FrameTriplet> frame_list;
  BoardDetections rgb_truth, thermal_truth;
  int corners_in_holes = 0;
  for (int k = 0; k < num_frames; ++k) {
    const ThermalFrame& frame = (*frames)[k];
    const std::string names[3] = {FrameFileName("rgb", k),
                                  FrameFileName("depth", k),
                                  FrameFileName("thermal", k)};
    const cv::Mat* images[3] = {&frame.rgb, &frame.depth, &frame.thermal};
    for (int i = 0; i < 3; ++i) {
      std::vector<uchar> png;
      if (!cv::imencode(".png", *images[i], png))
        return Fail(kExitDataError, "could not encode " + names[i]);
      files.Add((dir / names[i]).string(), std::string(png.begin(), png.end()));
    }
    frame_list.push_back({names[0], names[1], names[2]});
    for (auto [detections, corners, name] :
         {std::make_tuple(&rgb_truth, &frame.rgb_corners, names[0]),
          std::make_tuple(&thermal_truth, &frame.thermal_corners, names[2])}) {
      ImageCorners image;
      image.filename = name;
      for (const Eigen::Vector2d& pixel : *corners) {
        image.corners.push_back(pixel);
        image.weights.push_back(1.0);
      }
      detections->images.push_back(std::move(image));
    }
    corners_in_holes += static_cast<int>(frame.corners_in_holes.size());
  }
  std::string rgb_corners_text, thermal_corners_text;
  if (!FormatCorners(
          rgb_truth, spec.cols, spec.rows, &rgb_corners_text, &error) ||
      !FormatCorners(
          thermal_truth, spec.cols, spec.rows, &thermal_corners_text, &error)) {
    return Fail(kExitDataError, "internal: " + error);
  }

  // The lab's files: rgb_intrinsic.txt holds a pinhole only, so a distorted
  // RGB camera also gets an ost.yaml.
  LabIntrinsics rgb_intrinsics;
  std::copy_n(rig.rgb.params.begin(), 4, rgb_intrinsics.intrinsic.begin());
  files.Add((dir / "rgb_intrinsic.txt").string(),
            LabIntrinsicsToText("rgb", rgb_intrinsics));
  if (rig.rgb.type != CameraModelType::kPinhole) {
    CameraInfo info;
    info.camera_name = "rgb";
    info.image_width = rig.rgb.image_size.x();
    info.image_height = rig.rgb.image_size.y();
    info.distortion_model = RosDistortionModelName(rig.rgb.type);
    info.camera_matrix = K(rig.rgb.params.data());
    info.distortion_coefficients =
        OpenCVDistortion(rig.rgb.type, rig.rgb.params.data());
    info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
    files.Add((dir / "rgb_ost.yaml").string(), CameraInfoToRosYaml(info));
  }
  CHECK(rig.thermal.type == CameraModelType::kRadtan5);
  LabIntrinsics thermal_intrinsics;
  std::copy_n(
      rig.thermal.params.begin(), 4, thermal_intrinsics.intrinsic.begin());
  thermal_intrinsics.distortion.emplace();
  std::copy_n(rig.thermal.params.begin() + 4,
              5,
              thermal_intrinsics.distortion->begin());
  files.Add((dir / "thermal_intrinsic.txt").string(),
            LabIntrinsicsToText("thermal", thermal_intrinsics));
  LabCameraModel truth;
  truth.intrinsic = thermal_intrinsics.intrinsic;
  truth.distortion = *thermal_intrinsics.distortion;
  truth.thermal_from_rgb = rig.thermal_from_rgb;
  files.Add((dir / "camera_model_truth.txt").string(),
            LabCameraModelToText(truth));

  std::ostringstream yaml;
  yaml << "# Ground truth of calib_synth --kind=thermal_frames "
          "(docs/formats.md, \"Synthetic thermal frames\").\n"
       << "rgb:\n"
       << CameraYaml("  ", rig.rgb) << "thermal:\n"
       << CameraYaml("  ", rig.thermal)
       << "thermal_from_rgb:  # p_in_thermal = thermal_from_rgb * p_in_rgb\n"
       << PoseYaml("  ", rig.thermal_from_rgb) << "board: \""
       << BoardSpecToString(spec) << "\"\n"
       << "board_cols: " << spec.cols << "\n"
       << "board_rows: " << spec.rows << "\n"
       << "square_size_m: " << FormatDouble(spec.square_m) << "\n"
       << "margin_squares: " << FormatDouble(options.board.margin_squares)
       << "\n"
       << "noise_grey_levels: " << FormatDouble(FLAGS_noise) << "\n"
       << "blur_px: " << FormatDouble(FLAGS_blur_px) << "\n"
       << "thermal_blur_px: " << FormatDouble(FLAGS_thermal_blur_px) << "\n"
       << "supersampling: " << FLAGS_supersampling << "\n"
       << "depth_unit_m: " << FormatDouble(options.depth_unit_m) << "\n"
       << "depth_noise_m: " << FormatDouble(FLAGS_depth_noise_m) << "\n"
       << "depth_background_m: " << FormatDouble(FLAGS_depth_background_m)
       << "\n"
       << "seed: " << FLAGS_seed << "\n"
       << "rgb_corners: rgb_corners_truth.vnl\n"
       << "thermal_corners: thermal_corners_truth.vnl\n"
       << "frames:\n";
  for (int k = 0; k < num_frames; ++k) {
    const ThermalFrame& frame = (*frames)[k];
    yaml << "  - rgb: " << FrameFileName("rgb", k) << "\n"
         << "    depth: " << FrameFileName("depth", k) << "\n"
         << "    thermal: " << FrameFileName("thermal", k) << "\n"
         << "    rgb_from_board:\n"
         << PoseYaml("      ", frame.rgb_from_board)
         << "    corners_in_holes: [";
    for (size_t i = 0; i < frame.corners_in_holes.size(); ++i) {
      yaml << (i == 0 ? "" : ", ") << frame.corners_in_holes[i];
    }
    yaml << "]\n";
  }
  files.Add((dir / "frames.txt").string(), FrameListToText(frame_list));
  files.Add((dir / "ground_truth.yaml").string(), yaml.str());
  files.Add((dir / "rgb_corners_truth.vnl").string(), rgb_corners_text);
  files.Add((dir / "thermal_corners_truth.vnl").string(), thermal_corners_text);
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  std::cout << "wrote " << num_frames << " frames (rgb "
            << rig.rgb.image_size.x() << "x" << rig.rgb.image_size.y() << " "
            << CameraModelName(rig.rgb.type) << ", depth in mm, thermal "
            << rig.thermal.image_size.x() << "x" << rig.thermal.image_size.y()
            << " " << CameraModelName(rig.thermal.type) << ", board "
            << BoardSpecToString(spec) << ") to " << dir.string()
            << ": rgb/depth/thermal_0000.png ... "
            << FrameFileName("thermal", num_frames - 1)
            << ", frames.txt, rgb_intrinsic.txt, thermal_intrinsic.txt, "
               "camera_model_truth.txt, ground_truth.yaml, "
               "rgb_corners_truth.vnl, thermal_corners_truth.vnl; "
            << corners_in_holes << " corners on zero depth\n";
  return kExitSuccess;
}

// ---- --kind=robot_motions -------------------------------------------------

std::string StationImageName(int k) {
  char name[48];
  std::snprintf(name, sizeof(name), "images/station_%03d.png", k);
  return name;
}

int RunRobotMotions() {
  if (FLAGS_out_dir.empty())
    return Fail(kExitUsageError, "--out_dir is required");
  for (const char* name : {"num_views", "video", "video_fps"}) {
    if (FlagGiven(name)) {
      return Fail(kExitUsageError,
                  std::string("--") + name +
                      " is not used by --kind=robot_motions (see "
                      "--num_stations and --board_images)");
    }
  }
  if (!FLAGS_board_images) {
    for (const char* name : {"model",
                             "intrinsics",
                             "image_size",
                             "board",
                             "noise",
                             "blur_px",
                             "supersampling"}) {
      if (FlagGiven(name)) {
        return Fail(kExitUsageError,
                    std::string("--") + name +
                        " is only used by --kind=robot_motions with "
                        "--board_images");
      }
    }
  }
  RobotMotionOptions options;
  if (FLAGS_setup == "eye_in_hand") {
    options.setup = HandEyeSetup::kEyeInHand;
  } else if (FLAGS_setup == "eye_to_hand") {
    options.setup = HandEyeSetup::kEyeToHand;
  } else {
    return Fail(kExitUsageError,
                "--setup must be eye_in_hand or eye_to_hand, got '" +
                    FLAGS_setup + "'");
  }
  if (FLAGS_motion == "general") {
    options.kind = RobotMotionKind::kGeneral;
  } else if (FLAGS_motion == "single_axis") {
    options.kind = RobotMotionKind::kSingleAxis;
  } else if (FLAGS_motion == "pure_translation") {
    options.kind = RobotMotionKind::kPureTranslation;
  } else {
    return Fail(kExitUsageError,
                "--motion must be general, single_axis or pure_translation, "
                "got '" +
                    FLAGS_motion + "'");
  }
  if (FLAGS_num_stations < 1 || FLAGS_num_stations > 10000)
    return Fail(kExitUsageError, "--num_stations must be between 1 and 10000");
  for (const auto& [name, value, max] :
       {std::make_tuple("rotation_noise_deg", FLAGS_rotation_noise_deg, 10.0),
        std::make_tuple("translation_noise_m", FLAGS_translation_noise_m, 1.0),
        std::make_tuple(
            "robot_rotation_noise_deg", FLAGS_robot_rotation_noise_deg, 10.0),
        std::make_tuple(
            "robot_translation_noise_m", FLAGS_robot_translation_noise_m, 1.0),
        std::make_tuple("corrupted_fraction", FLAGS_corrupted_fraction, 1.0)}) {
    if (!(value >= 0.0 && value <= max)) {
      return Fail(kExitUsageError,
                  std::string("--") + name + " must be between 0 and " +
                      FormatDouble(max) + ", got " + FormatDouble(value));
    }
  }
  options.num_stations = FLAGS_num_stations;
  options.camera_rotation_sigma_deg = FLAGS_rotation_noise_deg;
  options.camera_translation_sigma_m = FLAGS_translation_noise_m;
  options.robot_rotation_sigma_deg = FLAGS_robot_rotation_noise_deg;
  options.robot_translation_sigma_m = FLAGS_robot_translation_noise_m;
  options.corrupted_fraction = FLAGS_corrupted_fraction;

  std::string error;
  BoardSpec spec;
  BoardImageOptions image_options;
  if (FLAGS_board_images) {
    CameraSpec camera;
    if (const int status = CameraFromFlags(&camera); status != kExitSuccess)
      return status;
    if (!ParseBoardSpec(FLAGS_board, &spec, &error))
      return Fail(kExitUsageError, "--board: " + error);
    if (spec.kind != BoardKind::kChessboard) {
      return Fail(kExitUsageError,
                  "--board: only chessboard boards can be rendered, got '" +
                      FLAGS_board + "'");
    }
    if (!(FLAGS_noise >= 0.0 && FLAGS_noise <= 100.0))
      return Fail(kExitUsageError, "--noise must be between 0 and 100");
    if (!(FLAGS_blur_px >= 0.0 && FLAGS_blur_px <= 20.0))
      return Fail(kExitUsageError, "--blur_px must be between 0 and 20");
    if (FLAGS_supersampling < 1 || FLAGS_supersampling > 16)
      return Fail(kExitUsageError, "--supersampling must be between 1 and 16");
    options.camera = camera;
    options.board_cols = spec.cols;
    options.board_rows = spec.rows;
    options.square_size_m = spec.square_m;
    image_options.board.cols = spec.cols;
    image_options.board.rows = spec.rows;
    image_options.board.square_size_m = spec.square_m;
    image_options.supersampling = FLAGS_supersampling;
    image_options.blur_sigma_px = FLAGS_blur_px;
    image_options.noise_sigma = FLAGS_noise;
    CHECK(image_options.Check(&error)) << error;
  }
  if (!options.Check(&error)) return Fail(kExitUsageError, error);

  std::mt19937_64 rng(FLAGS_seed);
  const std::optional<RobotMotions> motions =
      SynthesizeRobotMotions(options, &rng, &error);
  if (!motions) {
    return Fail(
        kExitUsageError,
        (FLAGS_board_images ? "--board/--intrinsics/--image_size: " : "") +
            error);
  }
  const bool in_hand = options.setup == HandEyeSetup::kEyeInHand;

  std::vector<int> corrupted;
  std::string corrupted_text;
  for (int k = 0; k < motions->measured.size(); ++k) {
    if (!motions->corrupted[k]) continue;
    corrupted.push_back(k + 1);
    corrupted_text += std::to_string(k + 1) + "\n";
  }
  std::string corrupted_list;
  for (const int k : corrupted) {
    corrupted_list += (corrupted_list.empty() ? "" : " ") + std::to_string(k);
  }

  std::ostringstream command;
  command << "calib_synth --kind=robot_motions --setup=" << FLAGS_setup
          << " --motion=" << FLAGS_motion
          << " --num_stations=" << FLAGS_num_stations
          << " --rotation_noise_deg=" << FormatDouble(FLAGS_rotation_noise_deg)
          << " --translation_noise_m="
          << FormatDouble(FLAGS_translation_noise_m)
          << " --robot_rotation_noise_deg="
          << FormatDouble(FLAGS_robot_rotation_noise_deg)
          << " --robot_translation_noise_m="
          << FormatDouble(FLAGS_robot_translation_noise_m)
          << " --corrupted_fraction=" << FormatDouble(FLAGS_corrupted_fraction)
          << " --seed=" << FLAGS_seed;
  if (FLAGS_board_images) {
    command << " --board_images --model=" << FLAGS_model
            << " --image_size=" << FLAGS_image_size
            << " --board=" << FLAGS_board;
  }
  std::ostringstream header;
  header << "poses.txt made by " << command.str() << "\n"
         << "Columns: base_from_gripper (x y z qx qy qz qw, m), then "
            "camera_from_target (the same).\n"
         << "Ground truth "
         << (in_hand ? "gripper_from_camera" : "gripper_from_target") << " and "
         << (in_hand ? "base_from_target" : "base_from_camera")
         << ": ground_truth.yaml next to this file.\n"
         << "Corrupted stations (1-based): "
         << (corrupted_list.empty() ? "none" : corrupted_list);

  TransformRecord x, y;
  x.name = in_hand ? "gripper_from_camera" : "gripper_from_target";
  x.description = in_hand ? "p_in_gripper = gripper_from_camera * p_in_camera "
                            "(ground truth, X)"
                          : "p_in_gripper = gripper_from_target * p_in_target "
                            "(ground truth, X)";
  x.transform = motions->x;
  y.name = in_hand ? "base_from_target" : "base_from_camera";
  y.description = in_hand ? "p_in_base = base_from_target * p_in_target "
                            "(ground truth, Y)"
                          : "p_in_base = base_from_camera * p_in_camera "
                            "(ground truth, Y)";
  y.transform = motions->y;

  const std::filesystem::path dir(FLAGS_out_dir);
  AtomicFileSet files;
  files.Add((dir / "poses.txt").string(),
            FormatStationPoses(motions->measured, header.str()));
  files.Add((dir / "ground_truth.yaml").string(),
            TransformRecordsToYaml({x, y}));
  files.Add((dir / "corrupted.txt").string(), corrupted_text);
  if (FLAGS_board_images) {
    const CameraSpec& camera = *options.camera;
    const BoardRenderer renderer(
        camera.type, camera.params, camera.image_size, image_options);
    for (int k = 0; k < motions->measured.size(); ++k) {
      const cv::Mat image =
          renderer.Render(motions->true_camera_from_target[k], &rng);
      std::vector<uchar> png;
      if (!cv::imencode(".png", image, png))
        return Fail(kExitDataError, "could not encode " + StationImageName(k));
      files.Add((dir / StationImageName(k)).string(),
                std::string(png.begin(), png.end()));
    }
    CameraInfo info;
    info.camera_name = "calib_synth";
    info.image_width = camera.image_size.x();
    info.image_height = camera.image_size.y();
    info.distortion_model = RosDistortionModelName(camera.type);
    info.camera_matrix = K(camera.params.data());
    info.distortion_coefficients =
        OpenCVDistortion(camera.type, camera.params.data());
    info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
    files.Add((dir / "ost.yaml").string(), CameraInfoToRosYaml(info));
    StationPoses robot;
    robot.base_from_gripper = motions->measured.base_from_gripper;
    files.Add((dir / "robot_poses.txt").string(),
              FormatStationPoses(
                  robot,
                  "robot_poses.txt made by " + command.str() +
                      "\nColumns: base_from_gripper (x y z qx qy qz qw, m) "
                      "of the station whose image is "
                      "images/station_NNN.png (line order, from 000)."));
  }
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  std::cout << "wrote " << motions->measured.size() << " stations ("
            << FLAGS_setup << ", " << FLAGS_motion << ", " << corrupted.size()
            << " corrupted" << (corrupted.empty() ? "" : ": " + corrupted_list)
            << ") to " << dir.string()
            << ": poses.txt, ground_truth.yaml, corrupted.txt";
  if (FLAGS_board_images) {
    std::cout << ", images/station_000.png ... "
              << StationImageName(motions->measured.size() - 1)
              << ", ost.yaml, robot_poses.txt";
  }
  std::cout << "\n";
  return kExitSuccess;
}

// ---- --kind=clouds ---------------------------------------------------------

std::string IndexList(const std::vector<bool>& flags) {
  std::string text;
  for (size_t i = 0; i < flags.size(); ++i) {
    if (flags[i]) text += std::to_string(i) + "\n";
  }
  return text;
}

int RunClouds() {
  if (FLAGS_out_dir.empty())
    return Fail(kExitUsageError, "--out_dir is required");
  for (const char* name : {"num_pairs",
                           "outlier_min_m",
                           "outlier_max_m",
                           "num_views",
                           "noise",
                           "num_stations"}) {
    if (FlagGiven(name)) {
      return Fail(kExitUsageError,
                  std::string("--") + name +
                      " is not used by --kind=clouds (see --num_points, "
                      "--noise_m and --outlier_fraction)");
    }
  }
  SyntheticCloudsOptions options;
  if (FLAGS_shape == "structured") {
    options.shape = CloudShape::kStructured;
  } else if (FLAGS_shape == "plane") {
    options.shape = CloudShape::kPlane;
  } else if (FLAGS_shape == "cylinder") {
    options.shape = CloudShape::kCylinder;
  } else {
    return Fail(kExitUsageError,
                "--shape must be structured, plane or cylinder, got '" +
                    FLAGS_shape + "'");
  }
  if (FLAGS_num_points < 1 || FLAGS_num_points > 10000000) {
    return Fail(kExitUsageError,
                "--num_points must be between 1 and 10000000, got " +
                    std::to_string(FLAGS_num_points));
  }
  if (!(FLAGS_overlap > 0.0 && FLAGS_overlap <= 1.0)) {
    return Fail(
        kExitUsageError,
        "--overlap must be in (0, 1], got " + FormatDouble(FLAGS_overlap));
  }
  if (FLAGS_paired && FLAGS_overlap != 1.0) {
    return Fail(kExitUsageError,
                "--paired needs --overlap=1 (the same samples in both clouds), "
                "got --overlap=" +
                    FormatDouble(FLAGS_overlap));
  }
  if (!(FLAGS_noise_m >= 0.0 && FLAGS_noise_m <= 1.0)) {
    return Fail(kExitUsageError,
                "--noise_m must be between 0 and 1 metre, got " +
                    FormatDouble(FLAGS_noise_m));
  }
  const double outlier_fraction =
      FlagGiven("outlier_fraction") ? FLAGS_outlier_fraction : 0.0;
  if (!(outlier_fraction >= 0.0 && outlier_fraction <= 0.99)) {
    return Fail(kExitUsageError,
                "--outlier_fraction must be between 0 and 0.99 for "
                "--kind=clouds, got " +
                    FormatDouble(outlier_fraction));
  }
  if (!(FLAGS_scale > 0.0 && FLAGS_scale <= 1000.0)) {
    return Fail(
        kExitUsageError,
        "--scale must be in (0, 1000], got " + FormatDouble(FLAGS_scale));
  }
  if (FLAGS_format != "ply" && FLAGS_format != "xyz") {
    return Fail(kExitUsageError,
                "--format must be ply or xyz, got '" + FLAGS_format + "'");
  }
  if (FLAGS_binary && FLAGS_format != "ply")
    return Fail(kExitUsageError, "--binary needs --format=ply");
  if (!FLAGS_truth.empty()) {
    if (const int status = TruthFromFlag(&options.target_from_source);
        status != kExitSuccess) {
      return status;
    }
  }
  options.num_points = FLAGS_num_points;
  options.overlap = FLAGS_overlap;
  options.paired = FLAGS_paired;
  options.noise_m = FLAGS_noise_m;
  options.outlier_fraction = outlier_fraction;
  options.scale = FLAGS_scale;

  std::mt19937_64 rng(FLAGS_seed);
  const SyntheticClouds clouds = MakeSyntheticClouds(options, &rng);

  std::ostringstream command;
  command << "calib_synth --kind=clouds --shape=" << FLAGS_shape
          << " --num_points=" << FLAGS_num_points
          << " --overlap=" << FormatDouble(FLAGS_overlap)
          << (FLAGS_paired ? " --paired" : "")
          << " --noise_m=" << FormatDouble(FLAGS_noise_m)
          << " --outlier_fraction=" << FormatDouble(outlier_fraction)
          << " --scale=" << FormatDouble(FLAGS_scale)
          << (FLAGS_truth.empty() ? "" : " --truth=" + FLAGS_truth)
          << " --seed=" << FLAGS_seed;
  const std::string extension = FLAGS_format == "ply" ? ".ply" : ".xyz";
  auto cloud_text = [&](const PointCloud& cloud, const std::string& what) {
    const std::string comment =
        what + " cloud made by " + command.str() +
        "; truth target_from_source in ground_truth.yaml";
    if (FLAGS_format == "ply")
      return PointCloudToPly(cloud, FLAGS_binary, comment);
    return "# " + comment + "\n" + PointCloudToXyz(cloud);
  };

  TransformRecord truth;
  truth.name = "target_from_source";
  truth.description =
      "p_in_target = target_from_source * p_in_source (ground truth of "
      "source" +
      extension + " and target" + extension + ")";
  truth.transform = clouds.target_from_source;

  const std::filesystem::path dir(FLAGS_out_dir);
  AtomicFileSet files;
  files.Add((dir / ("source" + extension)).string(),
            cloud_text(clouds.source, "source"));
  files.Add((dir / ("target" + extension)).string(),
            cloud_text(clouds.target, "target"));
  files.Add((dir / "ground_truth.yaml").string(),
            TransformRecordsToYaml({truth}));
  files.Add((dir / "source_outliers.txt").string(),
            IndexList(clouds.source_is_outlier));
  files.Add((dir / "target_outliers.txt").string(),
            IndexList(clouds.target_is_outlier));
  std::string error;
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  const auto count = [](const std::vector<bool>& flags) {
    return std::count(flags.begin(), flags.end(), true);
  };
  std::cout << "wrote " << clouds.source.size() << " source points ("
            << count(clouds.source_is_outlier) << " outliers) and "
            << clouds.target.size() << " target points ("
            << count(clouds.target_is_outlier) << " outliers) of the "
            << FLAGS_shape << " shape (size " << FormatDouble(clouds.size_m)
            << " m) to " << dir.string() << ": source" << extension
            << ", target" << extension
            << ", ground_truth.yaml, source_outliers.txt, "
               "target_outliers.txt\n";
  return kExitSuccess;
}

int Run(int argc, char** argv) {
  ParseAppCommandLine(kUsage, &argc, &argv);
  if (FLAGS_kind == "point_pairs") return RunPointPairs();
  if (FLAGS_kind == "board_images") return RunBoardImages();
  if (FLAGS_kind == "thermal_frames") return RunThermalFrames();
  if (FLAGS_kind == "robot_motions") return RunRobotMotions();
  if (FLAGS_kind == "clouds") return RunClouds();
  return Fail(kExitUsageError,
              "--kind must be point_pairs, board_images, thermal_frames, "
              "robot_motions or clouds, got '" +
                  FLAGS_kind + "'");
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
