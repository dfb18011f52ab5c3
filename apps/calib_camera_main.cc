// calib_camera: camera intrinsics from chessboard / ChArUco images, a video, a
// ROS bag's image topic or a corners file (docs/calib_camera.md).
#include "apps/app_util.h"
#include "apps/camera_stream_input.h"
#include "apps/report_flags.h"
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/io/atomic_file.h"
#include "core/io/bag.h"
#include "core/io/camera_yaml.h"
#include "core/io/corners_io.h"
#include "core/io/image_file.h"
#include "core/io/text_parsing.h"
#include "core/optim/loss.h"
#include "core/report/number_format.h"
#include "core/report/report_writers.h"
#include "problems/intrinsics/camera_info.h"
#include "problems/intrinsics/intrinsics.h"
#include "problems/intrinsics/intrinsics_report.h"

#include <gflags/gflags.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

DEFINE_string(images,
              "",
              "Images of the board: a folder (its *.png, *.jpg, *.jpeg, "
              "*.bmp, *.tif, *.tiff, *.pgm, *.ppm files, sorted by name) or a "
              "glob ('data/left*.jpg', quoted).");
DEFINE_string(video,
              "",
              "A video file, or a camera device index (0, 1, ...): frames are "
              "kept when the board is in a new place, size or tilt (ROS "
              "camera_calibration's rule), and skipped when blurred or "
              "moving fast.");
DEFINE_string(bag,
              "",
              "A ROS 1 bag: the frames of its image topic (sensor_msgs/Image "
              "or CompressedImage, see --image_topic) are chosen as with "
              "--video.");
DEFINE_string(image_topic,
              "",
              "--bag: the image topic to read, e.g. /camera/image_raw; needed "
              "when the bag has more than one.");
DEFINE_string(corners,
              "",
              "Saved detections: mrcal's corners.vnl (# filename x y level), "
              "as --save_corners writes.");
DEFINE_string(board,
              "",
              "chessboard:COLSxROWS:SQUARE_M (inner corners, as OpenCV's "
              "patternSize; the OpenCV samples are chessboard:9x6:0.025) or "
              "charuco:SQUARES_XxSQUARES_Y:SQUARE_M:MARKER_M:DICT. Required.");
// --model's help, from the model registry (core/camera/camera_model_list.h).
const char* ModelFlagHelp() {
  static const std::string help =
      "Camera model: " + calib::CameraModelNamesText(true) +
      ". A model without a ROS distortion_model writes no ost.yaml "
      "(docs/calib_camera.md).";
  return help.c_str();
}
DEFINE_string(model, "radtan5", ModelFlagHelp());
DEFINE_string(fix,
              "",
              "Parameters held at their closed-form value, comma-separated, "
              "e.g. k3 or k3,p1,p2.");
DEFINE_string(loss,
              "cauchy",
              "Robust loss of each corner's residual: "
              "none|huber|cauchy|soft_l1|tukey|arctan. none = plain least "
              "squares over every corner (cv::calibrateCamera's fit).");
DEFINE_double(loss_scale,
              0.0,
              "Where the loss stops being quadratic (px); 0 = 3 x the robust "
              "residual sigma, at least 0.5 px.");
DEFINE_double(outlier_sigma,
              5.0,
              "A corner is an outlier when its residual exceeds this many "
              "residual sigmas (5: one false alarm in 270000 corners); 0 = "
              "flag none.");
DEFINE_bool(skip_unreadable,
            false,
            "Go on without an image of --images that cannot be read whole "
            "(truncated, not an image, a broken link), a warning in the "
            "report naming it; without it such an image is an error (exit 1).");
DEFINE_int32(threads,
             0,
             "Threads for detection, the refinement and the report's "
             "pictures; " CALIB_THREADS_HELP);
DEFINE_string(save_corners,
              "",
              "Write the detections to this corners.vnl file (mrcal's "
              "format), right after detection.");
DEFINE_string(image_size,
              "",
              "WxH in px, needed with --corners when the images are not at "
              "hand; otherwise read from the images.");
DEFINE_string(verify,
              "",
              "An ost.yaml (or OpenCV camera.yaml) to check on the images "
              "instead of calibrating (ROS cameracheck): per-view PnP error, "
              "linearity and board pose.");
DEFINE_string(out_dir,
              "calibration",
              "Folder for ost.yaml, camera.yaml, report.json, report.html and "
              "the pictures (created if needed).");
DEFINE_string(camera_name, "camera", "camera_name written to ost.yaml.");
DEFINE_string(ground_truth,
              "",
              "Ground truth of synthetic images (calib_synth's "
              "ground_truth.yaml): shown next to the estimates.");
