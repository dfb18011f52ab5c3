#pragma once

#include "core/geometry/rigid3.h"
#include "core/io/camera_yaml.h"

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace calib {

// A recorded ROS 1 bag, seen through calib's own types (docs/ros.md).
//
// This header knows no ROS. Where calib is built with ROS (cmake/CalibRos.cmake,
// CALIB_HAVE_ROS), ros/bag_reader.cc implements OpenBag over librosbag and
// cv_bridge; elsewhere core/io/bag_unavailable.cc does, and OpenBag then says
// that calib was built without ROS. Apps link calib::bag, which is the one or
// the other, so nothing outside ros/ includes a ROS header (DESIGN: nothing
// includes ros/), and a ROS 2 reader would be a third implementation.
//
// Stamps are seconds since the epoch: a message's header.stamp, or the time
// the bag recorded it where header.stamp is zero. Every error message names
// the bag, and the topic and stamp where there is one.

// One topic of the bag: "/usb_cam/image_raw", "sensor_msgs/Image", 812.
struct BagTopic {
  std::string name;
  std::string type;
  std::int64_t message_count = 0;
};

// An image message (sensor_msgs/Image or sensor_msgs/CompressedImage), decoded:
// CV_8UC3 BGR for the colour and Bayer encodings (bgr8, rgb8, bgra8, rgba8,
// bayer_*8), CV_8UC1 for mono8 / 8UC1, CV_16UC1 for mono16 / 16UC1 (thermal
// cameras and depth in millimetres), CV_32FC1 for 32FC1 (depth in metres).
struct BagImage {
  std::size_t index = 0;  // the message's place on its topic, from 0
  double stamp_s = 0;
  std::string frame_id;
  std::string encoding;  // the message's encoding; a CompressedImage's format
  cv::Mat image;
};

// A sensor_msgs/CameraInfo message.
struct BagCameraInfo {
  double stamp_s = 0;
  std::string frame_id;
  CameraInfo info;
};

// One transform of a tf2_msgs/TFMessage on /tf or /tf_static:
// parent_from_child at stamp_s.
struct BagTransform {
  double stamp_s = 0;
  std::string parent_frame;
  std::string child_frame;
  Rigid3 parent_from_child;
  bool is_static = false;  // from /tf_static
};

class Bag {
 public:
  virtual ~Bag() = default;

  virtual const std::string& path() const = 0;

  // Every topic, sorted by name.
  virtual const std::vector<BagTopic>& topics() const = 0;

  // The stamps of an image topic's messages, in bag order, without decoding
  // them. False with *error when the topic is not in the bag (the message
  // lists the bag's topics and types) or is not an image topic.
  virtual bool ImageStamps(const std::string& topic,
                           std::vector<double>* stamps_s,
                           std::string* error) = 0;

  // Decodes an image topic's messages in bag order and calls visit for each
  // whose index `wanted` accepts (every one when `wanted` is empty); visit
  // returns false to stop early. False with *error for a topic as in
  // ImageStamps, and for a message that cannot be decoded (unknown encoding,
  // corrupt data, a truncated bag), naming its stamp.
  virtual bool ReadImages(const std::string& topic,
                          const std::function<bool(std::size_t)>& wanted,
                          const std::function<bool(BagImage&&)>& visit,
                          std::string* error) = 0;

  // Every sensor_msgs/CameraInfo message of a topic, in bag order; false with
  // *error as ImageStamps for a missing or mistyped topic.
  virtual bool ReadCameraInfos(const std::string& topic,
                               std::vector<BagCameraInfo>* infos,
                               std::string* error) = 0;

  // Every transform on /tf and /tf_static, in bag order (none when the bag has
  // neither topic).
  virtual bool ReadTransforms(std::vector<BagTransform>* transforms,
                              std::string* error) = 0;
};

// Opens a bag for reading; nullptr with *error ("<path>: not a bag file",
// "<path>: truncated ...", or that calib was built without ROS).
std::unique_ptr<Bag> OpenBag(const std::string& path, std::string* error);

// False where calib was built without ROS: the apps' --bag flags then exit 2.
bool BagSupportBuiltIn();

// "the bag's topics: /a (sensor_msgs/Image, 200 messages), /b (...)": for
// messages about a missing topic.
std::string DescribeTopics(const std::vector<BagTopic>& topics);

}  // namespace calib
