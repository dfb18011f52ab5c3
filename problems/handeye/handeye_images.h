#pragma once
// Hand-eye stations from board images (calib_handeye --images): per image, the
// board's corners, the camera pose by PnP, and the chessboard's corner order
// chosen to agree with the robot's motion.
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/detect/chessboard.h"
#include "core/geometry/station_poses.h"
#include "problems/handeye/handeye_corners.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

namespace calib::handeye {

struct ImageStationsOptions {
  // Stop when the board is in none of the first this many images (and there
  // are more images than that): a wrong board costs OpenCV's exhaustive search,
  // seconds per image. 0 = look at every image.
  int max_leading_misses = 3;
  // Fewer images with the board than this is a failure (AX=XB needs 3
  // stations).
  int min_stations = 3;
  // DetectBoard's options for a chessboard (cols and rows are the board's).
  ChessboardOptions chessboard;
};

// Why ImageStationsFromImages failed.
enum class ImageStationsFailure {
  kNone,
  // failed_image cannot be read as an image.
  kUnreadableImage,
  // failed_image is failed_image_size, not the camera's image size.
  kImageSizeMismatch,
  // The board is in none of the first max_leading_misses images.
  kBoardNotInFirstImages,
  // The board is in fewer than min_stations images.
  kTooFewStations,
};

struct ImageStations {
  ImageStationsFailure failure = ImageStationsFailure::kNone;
  // Why it failed, one line naming the image or the count; empty on success.
  // "<path>: cannot read the image", "<path>: image is 640x480 but the
  // intrinsics are for 1280x1024", "the board was found in none of the first
  // 3 of 20 images (first: <skipped[0]>)", "the board was found in 2 of 20
  // images; need at least 3 stations (first: <skipped[0]>)".
  std::string message;
  // The image of kUnreadableImage / kImageSizeMismatch, and its size (px).
  std::string failed_image;
  Eigen::Vector2i failed_image_size = Eigen::Vector2i::Zero();
  // The number of images given.
  int num_images = 0;

  // The images that show the board, in the given order: base_from_gripper the
  // robot's pose of the image, camera_from_target the PnP pose (target = the
  // board frame of BoardCornerPoints3, z = 0 on the board, metres) in the
  // chosen corner order; labels = the images' file names, line_numbers and
  // path = the robot poses'.
  StationPoses poses;
  std::vector<StationCorners> corners;  // per station, in the chosen order
  // "<image file name>: <reason>" of every image left out (board not found,
  // PnP failed), in order.
  std::vector<std::string> skipped;
  int num_flipped = 0;  // stations whose chessboard corner order was reversed

  bool ok() const { return failure == ImageStationsFailure::kNone; }
};

// Reads each of image_paths (8-bit gray), detects `board` (DetectBoard), and
// solves the camera pose by PnP through `camera` (core/solvers/pnp.h,
// SolvePnPBothCornerOrders). A chessboard's corner order is ambiguous by a half
// turn: both poses are candidates and ChooseConsistentCandidates keeps, per
// station, the one that agrees with the robot's motion; a ChArUco board's
// order is unique. robot.base_from_gripper[k] is the gripper pose of image k
// (CHECKs robot.size() == image_paths.size(); its camera_from_target is not
// used). When camera.image_size is set every image must have that size. Every
// data failure is a result with `failure` and `message` (above); an image
// whose board is not found or whose PnP fails is skipped and listed.
ImageStations ImageStationsFromImages(
    const std::vector<std::string>& image_paths,
    const BoardSpec& board,
    const CameraSpec& camera,
    const StationPoses& robot,
    const ImageStationsOptions& options);

// Reads image k (8-bit gray) into *gray; false with *problem when it cannot.
using StationImageReader =
    std::function<bool(int k, cv::Mat* gray, std::string* problem)>;

// ImageStationsFromImages for images from elsewhere (a bag): image k is
// read(k), labelled names[k] (the stations' labels and the skipped list) and
// named sources[k] in messages and failed_image (a path, or "<bag> <topic>
// at <stamp>"). CHECKs that names, sources and robot have one entry per image.
ImageStations ImageStationsFromSource(const std::vector<std::string>& names,
                                      const std::vector<std::string>& sources,
                                      const StationImageReader& read,
                                      const BoardSpec& board,
                                      const CameraSpec& camera,
                                      const StationPoses& robot,
                                      const ImageStationsOptions& options);

}  // namespace calib::handeye