DEFINE_int32(max_view_pictures,
             24,
             "Draw residual pictures for at most this many views (largest "
             "RMS first).");
DEFINE_int32(max_views,
             60,
             "--video, --bag: stop after keeping this many frames.");
DEFINE_int32(
    max_frames,
    0,
    "--video, --bag: read at most this many frames (0 = to the end of a "
    "file or bag; for a live camera, give a limit or stop with "
    "--max_views).");
DEFINE_double(min_difference,
              0.2,
              "--video, --bag: a frame is kept when its board "
              "position/size/skew "
              "differs from every kept one by more than this (ROS: 0.2).");
DEFINE_int32(max_iterations, 100, "Ceres iterations per stage at most.");
DEFINE_bool(verbose, false, "Print Ceres' iteration log.");

namespace calib {
namespace {

constexpr char kUsage[] =
    "calib_camera --images=DIR|GLOB | --video=FILE|DEVICE | --bag=FILE "
    "[--image_topic=TOPIC] | --corners=FILE\n"
    "             --board=chessboard:9x6:0.025 [--model=radtan5] "
    "[--out_dir=calibration]\n"
    "Camera intrinsics from views of a chessboard or ChArUco board: Zhang's "
    "closed form, a robust\n"
    "Ceres refinement and the covariance. Writes ost.yaml (ROS camera_info), "
    "camera.yaml (OpenCV),\n"
    "report.json, report.html and pictures into --out_dir.";

using Frame = CameraFrame;

int NumThreads() {
  if (FLAGS_threads > 0) return FLAGS_threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

// A one-line progress bar on stderr, only when it is a terminal. It writes
// under StandardErrorMutex (image_file.h): while an image is decoded on
// another thread, stderr is the decoder's capture.
class Progress {
 public:
  Progress(const std::string& what, int total)
      : what_(what), total_(total), enabled_(isatty(STDERR_FILENO)) {}
  void Step() {
    const int done = ++done_;
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(StandardErrorMutex());
    const int width = 30;
    const int filled = total_ ? done * width / total_ : width;
    std::cerr << "\r" << what_ << " [" << std::string(filled, '#')
              << std::string(width - filled, ' ') << "] " << done << "/"
              << total_ << std::flush;
    if (done == total_) std::cerr << "\n";
  }

 private:
  std::string what_;
  int total_;
  bool enabled_;
  std::atomic<int> done_{0};
};

// Reads and detects every image, over NumThreads() threads.
std::vector<Frame> DetectImages(const std::vector<std::string>& paths,
                                const BoardSpec& board) {
  std::vector<Frame> frames(paths.size());
  std::atomic<size_t> next{0};
  Progress progress("detecting", static_cast<int>(paths.size()));
  cv::setNumThreads(1);  // one image per thread; OpenCV's own threads off
  auto work = [&]() {
    for (size_t i = next++; i < paths.size(); i = next++) {
      Frame& frame = frames[i];
      frame.path = paths[i];
      frame.name = std::filesystem::path(paths[i]).filename().string();
      cv::Mat image;
      std::string what;
      if (!ReadImageFile(paths[i], cv::IMREAD_GRAYSCALE, &image, &what)) {
        frame.readable = false;
        frame.read_error = paths[i] + ": cannot be read as an image: " + what;
      } else {
        frame.size = Eigen::Vector2i(image.cols, image.rows);
        frame.detection =
            DetectBoard(image, board, ChessboardOptions(), frame.name);
      }
      progress.Step();
    }
  };
  std::vector<std::thread> threads;
  const int count = std::min<int>(NumThreads(), static_cast<int>(paths.size()));
  for (int t = 0; t < count; ++t) threads.emplace_back(work);
  for (std::thread& thread : threads) thread.join();
  return frames;
}

bool ParseImageSize(const std::string& text, Eigen::Vector2i* size) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra))
    return false;
  if (w < 2 || h < 2 || w > 100000 || h > 100000) return false;
  *size = Eigen::Vector2i(w, h);
  return true;
}

intrinsics::View ViewFromCorners(
    const std::string& name,
    const std::vector<std::optional<Eigen::Vector2d>>& corners,
    const std::vector<double>& weights) {
  intrinsics::View view;
  view.name = name;
  for (size_t i = 0; i < corners.size(); ++i) {
    if (!corners[i]) continue;
    view.ids.push_back(static_cast<int>(i));
    view.pixels.push_back(*corners[i]);
    view.weights.push_back(weights.empty() ? 1.0 : weights[i]);
  }
  return view;
}

// The flags, parsed and checked.
struct Setup {
  BoardSpec board_spec;
  CameraModelType model = CameraModelType::kRadtan5;
  intrinsics::Options options;
  Eigen::Vector2i given_size = Eigen::Vector2i::Zero();  // --image_size
};

