#pragma once

// calib_camera's streams of frames: a video (--video) and an image topic of a
// ROS bag (--bag). Both feed one frame at a time, never all of them in memory,
// to the same ROS-style selection (core/detect/frame_selection.h), which
// keeps a frame when the board is in a new place, size or tilt, and skips it
// when it is blurred or the board moves fast (docs/calib_camera.md).

#include "core/detect/board.h"
#include "core/io/bag.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace calib {

// One view of calib_camera's input, with its detection.
struct CameraFrame {
  // The file name, "frame_000123" for a video's frames, "<topic>@<stamp>"
  // ("/camera/image_raw@1600000000.066667", the stamp in seconds) for a bag's.
  std::string name;
  std::string path;  // where to read it again (empty for stream frames)
  cv::Mat image;     // kept only for stream frames (8-bit gray)
  Eigen::Vector2i size = Eigen::Vector2i::Zero();
  BoardDetection detection;
  std::vector<double> weights;  // per corner (corners file); empty = 1
  bool readable = true;
  std::string read_error;  // why not readable: "<path>: <what>"
};

struct StreamOptions {
  int max_views = 60;  // stop after keeping this many frames
  int max_frames = 0;  // read at most this many frames; 0 = all of them
  double min_difference = 0.2;  // FrameSelectionOptions::min_difference
};

// The frames of `source` (a video file, or a camera device index "0", "1",
// ...) kept by the selection, appended to *frames; each frame's decision goes
// to *log, then a line of counts. What the decoders print is one warning
// (*warnings, and stderr). False with *error ("--video: ...") when the video
// cannot be opened or no frame can be read.
bool DetectVideo(const std::string& source,
                 const BoardSpec& board,
                 const StreamOptions& options,
                 std::vector<CameraFrame>* frames,
                 std::vector<std::string>* log,
                 std::vector<std::string>* warnings,
                 std::string* error);

// The image topic of `bag` to read: `topic` when given (not checked here:
// DetectBag's reading says when it is missing or not an image topic), else
// the bag's only image topic (sensor_msgs/Image or CompressedImage; *log says
// which). False with *error ("--bag: ...") when the bag has no image topic,
// or several (the message lists them and asks for --image_topic).
bool ChooseImageTopic(const Bag& bag,
                      const std::string& topic,
                      std::vector<std::string>* log,
                      std::string* chosen,
                      std::string* error);

// The frames of the bag's image topic kept by the selection, as DetectVideo,
// named "<topic>@<stamp>". Colour frames are made gray, 16-bit ones scaled so
// that their brightest pixel is 255. False with *error ("--bag: <bag>: ..."
// naming the topic, and the stamp where there is one) for a missing or
// mistyped topic (the message lists the bag's topics), a message that cannot
// be decoded (unknown encoding, corrupt data), a 32FC1 (depth) topic, or a
// topic without messages.
bool DetectBag(Bag& bag,
               const std::string& topic,
               const BoardSpec& board,
               const StreamOptions& options,
               std::vector<CameraFrame>* frames,
               std::vector<std::string>* log,
               std::string* error);

}  // namespace calib
