// calib_thermal: thermal camera intrinsics and thermal_from_rgb from a heated
// chessboard seen by an RGB-D camera and a thermal camera; the thermal image
// warped into the RGB image (docs/calib_thermal.md).
#include "apps/app_util.h"
#include "apps/report_flags.h"
#include "apps/thermal_align.h"
#include "apps/thermal_bag_input.h"
#include "apps/thermal_frames.h"
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/detect/thermal.h"
#include "core/io/atomic_file.h"
#include "core/io/camera_yaml.h"
#include "core/io/frame_list.h"
#include "core/io/image_file.h"
#include "core/io/lab_text.h"
#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"
#include "core/optim/loss.h"
#include "core/optim/robust_scale.h"
#include "core/report/number_format.h"
#include "core/report/plots.h"
#include "core/report/report_writers.h"
#include "problems/thermal_rgb/lifting.h"
#include "problems/thermal_rgb/thermal_rgb.h"
#include "problems/thermal_rgb/thermal_rgb_report.h"
#include "problems/thermal_rgb/warp.h"

#include <gflags/gflags.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <utility>

DEFINE_string(rgb_intrinsics,
              "",
              "The RGB camera: the lab's rgb_intrinsic.txt "
              "(rgb_intrinsic: [fx, fy, cx, cy], no distortion) or an "
              "ost.yaml / camera.yaml written by calib_camera (its distortion "
              "is then used when lifting). Required.");
DEFINE_string(thermal_intrinsics,
              "",
              "Optional guess of the thermal camera: the lab's "
              "thermal_intrinsic.txt (thermal_intrinsic, thermal_distortion), "
              "a camera_model.txt, or an ost.yaml / camera.yaml / thermal.yaml "
              "(plumb_bob). Without it at least 3 frames are needed.");
DEFINE_string(frames,
              "",
              "One frame: rgb,depth,thermal image paths. Give the flag once "
              "per frame (--frames=a.jpg,a.png,a_t.jpg --frames=b.jpg,...).");
DEFINE_string(frames_list,
              "",
              "A file with one rgb,depth,thermal triplet per line (paths "
              "relative to the file's folder; # comments).");
DEFINE_string(board,
              "",
              "chessboard:COLSxROWS:SQUARE_M (inner corners; the lab's board "
              "is chessboard:6x5:0.0205). Required.");
DEFINE_double(depth_scale, 0.001, "Metres per depth unit (RealSense: 0.001).");
DEFINE_string(lift,
              "plane",
              "How RGB corners get their 3-D point: plane (the board plane "
              "fitted robustly to the depth inside the board, each corner's "
              "ray intersected with it) or window (the depth at the corner; "
              "where 0, the mean of the non-zero depths in a --kernel_size "
              "window: the reference tool's method).");
DEFINE_int32(kernel_size,
             7,
             "--lift=window: side of the hole-filling window (odd, 1..51).");
DEFINE_string(thermal_polarity,
              "auto",
              "auto (try both), normal (black squares dark) or inverted "
              "(black squares bright: a heated board's usual look).");
DEFINE_bool(fix_intrinsics,
            false,
            "Hold the thermal intrinsics at the guess; solve only "
            "thermal_from_rgb. (Always so with a single frame.)");
DEFINE_string(
    fix,
    "k3",
    "Thermal intrinsics held at their seed when the others are "
    "refined (radtan5 names fx,fy,cx,cy,k1,k2,p1,p2,k3; empty = none).");
DEFINE_string(loss,
              "cauchy",
              "Robust loss on the thermal reprojection error: none, huber, "
              "cauchy, soft_l1, tukey, arctan.");
DEFINE_double(loss_scale,
              0.0,
              "Robust loss scale (px); 0 = automatic (3 robust sigmas).");
DEFINE_double(outlier_sigma,
              5.0,
              "Thermal corners beyond this many robust sigmas are outliers "
              "(0 = none).");
DEFINE_double(
    depth_sigma_m,
    0.0,
    "> 0: model depth noise: the 3-D points become parameters tied "
    "to their lifted depth with this sigma (m) and to their RGB pixel "
    "with --rgb_sigma_px.");
DEFINE_double(rgb_sigma_px,
              0.1,
              "With --depth_sigma_m: sigma of an RGB corner (px).");
DEFINE_string(out_dir,
              "thermal_calibration",
              "Folder for camera_model.txt, thermal.yaml, thermal_to_rgb.png, "
              "combined.png, report.json, report.html and pictures.");
DEFINE_string(ground_truth,
              "",
              "A camera_model.txt with the true thermal intrinsics and "
              "thermal_from_rgb (calib_synth --kind=thermal_frames writes "
              "camera_model_truth.txt): each value's error is printed in "
              "sigmas.");
DEFINE_int32(max_frame_pictures,
             4,
             "Frames with detection, residual and alignment pictures in the "
             "report.");
DEFINE_double(alpha,
              0.3,
              "Weight of the colour-mapped thermal image in combined.png.");
DEFINE_int32(max_iterations, 100, "Ceres iterations at most per stage.");
DEFINE_bool(verbose, false, "Print Ceres' iteration log.");