// --images / --video / --corners / --bag, --board, --model, --loss and the
// options of the solve (--fix, --loss_scale, ...); a usage error names the
// flag.
int ParseProblemFlags(Setup* setup) {
  const int num_sources = !FLAGS_images.empty() + !FLAGS_video.empty() +
                          !FLAGS_corners.empty() + !FLAGS_bag.empty();
  if (num_sources != 1) {
    return Fail(
        kExitUsageError,
        "give exactly one of --images, --video, --corners, --bag (got " +
            std::to_string(num_sources) + ")");
  }
  if (!FLAGS_image_topic.empty() && FLAGS_bag.empty()) {
    return Fail(kExitUsageError, "--image_topic goes with --bag");
  }
  if (!FLAGS_bag.empty() && !BagSupportBuiltIn()) {
    std::string why;
    OpenBag(FLAGS_bag, &why);  // says that calib was built without ROS
    return Fail(kExitUsageError, "--bag: " + why);
  }
  if (FLAGS_board.empty()) {
    return Fail(kExitUsageError,
                "--board is required, e.g. --board=chessboard:9x6:0.025");
  }
  std::string error;
  if (!ParseBoardSpec(FLAGS_board, &setup->board_spec, &error)) {
    return Fail(kExitUsageError, "--board: " + error);
  }
  const auto model = CameraModelTypeFromName(FLAGS_model);
  if (!model) {
    return Fail(kExitUsageError,
                "--model must be " + CameraModelNamesText() + ", got '" +
                    FLAGS_model + "'");
  }
  setup->model = *model;
  const auto loss = LossTypeFromName(FLAGS_loss);
  if (!loss) {
    return Fail(kExitUsageError,
                "--loss must be one of " + LossTypeNames() + ", got '" +
                    FLAGS_loss + "'");
  }
  intrinsics::Options& options = setup->options;
  options.model = *model;
  options.loss = *loss;
  options.loss_scale_px = FLAGS_loss_scale;
  options.outlier_sigma = FLAGS_outlier_sigma;
  options.solve.max_iterations = FLAGS_max_iterations;
  options.solve.num_threads = NumThreads();
  options.solve.verbose = FLAGS_verbose;
  {
    std::stringstream list(FLAGS_fix);
    std::string name;
    while (std::getline(list, name, ',')) {
      if (!name.empty()) options.fixed.push_back(name);
    }
  }
  if (!options.Check(&error)) {
    const std::string flag =
        error.find("parameter") != std::string::npos ? "--fix"
        : error.find("loss") != std::string::npos    ? "--loss_scale"
        : error.find("outlier") != std::string::npos ? "--outlier_sigma"
                                                     : "--max_iterations";
    return Fail(kExitUsageError, flag + ": " + error);
  }
  return kExitSuccess;
}

// The remaining flags' ranges (--threads, the --video limits, --image_size,
// --camera_name, --out_dir); --image_size goes to setup->given_size.
int CheckOtherFlags(Setup* setup) {
  if (FLAGS_max_view_pictures < 0) {
    return Fail(kExitUsageError, "--max_view_pictures must be >= 0");
  }
  if (FLAGS_max_frames < 0) {
    return Fail(kExitUsageError, "--max_frames must be >= 0");
  }
  if (FLAGS_max_views < 2)
    return Fail(kExitUsageError, "--max_views must be >= 2");
  if (!(FLAGS_min_difference >= 0.0 && FLAGS_min_difference <= 4.0)) {
    return Fail(kExitUsageError, "--min_difference must be between 0 and 4");
  }
  if (!FLAGS_image_size.empty() &&
      !ParseImageSize(FLAGS_image_size, &setup->given_size)) {
    return Fail(kExitUsageError,
                "--image_size must be WxH with W, H >= 2, e.g. 640x480; got '" +
                    FLAGS_image_size + "'");
  }
  {
    CameraInfo probe;
    probe.camera_name = FLAGS_camera_name;
    probe.image_width = probe.image_height = 1;
    probe.distortion_coefficients.assign(5, 0.0);
    std::string why;
    if (!CheckCameraInfo(probe, &why)) {
      return Fail(kExitUsageError, "--camera_name: " + why);
    }
  }
  if (FLAGS_out_dir.empty())
    return Fail(kExitUsageError, "--out_dir must not be empty");
  return kExitSuccess;
}

// The outputs whose names are known before any work: --save_corners and the
// fixed files of --out_dir (the pictures' names come later; AtomicFileSet
// still refuses to replace an input with them).
std::vector<NamedPath> FixedOutputs() {
  std::vector<NamedPath> outputs = {{"--save_corners", FLAGS_save_corners}};
  for (const char* name :
       {"report.json", "report.html", "ost.yaml", "camera.yaml"}) {
    outputs.push_back({std::string("--out_dir's ") + name,
                       (std::filesystem::path(FLAGS_out_dir) / name).string()});
  }
  return outputs;
}

