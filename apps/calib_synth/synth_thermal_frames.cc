// calib_synth --kind=thermal_frames: RGB + depth + thermal triplets of a heated
// chessboard seen by an RGB-D camera and a thermal camera of known intrinsics
// and thermal_from_rgb, with the lab's text files of the truth
// (docs/formats.md, "Synthetic thermal frames").

#include "apps/app_util.h"
#include "apps/calib_synth/synth_kinds.h"
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/geometry/rigid3.h"
#include "core/io/atomic_file.h"
#include "core/io/camera_yaml.h"
#include "core/io/corners_io.h"
#include "core/io/frame_list.h"
#include "core/io/lab_text.h"
#include "core/io/yaml_text.h"
#include "core/synthetic/thermal_frames.h"

#include <Eigen/Core>
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

DECLARE_double(blur_px);
DECLARE_string(board);
DECLARE_double(depth_background_m);
DECLARE_double(depth_hole_fraction);
DECLARE_int32(depth_holes_at_corners);
DECLARE_double(depth_noise_m);
DECLARE_double(noise);
DECLARE_int32(num_views);
DECLARE_string(out_dir);
DECLARE_uint64(seed);
DECLARE_int32(supersampling);
DECLARE_double(thermal_blur_px);

namespace calib {
namespace synth {

const char kThermalFramesUsage[] =
    "calib_synth --kind=thermal_frames --out_dir=DIR [--num_views=6 "
    "--depth_noise_m=0.0005 ...]\n"
    "Writes DIR/rgb_0000.png, depth_0000.png (16-bit, mm), thermal_0000.png "
    "..., DIR/frames.txt,\n"
    "the lab's rgb_intrinsic.txt and thermal_intrinsic.txt, "
    "camera_model_truth.txt (true thermal\n"
    "intrinsics and thermal_from_rgb), ground_truth.yaml and the true "
    "corners.";

namespace {

std::string FrameFileName(const char* prefix, int k) {
  char name[48];
  std::snprintf(name, sizeof(name), "%s_%04d.png", prefix, k);
  return name;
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

// The board of --board (a 6x5 chessboard of 20.5 mm squares by default) and the
// options of --num_views, the noise, blur and depth flags, after checking that
// no flag of another kind is given: kExitSuccess, or the status of Fail()
// after its message.
int ThermalFrameOptionsFromFlags(BoardSpec* spec,
                                 ThermalFrameOptions* options) {
  if (const int status = RefuseGivenFlags(
          {"model", "intrinsics", "image_size", "video", "video_fps"},
          " is not used by --kind=thermal_frames (the cameras are those of "
          "DefaultThermalRig, docs/formats.md)"))
    return status;
  const int num_frames = FlagGiven("num_views") ? FLAGS_num_views : 6;
  if (num_frames < 1 || num_frames > 1000)
    return Fail(kExitUsageError, "--num_views must be between 1 and 1000");
  const std::string board_text =
      FlagGiven("board") ? FLAGS_board : "chessboard:6x5:0.0205";
  if (const int status = ChessboardFromFlag(board_text, spec);
      status != kExitSuccess)
    return status;
  if (const int status = CheckNoiseAndBlurFlags(); status != kExitSuccess)
    return status;
  if (!(FLAGS_thermal_blur_px >= 0.0 && FLAGS_thermal_blur_px <= 20.0))
    return Fail(kExitUsageError, "--thermal_blur_px must be between 0 and 20");
  if (FLAGS_supersampling < 1 || FLAGS_supersampling > 16)
    return Fail(kExitUsageError, "--supersampling must be between 1 and 16");
  if (!(FLAGS_depth_noise_m >= 0.0 && FLAGS_depth_noise_m <= 0.1))
    return Fail(kExitUsageError, "--depth_noise_m must be between 0 and 0.1");
  if (FLAGS_depth_holes_at_corners < 0 ||
      FLAGS_depth_holes_at_corners > spec->board.cols * spec->board.rows) {
    return Fail(kExitUsageError,
                "--depth_holes_at_corners must be between 0 and " +
                    std::to_string(spec->board.NumCorners()) +
                    " (the board's inner corners)");
  }
  if (!(FLAGS_depth_hole_fraction >= 0.0 && FLAGS_depth_hole_fraction <= 1.0))
    return Fail(kExitUsageError,
                "--depth_hole_fraction must be between 0 and 1");

  options->board = spec->board;
  options->num_frames = num_frames;
  options->supersampling = FLAGS_supersampling;
  options->rgb_noise_sigma = FLAGS_noise;
  options->thermal_noise_sigma = FLAGS_noise;
  options->rgb_blur_sigma_px = FLAGS_blur_px;
  options->thermal_blur_sigma_px = FLAGS_thermal_blur_px;
  options->depth_noise_m = FLAGS_depth_noise_m;
  options->num_corner_holes = FLAGS_depth_holes_at_corners;
  options->depth_blob_fraction = FLAGS_depth_hole_fraction;
  if (!(FLAGS_depth_background_m == 0.0 ||
        (FLAGS_depth_background_m >= options->max_distance_m + 0.2 &&
         FLAGS_depth_background_m <= 60.0))) {
    return Fail(kExitUsageError,
                "--depth_background_m must be 0 or between " +
                    FormatDouble(options->max_distance_m + 0.2) +
                    " (behind the farthest board) and 60");
  }
  options->background_depth_m = FLAGS_depth_background_m;
  std::string error;
  if (!options->Check(&error)) return Fail(kExitUsageError, error);
  return kExitSuccess;
}

}  // namespace

int RunThermalFrames() {
  BoardSpec spec;
  ThermalFrameOptions options;
  if (const int status = ThermalFrameOptionsFromFlags(&spec, &options);
      status != kExitSuccess) {
    return status;
  }
  const int num_frames = options.num_frames;
  std::string error;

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
      if (!AddPng(*images[i], (dir / names[i]).string(), &files))
        return Fail(kExitDataError, "could not encode " + names[i]);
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
  if (!FormatCorners(rgb_truth,
                     spec.board.cols,
                     spec.board.rows,
                     &rgb_corners_text,
                     &error) ||
      !FormatCorners(thermal_truth,
                     spec.board.cols,
                     spec.board.rows,
                     &thermal_corners_text,
                     &error)) {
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
       << "board_cols: " << spec.board.cols << "\n"
       << "board_rows: " << spec.board.rows << "\n"
       << "square_size_m: " << FormatDouble(spec.board.square_m) << "\n"
       << "margin_squares: " << FormatDouble(options.margin_squares) << "\n"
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

}  // namespace synth
}  // namespace calib