namespace calib {
namespace {

constexpr char kUsage[] =
    "calib_thermal --rgb_intrinsics=rgb_intrinsic.txt "
    "[--thermal_intrinsics=thermal_intrinsic.txt]\n"
    "    --frames=rgb.jpg,depth.png,thermal.jpg [--frames=...] | "
    "--frames_list=frames.txt |\n"
    "    --bag=FILE --rgb_topic=T --depth_topic=T --thermal_topic=T "
    "[--rgb_info_topic=T --thermal_info_topic=T]\n"
    "    --board=chessboard:6x5:0.0205 [--out_dir=DIR]\n"
    "Thermal-to-RGB calibration: chessboard corners in the RGB image are "
    "lifted to 3-D with the depth\n"
    "image, the same corners are found in the thermal image, and the thermal "
    "intrinsics and\n"
    "thermal_from_rgb (p_in_thermal = thermal_from_rgb * p_in_rgb) are "
    "solved; the thermal image is\n"
    "then warped into the RGB image.\n"
    "calib_thermal --align --camera_model=camera_model.txt "
    "--rgb_intrinsics=rgb_intrinsic.txt\n"
    "    --frames=... | --frames_list=frames.txt [--out_dir=DIR]\n"
    "Aligns new frames with a saved calibration: writes "
    "DIR/aligned/NNNN_thermal_to_rgb.png and NNNN_combined.png.";

struct LoadedFrame {
  std::string name;
  FrameTriplet paths;
  cv::Mat rgb, depth, thermal;
  thermal_rgb::LiftResult lift;
  std::vector<Eigen::Vector2d> rgb_px, thermal_px;
};

// The thermal.yaml text: the thermal camera as a ROS camera_info (so that it
// reads back as --thermal_intrinsics, and in ROS), then thermal_from_rgb with
// its covariance and the fit's figures.
std::string ThermalYaml(const CameraInfo& info,
                        const thermal_rgb::Result& result) {
  std::ostringstream out;
  out << CameraInfoToRosYaml(info);
  auto list = [](const auto& values) {
    std::string s = "[";
    for (size_t i = 0; i < values.size(); ++i) {
      s += (i ? ", " : "") + FormatDouble(values[i]);
    }
    return s + "]";
  };
  const Rigid3& pose = result.thermal_from_rgb;
  const Eigen::Quaterniond q = pose.rotation.w() < 0
                                   ? Eigen::Quaterniond(-pose.rotation.coeffs())
                                   : pose.rotation;
  out << "# p_in_thermal = thermal_from_rgb * p_in_rgb (m)\n"
      << "thermal_from_rgb:\n"
      << "  quaternion_xyzw: "
      << list(std::vector<double>{q.x(), q.y(), q.z(), q.w()}) << "\n"
      << "  translation_m: "
      << list(std::vector<double>{
             pose.translation.x(), pose.translation.y(), pose.translation.z()})
      << "\n";
  const Eigen::Matrix4d m = pose.ToMatrix4();
  std::vector<double> row_major;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) row_major.push_back(m(r, c));
  out << "  matrix: {rows: 4, cols: 4, data: " << list(row_major) << "}\n";
  if (result.has_covariance) {
    std::vector<double> cov;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) cov.push_back(result.pose_covariance(r, c));
    const thermal_rgb::PresentedPose p =
        thermal_rgb::PresentPose(pose, &result.pose_covariance);
    out << "  # over [small rotation about the thermal axes (rad), translation "
           "(m)]\n"
        << "  covariance: {rows: 6, cols: 6, data: " << list(cov) << "}\n"
        << "  sigma_rotation_vector_deg: "
        << list(std::vector<double>(p.rotation_sigma_deg.data(),
                                    p.rotation_sigma_deg.data() + 3))
        << "\n"
        << "  sigma_translation_mm: "
        << list(std::vector<double>(p.translation_sigma_mm.data(),
                                    p.translation_sigma_mm.data() + 3))
        << "\n";
  }
  if (!result.free_params.empty() && result.intrinsics_covariance.size()) {
    std::vector<std::string> names;
    for (int i : result.free_params) {
      names.push_back(ParamNames(thermal_rgb::kThermalModel)[i]);
    }
    std::vector<double> cov;
    const int k = static_cast<int>(result.free_params.size());
    for (int r = 0; r < k; ++r)
      for (int c = 0; c < k; ++c)
        cov.push_back(result.intrinsics_covariance(r, c));
    out << "thermal_intrinsics_covariance:\n  parameters: [";
    for (size_t i = 0; i < names.size(); ++i)
      out << (i ? ", " : "") << names[i];
    out << "]\n  matrix: {rows: " << k << ", cols: " << k
        << ", data: " << list(cov) << "}\n";
  }
  out << "rms_px: " << FormatDouble(result.rms_px) << "\n"
      << "inlier_rms_px: " << FormatDouble(result.inlier_rms_px) << "\n"
      << "num_corners: " << result.num_used << "\n"
      << "num_outliers: " << result.num_outliers << "\n";
  return out.str();
}

// The flags that say what the inputs are and how to read them.
struct InputFlags {
  BoardSpec board;
  ThermalPolarity polarity = ThermalPolarity::kAuto;
  LossType loss = LossType::kNone;
  thermal_rgb::LiftOptions lift_options;
};

// The helpers below return kExitSuccess to go on, or Fail's exit status (the
// message already printed) for Run to return.

// Checks --board, the frames flags, --depth_scale, --lift, --thermal_polarity,
// --loss and --kernel_size into *parsed.
int ParseInputFlags(const std::vector<std::string>& frames_flags,
                    InputFlags* parsed) {
  std::string error;
  BoardSpec& board = parsed->board;
  thermal_rgb::LiftOptions& lift_options = parsed->lift_options;
  if (const int status = CheckThermalBagFlags(!frames_flags.empty() ||
                                              !FLAGS_frames_list.empty()))
    return status;
  if (FLAGS_rgb_intrinsics.empty() && FLAGS_rgb_info_topic.empty()) {
    return Fail(kExitUsageError,
                "--rgb_intrinsics is required (rgb_intrinsic.txt or an "
                "ost.yaml from calib_camera; with --bag, or --rgb_info_topic)");
  }
  if (FLAGS_board.empty()) {
    return Fail(kExitUsageError,
                "--board is required, e.g. --board=chessboard:6x5:0.0205");
  }
  if (!ParseBoardSpec(FLAGS_board, &board, &error)) {
    return Fail(kExitUsageError, "--board: " + error);
  }
  if (board.kind != BoardKind::kChessboard) {
    return Fail(kExitUsageError,
                "--board: calib_thermal needs a chessboard (a heated ChArUco "
                "board's markers do not show in a thermal image)");
  }
  if (const int status = CheckTripletFlags(
          frames_flags, FLAGS_frames_list, FLAGS_bag, FLAGS_depth_scale))
    return status;
  const auto lift_method = thermal_rgb::LiftMethodFromName(FLAGS_lift);
  if (!lift_method) {
    return Fail(kExitUsageError,
                "--lift must be plane or window, got '" +
                    PrintableText(FLAGS_lift) + "'");
  }
  const auto polarity = ThermalPolarityFromName(FLAGS_thermal_polarity);
  if (!polarity) {
    return Fail(kExitUsageError,
                "--thermal_polarity must be auto, normal or inverted, got '" +
                    PrintableText(FLAGS_thermal_polarity) + "'");
  }
  const auto loss = LossTypeFromName(FLAGS_loss);
  if (!loss) {
    return Fail(kExitUsageError,
                "--loss must be one of " + LossTypeNames() + ", got '" +
                    PrintableText(FLAGS_loss) + "'");
  }
  lift_options.method = *lift_method;
  lift_options.depth_scale_m = FLAGS_depth_scale;
  lift_options.kernel_size = FLAGS_kernel_size;
  if (!lift_options.Check(&error)) {
    return Fail(kExitUsageError, "--kernel_size: " + error);
  }
  parsed->polarity = *polarity;
  parsed->loss = *loss;
  return kExitSuccess;
}