// Before any work: every path named by a flag is what it should be (usage
// error, exit 2, otherwise: docs/conventions.md), --out_dir can take files,
// and no output whose name is known would replace an input (2).
int CheckInputPathsExist() {
  namespace fs = std::filesystem;
  const bool video_is_device =
      !FLAGS_video.empty() &&
      std::all_of(FLAGS_video.begin(), FLAGS_video.end(), ::isdigit);
  // --images is a folder, a glob or one image, --video a file or a device
  // (/dev/video0), --bag a file: each must exist, and a video or a bag is not
  // a folder.
  const std::pair<const char*, std::string> sources[] = {
      {"--images",
       FLAGS_images.find_first_of("*?[") == std::string::npos ? FLAGS_images
                                                              : ""},
      {"--video", video_is_device ? "" : FLAGS_video},
      {"--bag", FLAGS_bag}};
  for (const auto& [flag, path] : sources) {
    std::error_code ec;
    if (!path.empty() && !fs::exists(path, ec)) {
      return Fail(kExitUsageError,
                  std::string(flag) + ": '" + path + "' does not exist");
    }
    if (std::string(flag) != "--images" && !path.empty() &&
        fs::is_directory(path, ec)) {
      return Fail(
          kExitUsageError,
          std::string(flag) + ": '" + path + "' is a folder, not a file");
    }
  }
  std::vector<NamedPath> inputs = {{"--corners", FLAGS_corners},
                                   {"--verify", FLAGS_verify},
                                   {"--ground_truth", FLAGS_ground_truth}};
  if (const int status = CheckInputsExist(inputs)) return status;
  if (const int status = CheckOutDirWritable("--out_dir", FLAGS_out_dir))
    return status;
  for (const auto& [flag, path] : sources) inputs.push_back({flag, path});
  const std::string clash = OutputClash(FixedOutputs(), inputs);
  if (!clash.empty()) return Fail(kExitUsageError, clash);
  return kExitSuccess;
}

// --images, --video or --bag: the frames with their detections, all of one
// size, which becomes *image_size (it must agree with --image_size);
// *bag_topic is the topic --bag read. The detections' descriptions (or the
// stream's selection log) go to stderr.
int ReadImagesOrVideo(const Setup& setup,
                      std::vector<Frame>* frames,
                      Eigen::Vector2i* image_size,
                      std::vector<std::string>* warnings,
                      std::string* bag_topic) {
  std::string error;
  std::vector<std::string> log;
  if (!FLAGS_images.empty()) {
    std::vector<std::string> paths;
    if (!ListImages(FLAGS_images, &paths, &error))
      return Fail(kExitDataError, error);
    std::vector<NamedPath> inputs;
    for (const std::string& path : paths) inputs.push_back({"--images", path});
    const std::string clash = OutputClash(FixedOutputs(), inputs);
    if (!clash.empty()) return Fail(kExitUsageError, clash);
    *frames = DetectImages(paths, setup.board_spec);
    std::vector<Frame> readable;
    for (Frame& frame : *frames) {
      if (frame.readable) {
        readable.push_back(std::move(frame));
      } else if (FLAGS_skip_unreadable) {
        warnings->push_back("skipped unreadable image " + frame.read_error);
        std::cerr << "warning: " << warnings->back() << "\n";
      } else {
        return Fail(
            kExitDataError,
            frame.read_error + " (--skip_unreadable goes on without it)");
      }
    }
    *frames = std::move(readable);
  } else {
    StreamOptions options;
    options.max_views = FLAGS_max_views;
    options.max_frames = FLAGS_max_frames;
    options.min_difference = FLAGS_min_difference;
    if (FLAGS_bag.empty()) {
      if (!DetectVideo(FLAGS_video,
                       setup.board_spec,
                       options,
                       frames,
                       &log,
                       warnings,
                       &error)) {
        return Fail(kExitDataError, error);
      }
    } else {
      const std::unique_ptr<Bag> bag = OpenBag(NoteInput(FLAGS_bag), &error);
      if (!bag) return Fail(kExitDataError, "--bag: " + error);
      // Several image topics and no --image_topic is a usage error, none a
      // data error.
      if (!ChooseImageTopic(*bag, FLAGS_image_topic, &log, bag_topic, &error)) {
        return Fail(error.find("no image topic") != std::string::npos
                        ? kExitDataError
                        : kExitUsageError,
                    error);
      }
      if (!DetectBag(*bag,
                     *bag_topic,
                     setup.board_spec,
                     options,
                     frames,
                     &log,
                     &error)) {
        return Fail(kExitDataError, error);
      }
    }
  }
  for (const Frame& frame : *frames) {
    if (frame.size != frames->front().size) {
      return Fail(kExitDataError,
                  "image sizes differ: " + frames->front().name + " is " +
                      std::to_string(frames->front().size.x()) + "x" +
                      std::to_string(frames->front().size.y()) + ", " +
                      frame.name + " is " + std::to_string(frame.size.x()) +
                      "x" + std::to_string(frame.size.y()));
    }
  }
  if (!frames->empty()) {
    if (setup.given_size.x() && setup.given_size != frames->front().size) {
      return Fail(kExitUsageError,
                  "--image_size " + FLAGS_image_size +
                      " disagrees with the images (" +
                      std::to_string(frames->front().size.x()) + "x" +
                      std::to_string(frames->front().size.y()) + ")");
    }
    *image_size = frames->front().size;
  }
  if (!FLAGS_images.empty()) {
    for (const Frame& frame : *frames) {
      std::cerr << frame.detection.description << "\n";
    }
  } else {
    for (const std::string& line : log) std::cerr << line << "\n";
  }
  return kExitSuccess;
}

