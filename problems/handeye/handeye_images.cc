#include "problems/handeye/handeye_images.h"

#include "core/io/image_file.h"
#include "core/solvers/pnp.h"

#include <glog/logging.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <optional>
#include <utility>

namespace calib::handeye {
namespace {

std::string SizeText(const Eigen::Vector2i& size) {
  return std::to_string(size.x()) + "x" + std::to_string(size.y());
}

}  // namespace

ImageStations ImageStationsFromImages(
    const std::vector<std::string>& image_paths,
    const BoardSpec& board,
    const CameraSpec& camera,
    const StationPoses& robot,
    const ImageStationsOptions& options) {
  std::vector<std::string> names;
  for (const std::string& path : image_paths)
    names.push_back(std::filesystem::path(path).filename().string());
  const auto read = [&](int k, cv::Mat* gray, std::string* problem) {
    return ReadImageFile(image_paths[k], cv::IMREAD_GRAYSCALE, gray, problem);
  };
  return ImageStationsFromSource(
      names, image_paths, read, board, camera, robot, options);
}

ImageStations ImageStationsFromSource(const std::vector<std::string>& names,
                                      const std::vector<std::string>& sources,
                                      const StationImageReader& read,
                                      const BoardSpec& board,
                                      const CameraSpec& camera,
                                      const StationPoses& robot,
                                      const ImageStationsOptions& options) {
  CHECK_EQ(names.size(), sources.size());
  CHECK_EQ(robot.size(), static_cast<int>(names.size()));
  ImageStations out;
  out.num_images = static_cast<int>(names.size());
  auto fail = [&](ImageStationsFailure failure, std::string message) {
    out.failure = failure;
    out.message = std::move(message);
    return out;
  };
  auto first_skipped = [&]() {
    return out.skipped.empty() ? std::string()
                               : " (first: " + out.skipped[0] + ")";
  };

  std::vector<std::optional<Eigen::Vector3d>> points;
  for (const Eigen::Vector3d& p : BoardCornerPoints3(board.board))
    points.emplace_back(p);
  const auto station_corners = [&](const CornerOrderPnP& order) {
    StationCorners station;
    for (int j : order.corners) station.p_in_target.push_back(*points[j]);
    station.pixels = order.pixels;
    return station;
  };

  std::vector<Rigid3> base_from_gripper;
  std::vector<std::vector<Rigid3>> candidates;
  std::vector<std::vector<StationCorners>> corner_candidates;
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& path = sources[k];
    const std::string& name = names[k];
    cv::Mat image;
    std::string problem;
    if (!read(static_cast<int>(k), &image, &problem)) {
      out.failed_image = path;
      return fail(ImageStationsFailure::kUnreadableImage,
                  path + ": cannot read the image: " + problem);
    }
    const Eigen::Vector2i size(image.cols, image.rows);
    if (camera.image_size.x() > 0 && size != camera.image_size) {
      out.failed_image = path;
      out.failed_image_size = size;
      return fail(ImageStationsFailure::kImageSizeMismatch,
                  path + ": image is " + SizeText(size) +
                      " but the intrinsics are for " +
                      SizeText(camera.image_size));
    }
    const BoardDetection detection =
        DetectBoard(image, board, options.chessboard, name);
    if (!detection.found) {
      out.skipped.push_back(name + ": " + detection.reason);
      // A wrong board costs seconds per image (OpenCV's search): stop when
      // none of the first images shows it.
      if (candidates.empty() && options.max_leading_misses > 0 &&
          static_cast<int>(out.skipped.size()) == options.max_leading_misses &&
          out.num_images > options.max_leading_misses) {
        return fail(ImageStationsFailure::kBoardNotInFirstImages,
                    "the board was found in none of the first " +
                        std::to_string(options.max_leading_misses) + " of " +
                        std::to_string(out.num_images) + " images" +
                        first_skipped());
      }
      continue;
    }
    const CornerOrdersPnP orders =
        SolvePnPBothCornerOrders(camera, points, detection.corners);
    if (!orders.as_detected.camera_from_points) {
      out.skipped.push_back(name + ": PnP failed");
      continue;
    }
    std::vector<Rigid3> poses = {*orders.as_detected.camera_from_points};
    std::vector<StationCorners> corners = {station_corners(orders.as_detected)};
    // A chessboard's corners read the other way round are the board turned by
    // half a turn about its centre: both are candidates, the robot motion
    // decides (a ChArUco board's order is unique).
    if (board.kind == BoardKind::kChessboard &&
        orders.reversed.camera_from_points) {
      poses.push_back(*orders.reversed.camera_from_points);
      corners.push_back(station_corners(orders.reversed));
    }
    base_from_gripper.push_back(robot.base_from_gripper[k]);
    candidates.push_back(std::move(poses));
    corner_candidates.push_back(std::move(corners));
    out.poses.labels.push_back(name);
    out.poses.line_numbers.push_back(robot.line_numbers[k]);
  }
  if (static_cast<int>(candidates.size()) < options.min_stations) {
    return fail(ImageStationsFailure::kTooFewStations,
                "the board was found in " + std::to_string(candidates.size()) +
                    " of " + std::to_string(out.num_images) +
                    " images; need at least " +
                    std::to_string(options.min_stations) + " stations" +
                    first_skipped());
  }
  const std::vector<int> chosen =
      ChooseConsistentCandidates(base_from_gripper, candidates);
  for (size_t i = 0; i < candidates.size(); ++i) {
    out.poses.base_from_gripper.push_back(base_from_gripper[i]);
    out.poses.camera_from_target.push_back(candidates[i][chosen[i]]);
    out.corners.push_back(std::move(corner_candidates[i][chosen[i]]));
    out.num_flipped += chosen[i] != 0;
  }
  out.poses.path = robot.path;
  return out;
}

}  // namespace calib::handeye