// The solver's flags (--fix, --loss_scale, the sigmas, --max_iterations) into
// *options, and the picture and output flags, each checked before any image
// is read.
int ParseSolverFlags(const BoardSpec& board,
                     LossType loss,
                     thermal_rgb::Options* options_out) {
  std::string error;
  thermal_rgb::Options& options = *options_out;
  options.board = board.board;
  options.fix_intrinsics = FLAGS_fix_intrinsics;
  options.fixed.clear();
  {
    std::stringstream list(FLAGS_fix);
    std::string name;
    while (std::getline(list, name, ',')) {
      if (!name.empty()) options.fixed.push_back(name);
    }
  }
  options.loss = loss;
  options.loss_scale_px = FLAGS_loss_scale;
  options.outlier_sigma = FLAGS_outlier_sigma;
  options.depth_sigma_m = FLAGS_depth_sigma_m;
  options.rgb_sigma_px = FLAGS_rgb_sigma_px;
  options.solve.max_iterations = FLAGS_max_iterations;
  options.solve.verbose = FLAGS_verbose;
  // The solver's flags, each checked here (before any image is read).
  for (const std::string& name : options.fixed) {
    if (!ParamIndex(thermal_rgb::kThermalModel, name)) {
      return Fail(kExitUsageError,
                  "--fix: unknown thermal parameter '" + PrintableText(name) +
                      "' (radtan5 has fx, fy, cx, cy, k1, k2, p1, p2, k3)");
    }
  }
  if (!(FLAGS_loss_scale >= 0.0 && std::isfinite(FLAGS_loss_scale))) {
    return Fail(kExitUsageError,
                "--loss_scale must be >= 0 (px; 0 = automatic)");
  }
  if (!(FLAGS_outlier_sigma >= 0.0 && std::isfinite(FLAGS_outlier_sigma))) {
    return Fail(kExitUsageError, "--outlier_sigma must be >= 0");
  }
  if (!(FLAGS_depth_sigma_m >= 0.0 && std::isfinite(FLAGS_depth_sigma_m))) {
    return Fail(kExitUsageError, "--depth_sigma_m must be >= 0 (m; 0 = off)");
  }
  if (!(FLAGS_rgb_sigma_px > 0.0 && std::isfinite(FLAGS_rgb_sigma_px))) {
    return Fail(kExitUsageError, "--rgb_sigma_px must be > 0");
  }
  if (!options.solve.Check(&error)) {
    return Fail(kExitUsageError, "--max_iterations: " + error);
  }
  if (FLAGS_max_frame_pictures < 0) {
    return Fail(kExitUsageError, "--max_frame_pictures must be >= 0");
  }
  if (!(FLAGS_alpha >= 0.0 && FLAGS_alpha <= 1.0)) {
    return Fail(kExitUsageError, "--alpha must be in [0, 1]");
  }
  if (FLAGS_out_dir.empty()) {
    return Fail(kExitUsageError, "--out_dir must not be empty");
  }

  return kExitSuccess;
}

// The files the run reads that are named by flags (the frames' images are
// added once the triplets are known).
std::vector<NamedPath> InputFlagFiles() {
  return {{"--rgb_intrinsics", FLAGS_rgb_intrinsics},
          {"--thermal_intrinsics", FLAGS_thermal_intrinsics},
          {"--frames_list", FLAGS_frames_list},
          {"--bag", FLAGS_bag},
          {"--ground_truth", FLAGS_ground_truth}};
}

// The outputs whose names are known before any work: the fixed files of
// --out_dir (the pictures' names come later; AtomicFileSet still refuses to
// replace an input with them).
std::vector<NamedPath> FixedOutputs() {
  std::vector<NamedPath> outputs;
  for (const char* name : {"camera_model.txt",
                           "thermal.yaml",
                           "thermal_to_rgb.png",
                           "combined.png",
                           "report.json",
                           "report.html"}) {
    outputs.push_back({std::string("--out_dir's ") + name,
                       (std::filesystem::path(FLAGS_out_dir) / name).string()});
  }
  return outputs;
}

// The frame triplets of --frames or --frames_list (none for --bag), after checking that every
// file named on the command line is one (usage error, exit 2) and that
// --out_dir can take files and none of its outputs is an input.
int ReadTriplets(const std::vector<std::string>& frames_flags,
                 std::vector<FrameTriplet>* triplets_out) {
  std::string error;
  std::vector<FrameTriplet>& triplets = *triplets_out;
  std::vector<NamedPath> inputs = InputFlagFiles();
  if (const int status = CheckInputsExist(inputs)) return status;
  if (const int status = CheckOutDirWritable("--out_dir", FLAGS_out_dir))
    return status;
  if (FLAGS_bag.empty()) {  // --bag's triplets come later, from the bag
    if (const int status =
            ParseTriplets(frames_flags, FLAGS_frames_list, &triplets, &inputs))
      return status;
  }
  const std::string clash = OutputClash(FixedOutputs(), inputs);
  if (!clash.empty()) return Fail(kExitUsageError, clash);
  return kExitSuccess;
}