// --corners: one frame per image of the file, each found when it has corners;
// its images are looked for beside the file, then as named. *image_size
// (when still 0) is read from the first image at hand; without one it is a
// usage error unless --verify gives the size.
int ReadCornersFile(const Setup& setup,
                    std::vector<Frame>* frames,
                    Eigen::Vector2i* image_size) {
  std::string text;
  std::string error;
  if (!ReadTextFile(FLAGS_corners, &text, &error)) {
    return FailOnFile(FLAGS_corners, "--corners: " + error);
  }
  BoardDetections detections;
  ParseError parse_error;
  if (!ParseCorners(text,
                    FLAGS_corners,
                    setup.board_spec.board.cols,
                    setup.board_spec.board.rows,
                    &detections,
                    &parse_error)) {
    return Fail(kExitDataError, parse_error.ToString());
  }
  const std::filesystem::path folder =
      std::filesystem::path(FLAGS_corners).parent_path();
  for (const ImageCorners& image : detections.images) {
    Frame frame;
    frame.name = image.filename;
    for (const std::filesystem::path& candidate :
         {folder / image.filename, std::filesystem::path(image.filename)}) {
      std::error_code ec;
      if (std::filesystem::is_regular_file(candidate, ec)) {
        frame.path = candidate.string();
        break;
      }
    }
    frame.detection.found = !image.corners.empty();
    frame.detection.corners = image.corners;
    frame.detection.reason =
        frame.detection.found ? "" : "no detection in the corners file";
    frames->push_back(frame);
    if (frame.detection.found) {
      frames->back().size = Eigen::Vector2i::Zero();
    }
  }
  if (image_size->x() == 0) {
    for (const Frame& frame : *frames) {
      if (frame.path.empty()) continue;
      cv::Mat image;
      std::string read_error;
      if (ReadImageFile(
              frame.path, cv::IMREAD_GRAYSCALE, &image, &read_error)) {
        *image_size = Eigen::Vector2i(image.cols, image.rows);
        break;
      }
    }
  }
  if (image_size->x() == 0 && FLAGS_verify.empty()) {
    return Fail(kExitUsageError,
                "--image_size is required: the corners file does not give the "
                "image size and none of its images is at hand");
  }
  for (size_t i = 0; i < frames->size(); ++i) {
    (*frames)[i].weights = detections.images[i].weights;
    (*frames)[i].detection.detector = "corners file";
  }
  return kExitSuccess;
}

// --save_corners: the detections as a corners.vnl, written right after
// detection so that a failed calibration keeps them.
int SaveCorners(const std::vector<Frame>& frames, const BoardSpec& board_spec) {
  if (FLAGS_save_corners.empty()) return kExitSuccess;
  BoardDetections detections;
  for (const Frame& frame : frames) {
    ImageCorners image;
    image.filename = frame.name;
    if (frame.detection.found) {
      image.corners = frame.detection.corners;
      for (size_t k = 0; k < image.corners.size(); ++k) {
        // Levels read from --corners are kept; detections have level 0.
        const double weight = k < frame.weights.size() ? frame.weights[k] : 1.0;
        image.weights.push_back(image.corners[k] ? weight : 0.0);
      }
    }
    detections.images.push_back(image);
  }
  std::string text;
  std::string error;
  if (!FormatCorners(detections,
                     board_spec.board.cols,
                     board_spec.board.rows,
                     &text,
                     &error)) {
    return Fail(kExitDataError, "--save_corners: " + error);
  }
  if (!WriteFileAtomically(FLAGS_save_corners, text, &error)) {
    return Fail(kExitUsageError, "--save_corners: " + error);
  }
  std::cerr << "wrote " << FLAGS_save_corners << "\n";
  return kExitSuccess;
}

