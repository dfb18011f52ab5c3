#pragma once

// calib_thermal --bag (docs/calib_thermal.md, "Bags"): RGB + depth + thermal
// triplets from a recorded ROS 1 bag, paired by stamps (core/io/stamp_sync.h),
// kept when the board is found in the RGB and the thermal image and its view
// differs from the kept ones (ROS's rule, core/detect/frame_selection.h), and
// the cameras from the camera_info topics. calib_thermal_main.cc calls
// CheckThermalBagFlags and LoadThermalBag and solves the frames as --frames'.

#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/detect/thermal.h"
#include "core/io/bag.h"
#include "core/io/stamp_sync.h"

#include <gflags/gflags.h>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

DECLARE_string(bag);
DECLARE_string(rgb_topic);
DECLARE_string(depth_topic);
DECLARE_string(thermal_topic);
DECLARE_string(rgb_info_topic);
DECLARE_string(thermal_info_topic);
DECLARE_double(max_sync_dt);

namespace calib {

// One kept triplet of a bag.
struct ThermalBagFrame {
  std::string name;  // "frame 2 (/camera/color/image_raw at 12.345678 s)"
  // "<bag>: <topic> at <stamp> s", one per image: what messages about the
  // image name (as a file's path names a file).
  std::string rgb_label, depth_label, thermal_label;
  double rgb_stamp_s = 0, depth_stamp_s = 0, thermal_stamp_s = 0;
  cv::Mat rgb;      // CV_8UC3 BGR
  cv::Mat depth;    // CV_16UC1 in units of depth_unit_m (ThermalBagOptions)
  cv::Mat thermal;  // CV_8UC1, CV_16UC1 or CV_8UC3, as decoded
  std::vector<Eigen::Vector2d> rgb_px, thermal_px;   // the boards' corners
  std::string rgb_description, thermal_description;  // the detections' lines
};

struct ThermalBagOptions {
  std::string rgb_topic, depth_topic, thermal_topic;
  std::string rgb_info_topic, thermal_info_topic;  // empty = not read
  double max_sync_dt_s = 0.2;
  // A 32FC1 depth (m) becomes CV_16UC1 in these units (--depth_scale): value
  // round(d / depth_unit_m); NaN, infinite, <= 0 or past 65535 units = 0 (no
  // depth). A 16UC1 depth is kept as it is.
  double depth_unit_m = 0.001;
  BoardSpec board;
  ThermalPolarity polarity = ThermalPolarity::kAuto;
  // ROS's min_difference (FrameSelectionOptions): a triplet is kept when its
  // RGB board view is farther than this from every kept one.
  double min_difference = 0.2;
};

struct ThermalBagData {
  std::vector<ThermalBagFrame> frames;  // kept, by RGB stamp
  // Triplets left out: no board in one of the images (one line each, naming
  // the image), and one line counting those similar to a kept one.
  std::vector<std::string> skipped;
  // Progress lines (stderr): the topics' counts, the pairing, each decision.
  std::vector<std::string> log;
  std::size_t num_triplets = 0;  // paired within max_sync_dt_s
  Eigen::Vector2i rgb_size = Eigen::Vector2i::Zero();
  Eigen::Vector2i thermal_size = Eigen::Vector2i::Zero();
  // From the first message of rgb_info_topic / thermal_info_topic when given
  // (the thermal one only when its camera matrix is set: a driver without a
  // calibration publishes zeros), checked against the images' size.
  std::optional<CameraSpec> rgb_camera;
  std::optional<CameraSpec> thermal_camera;
  std::string thermal_info_note;  // why thermal_camera is absent, if given
};

// Reads the triplets of `bag` under `options` into *data. False with *error
// (exit status 1: the data) for a missing topic (the message lists the bag's
// topics), a topic of the wrong type, no triplet within max_sync_dt_s (the
// nearest gaps found are said), an image of the wrong type or size, a
// camera_info that does not fit the images: each naming the bag, the topic
// and the stamp where there is one. An image topic's messages are decoded one
// at a time: the RGB ones of the triplets, then the thermal ones whose RGB
// image shows the board, then the three images of the kept triplets.
bool ReadThermalBag(Bag& bag,
                    const ThermalBagOptions& options,
                    ThermalBagData* data,
                    std::string* error);

// Every synchronised triplet of a bag, for calib_thermal --align --bag: all
// the triplets within max_sync_dt_s (no board, no selection), each one's
// three images decoded only when Read asks for it, so that a long bag is
// never in memory at once.
class ThermalBagTriplets {
 public:
  // Pairs the stamps of `options`' three image topics (max_sync_dt_s and
  // depth_unit_m are used; the board and camera_info topics are not) and
  // appends the pairing's line to *log. False with *error as ReadThermalBag
  // for a missing topic or no triplet. `bag` must outlive this object.
  bool Open(Bag* bag,
            const ThermalBagOptions& options,
            std::vector<std::string>* log,
            std::string* error);
  std::size_t size() const { return triplets_.size(); }
  // The RGB stamp of triplet k (the triplets are by RGB stamp).
  double rgb_stamp_s(std::size_t k) const;
  // Decodes triplet k into *frame: its name, labels, stamps and images (no
  // corners). False with *error naming the message for an image of the wrong
  // type, of a size other than the earlier ones', or a depth image not the
  // RGB image's size.
  bool Read(std::size_t k, ThermalBagFrame* frame, std::string* error);

 private:
  Bag* bag_ = nullptr;
  ThermalBagOptions options_;
  std::vector<StampTriplet> triplets_;
  std::vector<double> rgb_stamps_s_;  // every RGB message's, by index
  Eigen::Vector2i rgb_size_ = Eigen::Vector2i::Zero();
  Eigen::Vector2i depth_size_ = Eigen::Vector2i::Zero();
  Eigen::Vector2i thermal_size_ = Eigen::Vector2i::Zero();
};

// The flags' checks before any work (usage errors, exit 2, printed):
// --bag with --frames or --frames_list, --bag without the three image
// topics, the topic flags or --max_sync_dt without --bag, --max_sync_dt not
// a number >= 0. `frames_given`: --frames or --frames_list is.
int CheckThermalBagFlags(bool frames_given);

// Opens --bag and reads it (ReadThermalBag with the flags' topics), printing
// the log to stderr: kExitSuccess, or the failure printed (exit 2 where calib
// was built without ROS, 1 for a file that is not a bag and the data errors).
int LoadThermalBag(const BoardSpec& board,
                   ThermalPolarity polarity,
                   double depth_scale_m,
                   ThermalBagData* data);

// The report's input lines for a bag run: the bag and its topics, and where
// the cameras came from (replacing the empty --rgb_intrinsics /
// --thermal_intrinsics entries when a camera_info topic gave them).
void AddThermalBagInputs(
    const ThermalBagData& data,
    std::vector<std::pair<std::string, std::string>>* inputs);

}  // namespace calib