// Reads --rgb_intrinsics and the optional --thermal_intrinsics guess (its
// parameters as radtan5 and the image size it names, zero when none).
int ReadCameras(CameraSpec* rgb_out,
                std::optional<std::vector<double>>* thermal_guess_out,
                Eigen::Vector2i* thermal_file_size_out) {
  std::string error;
  CameraSpec& rgb = *rgb_out;
  if (!FLAGS_rgb_intrinsics.empty() &&  // else --bag's --rgb_info_topic
      !ReadCameraFile("--rgb_intrinsics", FLAGS_rgb_intrinsics, &rgb, &error)) {
    return FailOnFile(FLAGS_rgb_intrinsics, error);
  }
  std::optional<std::vector<double>>& thermal_guess = *thermal_guess_out;
  Eigen::Vector2i& thermal_file_size = *thermal_file_size_out;
  if (!FLAGS_thermal_intrinsics.empty()) {
    CameraSpec guess;
    if (!ReadCameraFile(
            "--thermal_intrinsics", FLAGS_thermal_intrinsics, &guess, &error)) {
      return FailOnFile(FLAGS_thermal_intrinsics, error);
    }
    if (guess.type == CameraModelType::kPinhole) {
      guess.params.resize(NumParams(thermal_rgb::kThermalModel), 0.0);
    } else if (guess.type != thermal_rgb::kThermalModel) {
      return Fail(kExitDataError,
                  "--thermal_intrinsics: " + FLAGS_thermal_intrinsics +
                      " is a " + CameraModelName(guess.type) +
                      " camera; the thermal camera is calibrated as radtan5 "
                      "(plumb_bob), the model of camera_model.txt");
    }
    thermal_guess = guess.params;
    thermal_file_size = guess.image_size;
  }

  return kExitSuccess;
}

// Reads frame f's three images into *frame and checks them: a 16-bit depth of
// the RGB image's size, and the same image sizes as the first frame (frame 0
// sets *rgb_size and *thermal_size).
int ReadFrame(const std::vector<FrameTriplet>& triplets,
              size_t f,
              Eigen::Vector2i* rgb_size_out,
              Eigen::Vector2i* thermal_size_out,
              LoadedFrame* frame_out) {
  std::string error;
  LoadedFrame& frame = *frame_out;
  Eigen::Vector2i& rgb_size = *rgb_size_out;
  Eigen::Vector2i& thermal_size = *thermal_size_out;
  frame.paths = triplets[f];
  frame.name = "frame " + std::to_string(f) + " (" +
               std::filesystem::path(triplets[f].rgb).filename().string() + ")";
  if (!ReadTripletImages(
          frame.paths, &frame.rgb, &frame.depth, &frame.thermal, &error)) {
    return Fail(kExitDataError, error);
  }
  const Eigen::Vector2i this_rgb(frame.rgb.cols, frame.rgb.rows);
  const Eigen::Vector2i this_thermal(frame.thermal.cols, frame.thermal.rows);
  if (f == 0) {
    rgb_size = this_rgb;
    thermal_size = this_thermal;
  } else if (this_rgb != rgb_size || this_thermal != thermal_size) {
    return Fail(kExitDataError,
                frame.name + ": images are " +
                    ImageSizeText(this_rgb.x(), this_rgb.y()) + " (RGB) and " +
                    ImageSizeText(this_thermal.x(), this_thermal.y()) +
                    " (thermal), the first frame's " +
                    ImageSizeText(rgb_size.x(), rgb_size.y()) + " and " +
                    ImageSizeText(thermal_size.x(), thermal_size.y()));
  }
  return kExitSuccess;
}

// Reads every frame and detects the board in its RGB and thermal images:
// frames with both detections go to *frames (their detections' descriptions
// to stderr: progress), the others to *skipped with the reason; *rgb_size and
// *thermal_size are the images' sizes.
int LoadFrames(const std::vector<FrameTriplet>& triplets,
               const BoardSpec& board,
               ThermalPolarity polarity,
               std::vector<LoadedFrame>* frames_out,
               std::vector<std::string>* skipped_out,
               Eigen::Vector2i* rgb_size_out,
               Eigen::Vector2i* thermal_size_out) {
  ChessboardOptions chessboard;
  chessboard.cols = board.board.cols;
  chessboard.rows = board.board.rows;
  ThermalDetectionOptions thermal_detection;
  thermal_detection.polarity = polarity;
  std::vector<LoadedFrame>& frames = *frames_out;
  std::vector<std::string>& skipped = *skipped_out;
  for (size_t f = 0; f < triplets.size(); ++f) {
    LoadedFrame frame;
    const int status =
        ReadFrame(triplets, f, rgb_size_out, thermal_size_out, &frame);
    if (status != kExitSuccess) return status;
    // Detection.
    const BoardDetection rgb_detection =
        DetectBoard(frame.rgb, board, chessboard, frame.paths.rgb);
    if (!rgb_detection.found) {
      skipped.push_back(frame.name + ": " + frame.paths.rgb +
                        ": no board in the RGB image: " + rgb_detection.reason);
      continue;
    }
    const ThermalDetection thermal_found =
        DetectThermalChessboard(frame.thermal,
                                board.board.cols,
                                board.board.rows,
                                thermal_detection,
                                frame.paths.thermal);
    if (!thermal_found.found) {
      skipped.push_back(
          frame.name + ": " + frame.paths.thermal +
          ": no board in the thermal image: " + thermal_found.reason);
      continue;
    }
    for (const auto& c : rgb_detection.corners) frame.rgb_px.push_back(*c);
    frame.thermal_px = thermal_found.corners;
    if (frame.rgb_px.size() != frame.thermal_px.size()) {
      skipped.push_back(
          frame.name + ": " + std::to_string(frame.rgb_px.size()) +
          " corners in the RGB image, " +
          std::to_string(frame.thermal_px.size()) + " in the thermal image");
      continue;
    }
    std::cerr << rgb_detection.description << "\n"
              << thermal_found.description << "\n";
    frames.push_back(std::move(frame));
  }
  return kExitSuccess;
}