// One view per frame with a detection; a data error (with a hint when a
// detector saw a board of another size) when there is none.
int MakeViews(const std::vector<Frame>& frames,
              const BoardSpec& board_spec,
              std::vector<intrinsics::View>* views) {
  for (const Frame& frame : frames) {
    if (!frame.detection.found) continue;
    views->push_back(
        ViewFromCorners(frame.name, frame.detection.corners, frame.weights));
  }
  if (!views->empty()) return kExitSuccess;
  std::string hint;
  for (const Frame& frame : frames) {
    if (frame.detection.reason.find("wrong board size") != std::string::npos) {
      hint = " (" + frame.detection.reason + ")";
      break;
    }
  }
  return Fail(kExitDataError,
              "no " + BoardSpecToString(board_spec) +
                  " board found in any of the " +
                  std::to_string(frames.size()) +
                  (FLAGS_images.empty() ? " frames" : " images") + hint +
                  "; check --board (inner corners, as OpenCV's patternSize)");
}

// The colour image of the frame called `name`: kept (video) or read again;
// empty when it is not at hand or cannot be read.
cv::Mat LoadFrameImage(const std::vector<Frame>& frames,
                       const std::string& name) {
  for (const Frame& frame : frames) {
    if (frame.name != name) continue;
    if (!frame.image.empty()) return frame.image;
    if (frame.path.empty()) return cv::Mat();
    cv::Mat image;
    std::string read_error;
    ReadImageFile(frame.path, cv::IMREAD_COLOR, &image, &read_error);
    return image;
  }
  return cv::Mat();
}

// The report's command line and inputs section.
intrinsics::ReportOptions MakeReportOptions(const std::string& command_line,
                                            const BoardSpec& board_spec,
                                            size_t num_frames,
                                            size_t num_found,
                                            const std::string& bag_topic) {
  intrinsics::ReportOptions report_options;
  report_options.command_line = command_line;
  report_options.inputs = {
      {"source",
       !FLAGS_images.empty()  ? "--images=" + FLAGS_images
       : !FLAGS_video.empty() ? "--video=" + FLAGS_video
       : !FLAGS_bag.empty()
           ? "--bag=" + FLAGS_bag + " --image_topic=" + bag_topic
           : "--corners=" + FLAGS_corners},
      {"board", BoardSpecToString(board_spec)},
      {"images", std::to_string(num_frames)},
      {"boards found", std::to_string(num_found)}};
  return report_options;
}

// --verify: checks the given intrinsics on the views, solves nothing; writes
// report.json and report.html and prints the report.
int RunVerify(const PlanarBoard& board,
              const std::vector<intrinsics::View>& views,
              const Eigen::Vector2i& image_size,
              const intrinsics::Options& options,
              intrinsics::ReportOptions* report_options) {
  std::string error;
  CameraSpec camera;
  if (!ReadCameraFile("--verify", FLAGS_verify, &camera, &error)) {
    return FailOnFile(FLAGS_verify, error);
  }
  const CameraModelType type = camera.type;
  const std::vector<double>& params = camera.params;
  const Eigen::Vector2i& camera_size = camera.image_size;
  if (image_size.x() && camera_size.x() && camera_size != image_size) {
    std::cerr << "warning: " << FLAGS_verify << " is for " << camera_size.x()
              << "x" << camera_size.y() << " images, these are "
              << image_size.x() << "x" << image_size.y() << "\n";
  }
  const intrinsics::VerifyResult verified =
      intrinsics::Verify(type, params, board, views, options.solve);
  if (!verified.ok)
    return Fail(kExitDataError, "--verify: " + verified.message);
  report_options->title = "calib_camera --verify";
  report_options->inputs.push_back({"verify", FLAGS_verify});
  Report report =
      intrinsics::MakeVerifyReport(type, params, verified, *report_options);
  const std::string out = FLAGS_out_dir;
  AtomicFileSet files;
  files.Add(out + "/report.json",
            ReportToJson(report, MaxReportRows()).dump(2) + "\n");
  files.Add(out + "/report.html", ReportToHtml(report, out, MaxReportRows()));
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  std::cout << ReportToText(report, MaxTextRows());
  std::cout << "\nverified " << verified.views.size() << " views: RMS "
            << FormatFixed(verified.all.rms_px, 3) << " px, linearity "
            << FormatFixed(verified.all.linearity_px, 3) << " px\nwrote " << out
            << "/report.json, " << out << "/report.html\n";
  return kExitSuccess;
}

