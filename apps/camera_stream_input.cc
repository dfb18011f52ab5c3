#include "apps/camera_stream_input.h"

#include "apps/app_util.h"
#include "core/detect/chessboard.h"
#include "core/detect/frame_selection.h"
#include "core/io/bag.h"
#include "core/io/image_file.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <utility>

namespace calib {
namespace {

// The selection loop of a stream: detects the board in each frame offered,
// asks the FrameSelector, keeps or logs the frame, and counts.
class StreamSelection {
 public:
  // `what` names the stream in the progress line and the counts ("video",
  // "bag /camera/image_raw").
  StreamSelection(const BoardSpec& board,
                  const StreamOptions& options,
                  std::string what,
                  std::vector<CameraFrame>* frames,
                  std::vector<std::string>* log)
      : board_(board),
        options_(options),
        what_(std::move(what)),
        frames_(frames),
        log_(log),
        selector_(SelectionOptions(options)),
        tty_(isatty(STDERR_FILENO)) {}

  // Whether the next frame is to be read (--max_views, --max_frames).
  bool WantsMore() const {
    return static_cast<int>(frames_->size()) < options_.max_views &&
           (options_.max_frames == 0 || num_read_ < options_.max_frames);
  }

  // Offers the next frame, `gray` 8-bit 1 channel (its buffer may be reused
  // by the caller afterwards), called `name`.
  void Offer(const cv::Mat& gray, const std::string& name) {
    BoardDetection detection =
        DetectBoard(gray, board_, ChessboardOptions(), name);
    const FrameSelector::Decision decision = selector_.Offer(
        gray,
        board_.board.cols,
        board_.board.rows,
        detection.found ? detection.corners
                        : std::vector<std::optional<Eigen::Vector2d>>());
    if (decision == FrameSelector::Decision::kKeep) {
      CameraFrame kept;
      kept.name = name;
      kept.image = gray.clone();
      kept.size = Eigen::Vector2i(gray.cols, gray.rows);
      kept.detection = std::move(detection);
      frames_->push_back(std::move(kept));
      log_->push_back(name + ": kept");
    } else {
      ++skipped_[DecisionName(decision)];
      log_->push_back(name + ": skipped: " + selector_.last_reason());
    }
    ++num_read_;
    if (tty_) {
      std::cerr << "\r" << what_ << ": frame " << num_read_ << ", kept "
                << frames_->size() << std::flush;
    }
  }

  int num_read() const { return num_read_; }

  // Ends the progress line and logs the counts: "video: 114 frames read, 12
  // kept; skipped: moving 30, similar 72".
  void Finish() {
    if (tty_) std::cerr << "\n";
    std::string counts;
    for (const auto& [decision, count] : skipped_) {
      counts +=
          (counts.empty() ? "" : ", ") + decision + " " + std::to_string(count);
    }
    log_->push_back(what_ + ": " + std::to_string(num_read_) +
                    " frames read, " + std::to_string(frames_->size()) +
                    " kept" + (counts.empty() ? "" : "; skipped: " + counts));
  }

 private:
  static FrameSelectionOptions SelectionOptions(const StreamOptions& options) {
    FrameSelectionOptions selection;
    selection.min_difference = options.min_difference;
    return selection;
  }

  const BoardSpec& board_;
  StreamOptions options_;
  std::string what_;
  std::vector<CameraFrame>* frames_;
  std::vector<std::string>* log_;
  FrameSelector selector_;
  bool tty_;
  int num_read_ = 0;
  std::map<std::string, int> skipped_;
};

// "1600000000.066667": the stamp in a bag frame's name (microseconds, as the
// bag reader's messages).
std::string StampText(double stamp_s) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.6f", stamp_s);
  return text;
}

// A bag image (bag.h's decoded forms) as 8-bit gray; false with *why.
bool BagImageToGray(const cv::Mat& image, cv::Mat* gray, std::string* why) {
  if (image.depth() == CV_16U && image.channels() == 1) {
    // A mono16 camera (often 10 or 12 bits in 16): its brightest pixel
    // becomes 255, whatever the bit depth.
    double max = 0;
    cv::minMaxLoc(image, nullptr, &max);
    image.convertTo(*gray, CV_8U, max > 0 ? 255.0 / max : 1.0);
    return true;
  }
  if (image.depth() == CV_32F) {
    *why = "a 32FC1 image (depth in metres), not a camera image";
    return false;
  }
  return ToGray(image, gray, why);
}

}  // namespace