// --bag: the bag's kept triplets as frames (their images named by bag, topic
// and stamp, in *triplets too), and the cameras of its camera_info topics.
int LoadBagFrames(const InputFlags& flags,
                  ThermalBagData* bag,
                  std::vector<FrameTriplet>* triplets,
                  CameraSpec* rgb,
                  std::optional<std::vector<double>>* thermal_guess,
                  Eigen::Vector2i* thermal_file_size,
                  std::vector<LoadedFrame>* frames,
                  std::vector<std::string>* skipped) {
  const int status = LoadThermalBag(
      flags.board, flags.polarity, flags.lift_options.depth_scale_m, bag);
  if (status != kExitSuccess) return status;
  if (bag->rgb_camera) *rgb = *bag->rgb_camera;
  if (bag->thermal_camera) {
    *thermal_guess = bag->thermal_camera->params;
    *thermal_file_size = bag->thermal_camera->image_size;
  }
  skipped->insert(skipped->end(), bag->skipped.begin(), bag->skipped.end());
  for (ThermalBagFrame& b : bag->frames) {
    LoadedFrame frame;
    frame.name = b.name;
    frame.paths = {b.rgb_label, b.depth_label, b.thermal_label, 0};
    frame.rgb = std::move(b.rgb);
    frame.depth = std::move(b.depth);
    frame.thermal = std::move(b.thermal);
    frame.rgb_px = std::move(b.rgb_px);
    frame.thermal_px = std::move(b.thermal_px);
    std::cerr << b.rgb_description << "\n" << b.thermal_description << "\n";
    triplets->push_back(frame.paths);
    frames->push_back(std::move(frame));
  }
  return kExitSuccess;
}

// Checks the cameras' files against the images' sizes (an RGB camera without
// a size takes the images') and their principal points inside the images.
int CheckCameraSizes(const Eigen::Vector2i& rgb_size,
                     const Eigen::Vector2i& thermal_size,
                     const Eigen::Vector2i& thermal_file_size,
                     const std::optional<std::vector<double>>& thermal_guess,
                     CameraSpec* rgb_out) {
  CameraSpec& rgb = *rgb_out;
  if (rgb.image_size.x() == 0) {
    rgb.image_size = rgb_size;
  } else if (rgb.image_size != rgb_size) {
    return Fail(kExitDataError,
                "--rgb_intrinsics: " + FLAGS_rgb_intrinsics + " is for " +
                    ImageSizeText(rgb.image_size.x(), rgb.image_size.y()) +
                    " images, the RGB images are " +
                    ImageSizeText(rgb_size.x(), rgb_size.y()));
  }
  if (thermal_file_size.x() != 0 && thermal_file_size != thermal_size) {
    return Fail(
        kExitDataError,
        "--thermal_intrinsics: " + FLAGS_thermal_intrinsics + " is for " +
            ImageSizeText(thermal_file_size.x(), thermal_file_size.y()) +
            " images, the thermal images are " +
            ImageSizeText(thermal_size.x(), thermal_size.y()));
  }
  // A principal point outside the image: the intrinsics are for another
  // camera or resolution.
  auto principal_point_inside = [](const std::vector<double>& p,
                                   const Eigen::Vector2i& size) {
    return p[2] > 0 && p[3] > 0 && p[2] < size.x() && p[3] < size.y();
  };
  if (!principal_point_inside(rgb.params, rgb_size)) {
    return Fail(kExitDataError,
                "--rgb_intrinsics: " + FLAGS_rgb_intrinsics +
                    ": the principal point (" + FormatFixed(rgb.params[2], 1) +
                    ", " + FormatFixed(rgb.params[3], 1) + ") is outside the " +
                    ImageSizeText(rgb_size.x(), rgb_size.y()) +
                    " RGB image: intrinsics of another camera or resolution?");
  }
  if (thermal_guess && !principal_point_inside(*thermal_guess, thermal_size)) {
    return Fail(kExitDataError,
                "--thermal_intrinsics: " + FLAGS_thermal_intrinsics +
                    ": the principal point (" +
                    FormatFixed((*thermal_guess)[2], 1) + ", " +
                    FormatFixed((*thermal_guess)[3], 1) + ") is outside the " +
                    ImageSizeText(thermal_size.x(), thermal_size.y()) +
                    " thermal image: intrinsics of another camera?");
  }

  return kExitSuccess;
}