// Before calibrating: an image size, at least 2 views, every corner on the
// image; --ground_truth (when of the fitted model) goes to
// report_options->truth.
int CheckCalibrationInputs(const Setup& setup,
                           const std::vector<intrinsics::View>& views,
                           const Eigen::Vector2i& image_size,
                           intrinsics::ReportOptions* report_options) {
  if (image_size.x() == 0) {
    return Fail(kExitUsageError,
                "--image_size is required with --corners here");
  }
  if (views.size() < 2) {
    return Fail(kExitDataError,
                "the board was found in only " + std::to_string(views.size()) +
                    " image; at least 2 are needed (10-20 recommended)");
  }
  if (!FLAGS_ground_truth.empty()) {
    CameraSpec camera;
    std::string error;
    if (!ReadCameraFile(
            "--ground_truth", FLAGS_ground_truth, &camera, &error)) {
      return FailOnFile(FLAGS_ground_truth, error);
    }
    const CameraModelType type = camera.type;
    std::vector<double> params = camera.params;
    if (type == setup.model || (type == CameraModelType::kRadtan5 &&
                                setup.model == CameraModelType::kPinhole)) {
      params.resize(NumParams(setup.model));
      report_options->truth = params;
    } else {
      std::cerr << "warning: --ground_truth is a " << CameraModelName(type)
                << " camera, not compared with a "
                << CameraModelName(setup.model) << " fit\n";
    }
  }
  // Corners must lie on the image (a swapped --image_size would give a
  // wrong principal point without this).
  for (const intrinsics::View& view : views) {
    for (size_t c = 0; c < view.pixels.size(); ++c) {
      const Eigen::Vector2d& p = view.pixels[c];
      if (!(p.x() > -0.5 && p.y() > -0.5 && p.x() < image_size.x() - 0.5 &&
            p.y() < image_size.y() - 0.5)) {
        return Fail(
            kExitDataError,
            view.name + ": corner " + std::to_string(view.ids[c]) + " at (" +
                FormatFixed(p.x(), 1) + ", " + FormatFixed(p.y(), 1) +
                ") is outside the " + std::to_string(image_size.x()) + "x" +
                std::to_string(image_size.y()) + " image (check --image_size)");
      }
    }
  }
  return kExitSuccess;
}