bool DetectVideo(const std::string& source,
                 const BoardSpec& board,
                 const StreamOptions& options,
                 std::vector<CameraFrame>* frames,
                 std::vector<std::string>* log,
                 std::vector<std::string>* warnings,
                 std::string* error) {
  cv::VideoCapture capture;
  const bool is_device =
      !source.empty() && std::all_of(source.begin(), source.end(), ::isdigit);
  if (is_device && source.size() > 4) {
    *error = "--video: device index '" + source + "' is out of range";
    return false;
  }
  // OpenCV's video back-ends (FFmpeg, GStreamer) print their own lines while
  // opening and decoding; they are captured and said once, naming the video
  // (docs/conventions.md).
  const std::string opening = CaptureStandardError([&]() {
    try {
      if (is_device) {
        capture.open(std::atoi(source.c_str()));
      } else {
        capture.open(NoteInput(source));
      }
    } catch (const cv::Exception& e) {
    }
  });
  const std::string what =
      is_device ? "camera device " + source : "video file '" + source + "'";
  if (!capture.isOpened()) {
    const std::string said = OneLineDecoderMessages(opening);
    *error = "--video: cannot open " + what +
             (said.empty() ? "" : " (the decoder reports: " + said + ")");
    return false;
  }
  std::string decoding = opening;
  StreamSelection selection(board, options, "video", frames, log);
  cv::Mat frame, gray;
  const auto read = [&]() {
    bool got = false;
    const std::string said =
        CaptureStandardError([&]() { got = capture.read(frame); });
    if (decoding.size() < 65536) decoding += said;
    return got;
  };
  while (selection.WantsMore() && read() && !frame.empty()) {
    std::string why;
    if (!ToGray(frame, &gray, &why)) {
      *error =
          "--video: frame " + std::to_string(selection.num_read()) + ": " + why;
      return false;
    }
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06d", selection.num_read());
    selection.Offer(gray, name);
  }
  selection.Finish();
  const std::string said = OneLineDecoderMessages(decoding);
  if (selection.num_read() == 0) {
    *error = "--video: no frame could be read from " + what +
             (said.empty() ? "" : " (the decoder reports: " + said + ")");
    return false;
  }
  if (!said.empty()) {
    warnings->push_back("--video: the decoder reports, for " + what + ": " +
                        said);
    std::cerr << "warning: " << warnings->back() << "\n";
  }
  return true;
}

bool ChooseImageTopic(const Bag& bag,
                      const std::string& topic,
                      std::vector<std::string>* log,
                      std::string* chosen,
                      std::string* error) {
  if (!topic.empty()) {
    *chosen = topic;  // ReadImages checks it is there and an image topic
    return true;
  }
  std::vector<std::string> image_topics;
  for (const BagTopic& candidate : bag.topics()) {
    if (candidate.type == "sensor_msgs/Image" ||
        candidate.type == "sensor_msgs/CompressedImage") {
      image_topics.push_back(candidate.name);
    }
  }
  if (image_topics.size() == 1) {
    *chosen = image_topics[0];
    log->push_back("--bag: reading " + *chosen +
                   ", the bag's only image topic");
    return true;
  }
  if (image_topics.empty()) {
    *error = "--bag: " + bag.path() +
             ": no image topic (sensor_msgs/Image or " +
             "sensor_msgs/CompressedImage); " + DescribeTopics(bag.topics());
    return false;
  }
  std::string names;
  for (const std::string& name : image_topics) {
    names += (names.empty() ? "" : ", ") + name;
  }
  *error = "--bag: " + bag.path() + " has " +
           std::to_string(image_topics.size()) +
           " image topics; choose one with --image_topic: " + names;
  return false;
}

bool DetectBag(Bag& bag,
               const std::string& topic,
               const BoardSpec& board,
               const StreamOptions& options,
               std::vector<CameraFrame>* frames,
               std::vector<std::string>* log,
               std::string* error) {
  const std::string& path = bag.path();
  std::string bag_error;
  StreamSelection selection(board, options, "bag " + topic, frames, log);
  std::string frame_error;
  cv::Mat gray;
  // Messages past --max_frames are not decoded; the visit stops the reading
  // at --max_views.
  const bool read = bag.ReadImages(
      topic,
      [&](std::size_t index) {
        return options.max_frames == 0 ||
               index < static_cast<std::size_t>(options.max_frames);
      },
      [&](BagImage&& image) {
        const std::string name = topic + "@" + StampText(image.stamp_s);
        std::string why;
        if (!BagImageToGray(image.image, &gray, &why)) {
          frame_error = "--bag: " + path + ": topic " + topic + ", message " +
                        std::to_string(image.index) + " (stamp " +
                        StampText(image.stamp_s) + "): " + why;
          return false;
        }
        selection.Offer(gray, name);
        return selection.WantsMore();
      },
      &bag_error);
  selection.Finish();
  if (!read) {
    *error = "--bag: " + bag_error;
    return false;
  }
  if (!frame_error.empty()) {
    *error = frame_error;
    return false;
  }
  if (selection.num_read() == 0) {
    *error = "--bag: " + path + ": topic " + topic + " has no messages";
    return false;
  }
  return true;
}

}  // namespace calib