// Lifts each frame's RGB corners to 3-D with its depth: the lifted frames'
// observations go to *observations (their frame indices to *used), the
// others to *skipped; adds the corners without depth to *num_dropped. Each
// lifted frame's line goes to stderr (progress).
void LiftFrames(const CameraSpec& rgb,
                const BoardSpec& board,
                const thermal_rgb::LiftOptions& lift_options,
                std::vector<LoadedFrame>* frames_out,
                std::vector<std::string>* skipped_out,
                std::vector<thermal_rgb::FrameObservations>* observations_out,
                std::vector<int>* used_out,
                int* num_dropped) {
  std::vector<LoadedFrame>& frames = *frames_out;
  std::vector<std::string>& skipped = *skipped_out;
  std::vector<thermal_rgb::FrameObservations>& observations = *observations_out;
  std::vector<int>& used = *used_out;  // index into frames per observation
  for (size_t f = 0; f < frames.size(); ++f) {
    LoadedFrame& frame = frames[f];
    frame.lift = thermal_rgb::LiftCorners(rgb,
                                          frame.depth,
                                          board.board.cols,
                                          board.board.rows,
                                          frame.rgb_px,
                                          lift_options);
    if (!frame.lift.failure.empty()) {
      skipped.push_back(frame.name + ": " + frame.paths.depth + ": " +
                        frame.lift.failure);
      continue;
    }
    *num_dropped += frame.lift.num_dropped;
    thermal_rgb::FrameObservations o;
    o.name = frame.name;
    o.rgb_px = frame.rgb_px;
    o.p_in_rgb = frame.lift.p_in_rgb;
    o.thermal_px = frame.thermal_px;
    observations.push_back(o);
    used.push_back(static_cast<int>(f));
    std::cerr << frame.name << ": lifted "
              << frame.rgb_px.size() - frame.lift.num_dropped << " of "
              << frame.rgb_px.size() << " corners ("
              << thermal_rgb::LiftMethodName(lift_options.method);
    if (frame.lift.plane) {
      std::cerr << ", board plane from " << frame.lift.plane->num_pixels
                << " depth pixels, RMS "
                << FormatFixed(frame.lift.plane->rms_m * 1e3, 2) << " mm";
    }
    if (frame.lift.num_filled) {
      std::cerr << ", " << frame.lift.num_filled << " filled from the window";
    }
    std::cerr << ")\n";
  }
}

// Fails unless the lifted boards' median square is within 10 % of --board's.
int CheckLiftedSquares(
    const std::vector<thermal_rgb::FrameObservations>& observations,
    const PlanarBoard& board) {
  // The lifted board must have the board's squares: a wrong --depth_scale,
  // RGB intrinsics of another resolution or a wrong --board square size shows
  // as a scaled board (and would give a scaled thermal_from_rgb).
  {
    std::vector<double> ratios;
    for (const thermal_rgb::FrameObservations& o : observations) {
      for (int r = 0; r < board.rows; ++r) {
        for (int c = 0; c < board.cols; ++c) {
          const int i = r * board.cols + c;
          for (int j : {c + 1 < board.cols ? i + 1 : -1,
                        r + 1 < board.rows ? i + board.cols : -1}) {
            if (j < 0 || !o.p_in_rgb[i] || !o.p_in_rgb[j]) continue;
            ratios.push_back((*o.p_in_rgb[i] - *o.p_in_rgb[j]).norm() /
                             board.square_m);
          }
        }
      }
    }
    if (!ratios.empty()) {
      const double ratio = Median(std::move(ratios));
      if (!(ratio > 0.9 && ratio < 1.1)) {
        return Fail(kExitDataError,
                    "the board lifted with the depth has " +
                        FormatFixed(ratio * board.square_m * 1e3, 2) +
                        " mm squares, --board says " +
                        FormatFixed(board.square_m * 1e3, 2) +
                        " mm: check --depth_scale (" +
                        FormatDouble(FLAGS_depth_scale) +
                        " m per unit), --rgb_intrinsics and the square size "
                        "of --board");
      }
    }
  }
  return kExitSuccess;
}

// The report's options: the command line, the inputs, the skipped frames
// and the --ground_truth camera model when given.
int MakeReportOptions(const std::string& command_line,
                      const BoardSpec& board,
                      const CameraSpec& rgb,
                      const thermal_rgb::LiftOptions& lift_options,
                      size_t num_triplets,
                      int num_used_frames,
                      const std::vector<std::string>& skipped,
                      thermal_rgb::ReportOptions* report_options_out) {
  std::string error;
  thermal_rgb::ReportOptions& report_options = *report_options_out;
  report_options.command_line = command_line;
  report_options.inputs = {
      {"rgb_intrinsics",
       FLAGS_rgb_intrinsics + " (" + CameraModelName(rgb.type) + ")"},
      {"thermal_intrinsics",
       FLAGS_thermal_intrinsics.empty() ? "(none: Zhang seed)"
                                        : FLAGS_thermal_intrinsics},
      {"frames",
       std::to_string(num_triplets) + " given, " +
           std::to_string(num_used_frames) + " used"},
      {"board", BoardSpecToString(board)},
      {"lift", thermal_rgb::LiftMethodName(lift_options.method)},
      {"depth_scale", FormatDouble(FLAGS_depth_scale) + " m per unit"}};
  for (const std::string& s : skipped)
    report_options.notes.push_back("skipped " + s);
  if (!FLAGS_ground_truth.empty()) {
    std::string text;
    LabCameraModel truth;
    if (!ReadTextFile(FLAGS_ground_truth, &text, &error) ||
        !ParseLabCameraModel(text, FLAGS_ground_truth, &truth, &error)) {
      return FailOnFile(FLAGS_ground_truth, "--ground_truth: " + error);
    }
    std::vector<double> p(truth.intrinsic.begin(), truth.intrinsic.end());
    p.insert(p.end(), truth.distortion.begin(), truth.distortion.end());
    report_options.truth_params = p;
    report_options.truth_thermal_from_rgb = truth.thermal_from_rgb;
  }
  return kExitSuccess;
}