// ost.yaml (when the model has a ROS distortion_model; *write_ost says
// whether), camera.yaml, report.json and report.html added to `files`, then
// all of them (with the pictures already added) committed to --out_dir.
int WriteOutputs(const Setup& setup,
                 const intrinsics::Result& result,
                 const Report& report,
                 AtomicFileSet* files,
                 StepTimer* timer,
                 bool* write_ost) {
  const std::string out = FLAGS_out_dir;
  std::string error;
  const CameraInfo info =
      intrinsics::CameraInfoFromResult(result, FLAGS_camera_name);
  if (!CheckCameraInfo(info, &error)) {
    return Fail(
        error.find("camera name") != std::string::npos ? kExitUsageError
                                                       : kExitDataError,
        (error.find("camera name") != std::string::npos ? "--camera_name: "
                                                        : "") +
            error);
  }
  const CalibrationQuality quality = intrinsics::QualityFromResult(result);
  std::string opencv_yaml;
  if (!CameraInfoToOpenCvYaml(info, quality, &opencv_yaml, &error)) {
    return Fail(kExitDataError, error);
  }
  // ROS has no distortion_model for some models (double_sphere): an ost.yaml
  // would be a camera_info no ROS tool can use, so it is left out with a
  // warning and everything else is written (docs/calib_camera.md says why).
  *write_ost = HasRosDistortionModel(setup.model);
  if (*write_ost) {
    files->Add(out + "/ost.yaml", CameraInfoToRosYaml(info));
  } else {
    std::cerr << "warning: no ost.yaml: ROS camera_info has no "
                 "distortion_model for the "
              << FLAGS_model << " model; camera.yaml holds the calibration"
              << (std::filesystem::exists(out + "/ost.yaml")
                      ? " (the ost.yaml in --out_dir is from an earlier run)"
                      : "")
              << "\n";
  }
  files->Add(out + "/camera.yaml", opencv_yaml);
  files->Add(out + "/report.json",
             ReportToJson(report, MaxReportRows()).dump(2) + "\n");
  timer->Lap("ost.yaml, camera.yaml, report.json");
  files->Add(out + "/report.html", ReportToHtml(report, out, MaxReportRows()));
  timer->Lap("report.html");
  if (!files->Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  timer->Lap("files written");
  return kExitSuccess;
}

// The text report, the RMS line, the refined - truth errors (with
// --ground_truth) and the list of written files, on stdout.
void PrintSummary(const Setup& setup,
                  const intrinsics::Result& result,
                  const Report& report,
                  const intrinsics::ReportOptions& report_options,
                  size_t num_pictures,
                  bool write_ost) {
  const std::string out = FLAGS_out_dir;
  std::cout << ReportToText(report, MaxTextRows());
  std::cout << "\nRMS " << FormatFixed(result.all.rms_px, 3) << " px ("
            << FormatFixed(result.inliers.rms_px, 3) << " px without the "
            << result.num_outliers << " outliers), " << result.views.size()
            << " views\n";
  if (report_options.truth) {
    // The error of each refined parameter against the truth, in sigmas.
    std::cout << "against the ground truth (refined - truth):";
    const std::vector<std::string> names = ParamNames(setup.model);
    for (size_t i = 0; i < names.size(); ++i) {
      if (result.fixed[i]) continue;
      const double error =
          result.refined.params[i] - (*report_options.truth)[i];
      std::cout << (i % 4 == 0 ? "\n  " : ", ") << names[i] << " "
                << (error >= 0 ? "+" : "") << FormatFixed(error, i < 4 ? 3 : 6);
      if (result.refined.covariance.size()) {
        const double sigma = std::sqrt(result.refined.covariance(i, i));
        if (sigma > 0)
          std::cout << " (" << FormatFixed(error / sigma, 1) << " sigma)";
      }
    }
    std::cout << "\n";
  }
  std::cout << "wrote "
            << (write_ost ? out + "/ost.yaml (ROS camera_info), " : "") << out
            << "/camera.yaml (OpenCV), " << out << "/report.json, " << out
            << "/report.html and " << num_pictures << " pictures\n";
}

// Parse flags, read the detections, calibrate (or --verify), write, print.
int Run(int argc, char** argv) {
  StepTimer timer;
  const std::string command_line = CommandLineString(argc, argv);
  ParseAppCommandLine(kUsage, &argc, &argv);
  Setup setup;
  if (const int status = ParseProblemFlags(&setup)) return status;
  if (const int status = CheckOtherFlags(&setup)) return status;
  if (const int status = CheckInputPathsExist()) return status;
  const PlanarBoard& board = setup.board_spec.board;

  std::vector<Frame> frames;
  Eigen::Vector2i image_size = setup.given_size;
  std::vector<std::string> read_warnings;
  std::string bag_topic;  // --bag: the topic read
  const int read_status =
      FLAGS_corners.empty()
          ? ReadImagesOrVideo(
                setup, &frames, &image_size, &read_warnings, &bag_topic)
          : ReadCornersFile(setup, &frames, &image_size);
  if (read_status != kExitSuccess) return read_status;
  if (frames.empty())
    return Fail(kExitDataError, "no images to calibrate from");
  if (const int status = SaveCorners(frames, setup.board_spec)) return status;
  std::vector<intrinsics::View> views;
  if (const int status = MakeViews(frames, setup.board_spec, &views))
    return status;
  intrinsics::ReportOptions report_options = MakeReportOptions(
      command_line, setup.board_spec, frames.size(), views.size(), bag_topic);
  report_options.warnings = read_warnings;
  if (!FLAGS_verify.empty()) {
    return RunVerify(board, views, image_size, setup.options, &report_options);
  }
  if (const int status =
          CheckCalibrationInputs(setup, views, image_size, &report_options))
    return status;
  timer.Lap("read and check the input");

  const intrinsics::Result result =
      intrinsics::Calibrate(board, views, image_size, setup.options);
  timer.Lap("calibrate");
  if (!result.ok) {
    for (const std::string& skipped : result.skipped_views) {
      std::cerr << "skipped " << skipped << "\n";
    }
    return Fail(kExitDataError, "calibration failed: " + result.message);
  }

  Report report = intrinsics::MakeReport(board, result, report_options);
  timer.Lap("report");
  const auto pictures = intrinsics::MakeReportPictures(
      result,
      [&](int v) { return LoadFrameImage(frames, result.views[v].name); },
      FLAGS_max_view_pictures,
      NumThreads(),
      &report);
  AtomicFileSet files;
  for (const auto& [name, bytes] : pictures)
    files.Add(FLAGS_out_dir + "/" + name, bytes);
  timer.Lap("pictures (drawn and PNG-encoded)");
  bool write_ost = false;
  if (const int status =
          WriteOutputs(setup, result, report, &files, &timer, &write_ost))
    return status;
  PrintSummary(
      setup, result, report, report_options, pictures.size(), write_ost);
  timer.Lap("text report");
  return kExitSuccess;
}

}  // namespace
}  // namespace calib

int main(int argc, char** argv) { return calib::Run(argc, argv); }
