// calib_synth --kind=board_images: rendered chessboard views of a camera with
// known intrinsics, their poses and true corners, and optionally a video
// (docs/formats.md, "Synthetic board images").

#include "apps/app_util.h"
#include "apps/calib_synth/synth_kinds.h"
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/geometry/rigid3.h"
#include "core/io/atomic_file.h"
#include "core/io/camera_yaml.h"
#include "core/io/corners_io.h"
#include "core/io/yaml_text.h"
#include "core/synthetic/board_images.h"

#include <Eigen/Core>
#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

DECLARE_double(blur_px);
DECLARE_string(board);
DECLARE_string(model);
DECLARE_double(noise);
DECLARE_int32(num_views);
DECLARE_string(out_dir);
DECLARE_uint64(seed);
DECLARE_int32(supersampling);
DECLARE_string(video);
DECLARE_int32(video_fps);

namespace calib {
namespace synth {

const char kBoardImagesUsage[] =
    "calib_synth --kind=board_images --out_dir=DIR [--num_views=20 "
    "--model=radtan5 --video=FILE.avi ...]\n"
    "Writes DIR/view_000.png ... (rendered chessboard views), "
    "DIR/ground_truth.yaml (camera,\n"
    "board, poses) and DIR/corners_truth.vnl (true corners).";

namespace {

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

// Renders the video of --video (RenderVideo through OpenCV's MJPG/AVI writer)
// and adds its bytes to *files, with its frame count, still ranges and
// fast-move frames (RenderVideo): kExitSuccess, or the status of Fail() after
// its message.
int AddVideo(const BoardRenderer& renderer,
             const std::vector<Rigid3>& poses,
             const Eigen::Vector2i& image_size,
             std::mt19937_64* rng,
             AtomicFileSet* files,
             int* num_video_frames,
             std::vector<std::pair<int, int>>* still_ranges,
             std::vector<int>* move_frames) {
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
                poses,
                rng,
                &writer,
                num_video_frames,
                still_ranges,
                move_frames);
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
  files->Add(FLAGS_video, std::move(avi));
  return kExitSuccess;
}

}  // namespace

int RunBoardImages() {
  if (FLAGS_num_views < 1 || FLAGS_num_views > 1000)
    return Fail(kExitUsageError, "--num_views must be between 1 and 1000");
  CameraSpec camera;
  if (const int status = CameraFromFlags(&camera); status != kExitSuccess)
    return status;
  const std::optional<CameraModelType> type = camera.type;
  const Eigen::Vector2i image_size = camera.image_size;
  const std::vector<double> params = camera.params;
  BoardSpec spec;
  if (const int status = CheckBoardRenderingFlags(FLAGS_board, &spec);
      status != kExitSuccess)
    return status;
  if (!FLAGS_video.empty() &&
      std::filesystem::path(FLAGS_video).extension() != ".avi") {
    return Fail(kExitUsageError,
                "--video must name an .avi file, got '" + FLAGS_video + "'");
  }
  if (FLAGS_video_fps < 1 || FLAGS_video_fps > 240)
    return Fail(kExitUsageError, "--video_fps must be between 1 and 240");

  const BoardImageOptions options = BoardImageOptionsFromFlags(spec);
  std::string error;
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
    if (!AddPng(image, (dir / ViewName(k)).string(), &files))
      return Fail(kExitDataError, "could not encode " + ViewName(k));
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
  if (!FormatCorners(
          truth, spec.board.cols, spec.board.rows, &corners_text, &error))
    return Fail(kExitDataError, "internal: " + error);

  // The video, after the views, so that adding --video changes no view.
  std::vector<std::pair<int, int>> still_ranges;
  std::vector<int> move_frames;
  int num_video_frames = 0;
  if (!FLAGS_video.empty()) {
    if (const int status = AddVideo(renderer,
                                    *poses,
                                    image_size,
                                    &rng,
                                    &files,
                                    &num_video_frames,
                                    &still_ranges,
                                    &move_frames);
        status != kExitSuccess) {
      return status;
    }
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
       << "board_cols: " << spec.board.cols << "\n"
       << "board_rows: " << spec.board.rows << "\n"
       << "square_size_m: " << FormatDouble(spec.board.square_m) << "\n"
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

}  // namespace synth
}  // namespace calib