// Warps the used frames' thermal images into their RGB images: the first
// gives thermal_to_rgb.png and combined.png, the first --max_frame_pictures
// their frame pictures, added to *files and *report.
int AddPictures(const std::vector<LoadedFrame>& frames,
                const std::vector<int>& used,
                const CameraSpec& rgb,
                const Eigen::Vector2i& thermal_size,
                const BoardSpec& board,
                const thermal_rgb::Result& result,
                Report* report,
                AtomicFileSet* files) {
  const std::string out = FLAGS_out_dir;
  CameraSpec thermal_camera{
      thermal_rgb::kThermalModel, result.params, thermal_size};
  thermal_rgb::WarpOptions warp_options;
  warp_options.depth_scale_m = FLAGS_depth_scale;
  const thermal_rgb::ThermalToRgbWarper warper(
      rgb, thermal_camera, result.thermal_from_rgb, warp_options);
  auto plane_fill =
      [](const LoadedFrame& frame) -> std::optional<thermal_rgb::PlaneFill> {
    if (!frame.lift.plane) return std::nullopt;
    thermal_rgb::PlaneFill fill;
    fill.normal_in_rgb = frame.lift.plane->normal;
    fill.offset_m = frame.lift.plane->offset_m;
    fill.outline_px = frame.lift.plane->outline_px;
    return fill;
  };
  int num_pictures = 0;
  for (size_t k = 0; k < used.size(); ++k) {
    const LoadedFrame& frame = frames[used[k]];
    cv::Mat thermal8;
    std::string why;
    if (!ThermalTo8Bit(frame.thermal, &thermal8, &why)) {
      return Fail(kExitDataError, frame.paths.thermal + ": " + why);
    }
    const auto fill = plane_fill(frame);
    cv::Mat valid;
    const cv::Mat warped8 =
        warper.Warp(frame.depth, thermal8, fill ? &*fill : nullptr, &valid);
    if (k == 0) {
      cv::Mat valid_raw;
      // thermal_to_rgb.png keeps the thermal image's levels (8 or 16 bit,
      // one channel); a colour thermal image is warped as its grey version.
      const bool raw_ok =
          frame.thermal.type() == CV_8UC1 || frame.thermal.type() == CV_16UC1;
      const cv::Mat warped = warper.Warp(frame.depth,
                                         raw_ok ? frame.thermal : thermal8,
                                         fill ? &*fill : nullptr,
                                         &valid_raw);
      files->Add(out + "/thermal_to_rgb.png", EncodePng(warped));
      const cv::Mat combined =
          thermal_rgb::CombinedOverlay(frame.rgb, warped8, valid, FLAGS_alpha);
      const std::string combined_png = EncodePng(combined);
      files->Add(out + "/combined.png", combined_png);
      report->images.push_back(
          {"combined.png",
           frame.name +
               ": the RGB image with the warped thermal image in "
               "JET colours (alpha " +
               FormatFixed(FLAGS_alpha, 2) + ")",
           combined_png});
    }
    if (num_pictures >= FLAGS_max_frame_pictures) continue;
    ++num_pictures;
    const cv::Mat alignment =
        thermal_rgb::EdgeAlignmentImage(frame.rgb, warped8, valid);
    const auto pictures = thermal_rgb::MakeFramePictures(result,
                                                         static_cast<int>(k),
                                                         frame.rgb,
                                                         thermal8,
                                                         frame.rgb_px,
                                                         frame.thermal_px,
                                                         board.board.cols,
                                                         alignment,
                                                         report);
    for (const auto& [name, bytes] : pictures)
      files->Add(out + "/" + name, bytes);
  }

  return kExitSuccess;
}

// Adds camera_model.txt, thermal.yaml, report.json and report.html to *files
// and writes them all.
int WriteFiles(const thermal_rgb::Result& result,
               const Eigen::Vector2i& thermal_size,
               const Report& report,
               AtomicFileSet* files) {
  const std::string out = FLAGS_out_dir;
  std::string error;
  LabCameraModel model;
  std::copy(result.params.begin(),
            result.params.begin() + 4,
            model.intrinsic.begin());
  std::copy(
      result.params.begin() + 4, result.params.end(), model.distortion.begin());
  model.thermal_from_rgb = result.thermal_from_rgb;
  CameraInfo info;
  info.camera_name = "thermal";
  info.image_width = thermal_size.x();
  info.image_height = thermal_size.y();
  info.distortion_model = "plumb_bob";
  info.camera_matrix = K(result.params.data());
  info.distortion_coefficients =
      OpenCVDistortion(thermal_rgb::kThermalModel, result.params.data());
  info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
  if (!CheckCameraInfo(info, &error)) return Fail(kExitDataError, error);
  files->Add(out + "/camera_model.txt", LabCameraModelToText(model));
  files->Add(out + "/thermal.yaml", ThermalYaml(info, result));
  files->Add(out + "/report.json",
             ReportToJson(report, MaxReportRows()).dump(2) + "\n");
  files->Add(out + "/report.html", ReportToHtml(report, out, MaxReportRows()));
  if (!files->Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);

  return kExitSuccess;
}

// Prints thermal_from_rgb, the report's text, the fit's summary and the
// error against the ground truth when given.
void PrintSummary(const thermal_rgb::Result& result,
                  const Report& report,
                  const thermal_rgb::ReportOptions& report_options,
                  int num_used_frames,
                  int num_dropped) {
  const std::string out = FLAGS_out_dir;
  std::cout << "thermal_from_rgb (p_in_thermal = thermal_from_rgb * "
               "p_in_rgb, m):\n"
            << FormatMatrixNumpy(result.thermal_from_rgb.ToMatrix4(), 8)
            << "\n\n"
            << ReportToText(report, MaxTextRows());
  const thermal_rgb::PresentedPose p = thermal_rgb::PresentPose(
      result.thermal_from_rgb,
      result.has_covariance ? &result.pose_covariance : nullptr);
  std::cout << "\nthermal RMS " << FormatFixed(result.rms_px, 3) << " px ("
            << FormatFixed(result.inlier_rms_px, 3) << " px without the "
            << result.num_outliers << " outliers), " << result.num_used
            << " corners in " << num_used_frames << " frame(s), " << num_dropped
            << " corner(s) dropped without depth; rotation "
            << FormatFixed(p.angle_deg, 2)
            << " deg; corner order: " << result.num_reversed_frames << " of "
            << num_used_frames << " frame(s) reversed\n"
            << result.intrinsics_note << "\n";
  if (report_options.truth_thermal_from_rgb) {
    const Rigid3& truth = *report_options.truth_thermal_from_rgb;
    const Eigen::Vector3d dr = RotationVectorFromQuaternion(
        result.thermal_from_rgb.rotation * truth.rotation.inverse());
    const Eigen::Vector3d dt =
        result.thermal_from_rgb.translation - truth.translation;
    std::cout << "against the ground truth: rotation error "
              << FormatFixed(dr.norm() * 180.0 / M_PI, 3)
              << " deg, translation error " << FormatFixed(dt.norm() * 1e3, 2)
              << " mm";
    if (result.has_covariance) {
      std::cout << " (per axis in sigmas:";
      for (int i = 0; i < 3; ++i) {
        std::cout << " "
                  << FormatFixed(
                         dr[i] / std::sqrt(result.pose_covariance(i, i)), 1);
      }
      for (int i = 0; i < 3; ++i) {
        std::cout << " "
                  << FormatFixed(dt[i] / std::sqrt(result.pose_covariance(
                                             3 + i, 3 + i)),
                                 1);
      }
      std::cout << ")";
    }
    std::cout << "\n";
  }
  std::cout << "wrote " << out << "/camera_model.txt, thermal.yaml, "
            << "thermal_to_rgb.png, combined.png, report.json, report.html\n";
}

int Run(int argc, char** argv) {
  const std::string command_line = CommandLineString(argc, argv);
  const std::vector<std::string> frames_flags = AllFramesFlags(argc, argv);
  ParseAppCommandLine(kUsage, &argc, &argv, /*repeatable=*/{"frames"});
  if (AlignRequested()) return RunAlign(frames_flags);  // apps/thermal_align.h
  if (const int status = CheckNoAlignOnlyFlags()) return status;
  std::string error;
  InputFlags flags;
  int status = ParseInputFlags(frames_flags, &flags);
  if (status != kExitSuccess) return status;
  const BoardSpec& board = flags.board;
  thermal_rgb::Options options;
  status = ParseSolverFlags(board, flags.loss, &options);
  if (status != kExitSuccess) return status;
  std::vector<FrameTriplet> triplets;
  status = ReadTriplets(frames_flags, &triplets);
  if (status != kExitSuccess) return status;
  CameraSpec rgb;
  std::optional<std::vector<double>> thermal_guess;
  Eigen::Vector2i thermal_file_size = Eigen::Vector2i::Zero();
  status = ReadCameras(&rgb, &thermal_guess, &thermal_file_size);
  if (status != kExitSuccess) return status;

  std::vector<LoadedFrame> frames;
  std::vector<std::string> skipped;
  Eigen::Vector2i rgb_size = Eigen::Vector2i::Zero();
  Eigen::Vector2i thermal_size = Eigen::Vector2i::Zero();
  ThermalBagData bag;
  if (FLAGS_bag.empty()) {
    status = LoadFrames(triplets,
                        board,
                        flags.polarity,
                        &frames,
                        &skipped,
                        &rgb_size,
                        &thermal_size);
  } else {
    status = LoadBagFrames(flags,
                           &bag,
                           &triplets,
                           &rgb,
                           &thermal_guess,
                           &thermal_file_size,
                           &frames,
                           &skipped);
    rgb_size = bag.rgb_size;
    thermal_size = bag.thermal_size;
  }
  if (status != kExitSuccess) return status;
  if (triplets.empty() && FLAGS_bag.empty())
    return Fail(kExitUsageError, "no frames given");
  status = CheckCameraSizes(
      rgb_size, thermal_size, thermal_file_size, thermal_guess, &rgb);
  if (status != kExitSuccess) return status;

  std::vector<thermal_rgb::FrameObservations> observations;
  std::vector<int> used;  // index into frames per observation
  int num_dropped = 0;
  LiftFrames(rgb,
             board,
             flags.lift_options,
             &frames,
             &skipped,
             &observations,
             &used,
             &num_dropped);
  status = CheckLiftedSquares(observations, board.board);
  if (status != kExitSuccess) return status;
  std::vector<std::string> agreements;
  thermal_rgb::DropFramesWhoseDepthDisagrees(
      rgb, board.board, &observations, &used, &skipped, &agreements);
  for (const std::string& line : agreements) std::cerr << line << "\n";
  for (const std::string& s : skipped) std::cerr << "skipped " << s << "\n";
  if (observations.empty()) {
    return Fail(kExitDataError,
                "no usable frame: " + std::to_string(triplets.size()) +
                    " given, " + std::to_string(skipped.size()) +
                    " skipped (see above)");
  }

  options.thermal_image_size = thermal_size;
  options.rgb = rgb;
  options.thermal_guess = thermal_guess;
  // The flags were checked above; what is left is the data (the guess).
  if (!options.Check(&error)) {
    return Fail(kExitDataError, "--thermal_intrinsics: " + error);
  }
  const thermal_rgb::Result result =
      thermal_rgb::Calibrate(observations, options);
  if (!result.ok) {
    for (const std::string& w : result.warnings)
      std::cerr << "warning: " << w << "\n";
    return Fail(kExitDataError, "calibration failed: " + result.message);
  }

  int num_used_frames = 0;
  for (const thermal_rgb::FrameResult& f : result.frames) {
    num_used_frames += std::isfinite(f.rms_px) ? 1 : 0;
  }
  for (const std::string& w : result.warnings)
    std::cerr << "warning: " << w << "\n";

  thermal_rgb::ReportOptions report_options;
  status = MakeReportOptions(command_line,
                             board,
                             rgb,
                             flags.lift_options,
                             triplets.size(),
                             num_used_frames,
                             skipped,
                             &report_options);
  if (status != kExitSuccess) return status;
  if (!FLAGS_bag.empty()) AddThermalBagInputs(bag, &report_options.inputs);
  Report report = thermal_rgb::MakeReport(result, report_options);

  AtomicFileSet files;
  status = AddPictures(
      frames, used, rgb, thermal_size, board, result, &report, &files);
  if (status != kExitSuccess) return status;
  status = WriteFiles(result, thermal_size, report, &files);
  if (status != kExitSuccess) return status;
  PrintSummary(result, report, report_options, num_used_frames, num_dropped);
  return kExitSuccess;
}

}  // namespace
}  // namespace calib

int main(int argc, char** argv) { return calib::Run(argc, argv); }
