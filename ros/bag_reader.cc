// OpenBag over librosbag and cv_bridge (core/io/bag.h; docs/ros.md, "Bags").
//
// Nothing here lets an exception out: rosbag throws rosbag::BagException on a
// file that is not a bag or is cut off, ros::serialization throws on a record
// shorter than its message, cv_bridge throws cv_bridge::Exception; each is
// caught and becomes an error naming the bag, the topic and the stamp. Image
// messages are checked (encoding, width * bytes per pixel <= step, data size
// == step * height) before cv_bridge sees them: it would read past the data.
#include "core/io/bag.h"
#include "core/io/camera_yaml.h"

#include <cv_bridge/cv_bridge.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/Header.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

namespace calib {
namespace {

namespace enc = sensor_msgs::image_encodings;

constexpr char kImageType[] = "sensor_msgs/Image";
constexpr char kCompressedImageType[] = "sensor_msgs/CompressedImage";
constexpr char kCameraInfoType[] = "sensor_msgs/CameraInfo";

// "1600000000.066667": microseconds, what a double holds of a stamp of today
// and what the error messages and the apps' frame names show.
std::string FormatStamp(double stamp_s) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.6f", stamp_s);
  return text;
}

// header.stamp, or the record time where header.stamp is zero.
double StampOf(const ros::Time& header_stamp, const ros::Time& record_time) {
  return header_stamp.isZero() ? record_time.toSec() : header_stamp.toSec();
}

// The header of a message whose serialised form starts with a
// std_msgs/Header (Image, CompressedImage, CameraInfo), without deserialising
// the rest: the stamps of an image topic without its pixels.
std_msgs::Header ReadHeader(const rosbag::MessageInstance& message) {
  std::vector<uint8_t> bytes(message.size());
  ros::serialization::OStream out(bytes.data(),
                                  static_cast<uint32_t>(bytes.size()));
  message.write(out);
  ros::serialization::IStream in(bytes.data(),
                                 static_cast<uint32_t>(bytes.size()));
  std_msgs::Header header;
  ros::serialization::deserialize(in, header);
  return header;
}

// The encodings ReadImages decodes to CV_8UC3 BGR, and those it keeps as they
// are (bag.h).
bool IsColourEncoding(const std::string& encoding) {
  return encoding == enc::BGR8 || encoding == enc::RGB8 ||
         encoding == enc::BGRA8 || encoding == enc::RGBA8 ||
         encoding == enc::BAYER_RGGB8 || encoding == enc::BAYER_BGGR8 ||
         encoding == enc::BAYER_GBRG8 || encoding == enc::BAYER_GRBG8;
}
bool IsPlainEncoding(const std::string& encoding) {
  return encoding == enc::MONO8 || encoding == enc::TYPE_8UC1 ||
         encoding == enc::MONO16 || encoding == enc::TYPE_16UC1 ||
         encoding == enc::TYPE_32FC1;
}
constexpr char kKnownEncodings[] =
    "mono8, mono16, bgr8, rgb8, bgra8, rgba8, bayer_rggb8, bayer_bggr8, "
    "bayer_gbrg8, bayer_grbg8, 8UC1, 16UC1, 32FC1";

// A sensor_msgs/Image decoded as bag.h says; false with *error (no bag,
// topic or stamp: the caller adds them).
bool DecodeImage(const sensor_msgs::Image& message,
                 cv::Mat* image,
                 std::string* error) {
  const std::string& encoding = message.encoding;
  const bool colour = IsColourEncoding(encoding);
  if (!colour && !IsPlainEncoding(encoding)) {
    *error = "unknown encoding '" + encoding + "' (calib reads " +
             kKnownEncodings + ")";
    return false;
  }
  const uint64_t pixel_bytes =
      static_cast<uint64_t>(enc::numChannels(encoding)) *
      (enc::bitDepth(encoding) / 8);
  const uint64_t row_bytes = pixel_bytes * message.width;
  const uint64_t data_bytes =
      static_cast<uint64_t>(message.step) * message.height;
  if (message.width == 0 || message.height == 0) {
    *error = "an empty " + std::to_string(message.width) + "x" +
             std::to_string(message.height) + " image";
    return false;
  }
  if (message.step < row_bytes || message.data.size() != data_bytes) {
    *error = "the data does not match the image's size: " +
             std::to_string(message.data.size()) + " bytes for " +
             std::to_string(message.width) + "x" +
             std::to_string(message.height) + " " + encoding + " (" +
             std::to_string(row_bytes) + " bytes a row) with step " +
             std::to_string(message.step) +
             " (step * height = " + std::to_string(data_bytes) + ")";
    return false;
  }
  // toCvCopy swaps the bytes of a big-endian 16-bit or float image, and
  // demosaics the Bayer ones (bilinear, OpenCV's Bayer*2BGR).
  *image =
      cv_bridge::toCvCopy(message, colour ? enc::BGR8 : std::string())->image;
  return true;
}

// A sensor_msgs/CompressedImage decoded (JPEG, PNG, or what else imdecode
// reads) to bag.h's forms: colour as CV_8UC3 BGR, gray as it is.
bool DecodeCompressed(const sensor_msgs::CompressedImage& message,
                      cv::Mat* image,
                      std::string* error) {
  if (message.format.find("compressedDepth") != std::string::npos) {
    *error = "format '" + message.format +
             "' (compressed_depth_image_transport) is not read; record the "
             "raw depth topic";
    return false;
  }
  if (message.data.empty()) {
    *error = "no data";
    return false;
  }
  cv::Mat decoded = cv::imdecode(message.data, cv::IMREAD_UNCHANGED);
  if (decoded.empty()) {
    *error = "cannot decode its " + std::to_string(message.data.size()) +
             " bytes of format '" + message.format + "'";
    return false;
  }
  if (decoded.channels() == 4) {
    cv::cvtColor(decoded, decoded, cv::COLOR_BGRA2BGR);
  }
  if (decoded.channels() == 3 && decoded.depth() == CV_16U) {
    decoded.convertTo(decoded, CV_8U, 1.0 / 256);
  }
  if (decoded.channels() == 2) {
    *error = "a two-channel image of format '" + message.format + "'";
    return false;
  }
  *image = decoded;
  return true;
}

bool ToCameraInfo(const sensor_msgs::CameraInfo& message,
                  CameraInfo* info,
                  std::string* error) {
  info->image_width = static_cast<int>(message.width);
  info->image_height = static_cast<int>(message.height);
  info->distortion_model = message.distortion_model;
  info->distortion_coefficients = message.D;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      info->camera_matrix(r, c) = message.K[r * 3 + c];
      info->rectification_matrix(r, c) = message.R[r * 3 + c];
    }
    for (int c = 0; c < 4; ++c) {
      info->projection_matrix(r, c) = message.P[r * 4 + c];
    }
  }
  return CheckCameraInfo(*info, error);
}

bool ToTransform(const geometry_msgs::TransformStamped& message,
                 Rigid3* parent_from_child,
                 std::string* error) {
  const geometry_msgs::Vector3& t = message.transform.translation;
  const geometry_msgs::Quaternion& q = message.transform.rotation;
  const Eigen::Vector3d translation(t.x, t.y, t.z);
  const Eigen::Quaterniond rotation(q.w, q.x, q.y, q.z);
  if (!translation.allFinite() || !rotation.coeffs().allFinite() ||
      rotation.norm() < 1e-6) {
    *error = "not a rigid transform (translation " + std::to_string(t.x) + " " +
             std::to_string(t.y) + " " + std::to_string(t.z) +
             ", quaternion x y z w " + std::to_string(q.x) + " " +
             std::to_string(q.y) + " " + std::to_string(q.z) + " " +
             std::to_string(q.w) + ")";
    return false;
  }
  *parent_from_child = Rigid3(rotation, translation);  // normalises
  return true;
}

// The first line of a ROS 1 bag (format 2.0, the one rosbag writes).
constexpr char kBagVersionLine[] = "#ROSBAG V2.0";

bool StartsLikeABag(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string start(sizeof(kBagVersionLine) - 1, '\0');
  in.read(&start[0], static_cast<std::streamsize>(start.size()));
  return in && start == kBagVersionLine;
}

class RosBag : public Bag {
 public:
  explicit RosBag(std::string path) : path_(std::move(path)) {}

  // Opens the bag and lists its topics; false with *error.
  bool Open(std::string* error);

  const std::string& path() const override { return path_; }
  const std::vector<BagTopic>& topics() const override { return topics_; }

  bool ImageStamps(const std::string& topic,
                   std::vector<double>* stamps_s,
                   std::string* error) override;
  bool ReadImages(const std::string& topic,
                  const std::function<bool(std::size_t)>& wanted,
                  const std::function<bool(BagImage&&)>& visit,
                  std::string* error) override;
  bool ReadCameraInfos(const std::string& topic,
                       std::vector<BagCameraInfo>* infos,
                       std::string* error) override;
  bool ReadTransforms(std::vector<BagTransform>* transforms,
                      std::string* error) override;

 private:
  // The topic's type when it is in the bag and one of `types` (`what` names
  // them in the message: "an image"); nullptr with *error otherwise.
  const BagTopic* FindTopic(const std::string& topic,
                            const std::vector<std::string>& types,
                            const std::string& what,
                            std::string* error) const;

  // "<bag>: topic /cam, message 12 (stamp 100.066667): " + what.
  std::string MessageError(const std::string& topic,
                           std::size_t index,
                           double stamp_s,
                           const std::string& what) const {
    return path_ + ": topic " + topic + ", message " + std::to_string(index) +
           " (stamp " + FormatStamp(stamp_s) + "): " + what;
  }
  // A rosbag or deserialisation exception while reading a topic.
  std::string ReadError(const std::string& topic,
                        std::size_t index,
                        double stamp_s,
                        const std::exception& e) const {
    return MessageError(topic,
                        index,
                        stamp_s,
                        std::string("cannot read the message (the bag is "
                                    "corrupt or cut off): ") +
                            e.what());
  }

  std::string path_;
  rosbag::Bag bag_;
  std::vector<BagTopic> topics_;
};

bool RosBag::Open(std::string* error) {
  std::error_code code;
  const std::filesystem::file_status status =
      std::filesystem::status(path_, code);
  if (!std::filesystem::exists(status)) {
    *error = path_ + ": no such file";
    return false;
  }
  if (std::filesystem::is_directory(status)) {
    *error = path_ + ": is a directory, not a bag file";
    return false;
  }
  try {
    bag_.open(path_, rosbag::bagmode::Read);
    rosbag::View view(bag_);
    std::map<std::string, BagTopic> by_name;
    for (const rosbag::ConnectionInfo* connection : view.getConnections()) {
      BagTopic& topic = by_name[connection->topic];
      if (topic.name.empty()) {
        topic.name = connection->topic;
        topic.type = connection->datatype;
      }
    }
    for (auto& [name, topic] : by_name) {
      rosbag::View messages(bag_, rosbag::TopicQuery(name));
      topic.message_count = messages.size();
      topics_.push_back(topic);
    }
  } catch (const rosbag::BagUnindexedException&) {
    *error = path_ +
             ": truncated, or its recording was not closed: the bag has no "
             "index (`rosbag reindex` repairs a bag whose recording was cut "
             "off)";
    return false;
  } catch (const std::exception& e) {
    // rosbag says "Error reading version line" of a text file and "Error
    // reading from file: wanted 4 bytes, read 0 bytes" of a bag cut off in
    // its header or index: the first line tells the two apart.
    if (!StartsLikeABag(path_)) {
      *error = path_ + ": not a bag file (it does not start with \"" +
               kBagVersionLine + "\")";
    } else {
      *error = path_ + ": truncated or corrupt: " + e.what();
    }
    return false;
  }
  return true;
}

const BagTopic* RosBag::FindTopic(const std::string& topic,
                                  const std::vector<std::string>& types,
                                  const std::string& what,
                                  std::string* error) const {
  for (const BagTopic& candidate : topics_) {
    if (candidate.name != topic) continue;
    if (std::find(types.begin(), types.end(), candidate.type) != types.end()) {
      return &candidate;
    }
    std::string wanted;
    for (std::size_t i = 0; i < types.size(); ++i) {
      wanted += (i ? " or " : "") + types[i];
    }
    *error = path_ + ": topic " + topic + " is " + candidate.type + ", not " +
             what + " topic (" + wanted + ")";
    return nullptr;
  }
  *error = path_ + ": no topic " + topic + "; " + DescribeTopics(topics_);
  return nullptr;
}

bool RosBag::ImageStamps(const std::string& topic,
                         std::vector<double>* stamps_s,
                         std::string* error) {
  if (!FindTopic(
          topic, {kImageType, kCompressedImageType}, "an image", error)) {
    return false;
  }
  stamps_s->clear();
  double stamp_s = 0;
  try {
    rosbag::View view(bag_, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& message : view) {
      stamp_s = message.getTime().toSec();
      stamp_s = StampOf(ReadHeader(message).stamp, message.getTime());
      stamps_s->push_back(stamp_s);
    }
  } catch (const std::exception& e) {
    *error = ReadError(topic, stamps_s->size(), stamp_s, e);
    return false;
  }
  return true;
}

bool RosBag::ReadImages(const std::string& topic,
                        const std::function<bool(std::size_t)>& wanted,
                        const std::function<bool(BagImage&&)>& visit,
                        std::string* error) {
  const BagTopic* found =
      FindTopic(topic, {kImageType, kCompressedImageType}, "an image", error);
  if (!found) return false;
  const bool compressed = found->type == kCompressedImageType;
  std::size_t index = 0;
  double stamp_s = 0;
  try {
    rosbag::View view(bag_, rosbag::TopicQuery(topic));
    for (auto it = view.begin(); it != view.end(); ++it, ++index) {
      const rosbag::MessageInstance& message = *it;
      stamp_s = message.getTime().toSec();
      if (wanted && !wanted(index)) continue;
      BagImage image;
      image.index = index;
      std::string what;
      bool decoded = false;
      if (compressed) {
        const auto m = message.instantiate<sensor_msgs::CompressedImage>();
        if (!m) throw std::runtime_error("not a CompressedImage (MD5 differs)");
        stamp_s = image.stamp_s = StampOf(m->header.stamp, message.getTime());
        image.frame_id = m->header.frame_id;
        image.encoding = m->format;
        decoded = DecodeCompressed(*m, &image.image, &what);
      } else {
        const auto m = message.instantiate<sensor_msgs::Image>();
        if (!m) throw std::runtime_error("not an Image (MD5 differs)");
        stamp_s = image.stamp_s = StampOf(m->header.stamp, message.getTime());
        image.frame_id = m->header.frame_id;
        image.encoding = m->encoding;
        try {
          decoded = DecodeImage(*m, &image.image, &what);
        } catch (const std::exception& e) {  // cv_bridge::Exception, cv::
          what = std::string("cannot decode it: ") + e.what();
        }
      }
      if (!decoded) {
        *error = MessageError(topic, index, stamp_s, what);
        return false;
      }
      if (!visit(std::move(image))) break;
    }
  } catch (const std::exception& e) {
    *error = ReadError(topic, index, stamp_s, e);
    return false;
  }
  return true;
}

bool RosBag::ReadCameraInfos(const std::string& topic,
                             std::vector<BagCameraInfo>* infos,
                             std::string* error) {
  if (!FindTopic(topic, {kCameraInfoType}, "a camera_info", error)) {
    return false;
  }
  infos->clear();
  double stamp_s = 0;
  try {
    rosbag::View view(bag_, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& message : view) {
      stamp_s = message.getTime().toSec();
      const auto m = message.instantiate<sensor_msgs::CameraInfo>();
      if (!m) throw std::runtime_error("not a CameraInfo (MD5 differs)");
      BagCameraInfo info;
      stamp_s = info.stamp_s = StampOf(m->header.stamp, message.getTime());
      info.frame_id = m->header.frame_id;
      std::string what;
      if (!ToCameraInfo(*m, &info.info, &what)) {
        *error = MessageError(
            topic, infos->size(), stamp_s, "not a usable camera_info: " + what);
        return false;
      }
      infos->push_back(std::move(info));
    }
  } catch (const std::exception& e) {
    *error = ReadError(topic, infos->size(), stamp_s, e);
    return false;
  }
  return true;
}

bool RosBag::ReadTransforms(std::vector<BagTransform>* transforms,
                            std::string* error) {
  transforms->clear();
  std::vector<std::string> topics;
  for (const char* topic : {"/tf", "/tf_static"}) {
    const bool present =
        std::any_of(topics_.begin(), topics_.end(), [&](const BagTopic& t) {
          return t.name == topic;
        });
    if (!present) continue;
    // tf/tfMessage is the same message under ROS' older name.
    if (!FindTopic(
            topic, {"tf2_msgs/TFMessage", "tf/tfMessage"}, "a tf", error)) {
      return false;
    }
    topics.push_back(topic);
  }
  if (topics.empty()) return true;
  std::string topic;
  std::map<std::string, std::size_t> count;  // messages read, per topic
  std::size_t index = 0;
  double stamp_s = 0;
  try {
    rosbag::View view(bag_, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& message : view) {
      topic = message.getTopic();
      index = count[topic]++;
      stamp_s = message.getTime().toSec();
      const auto m = message.instantiate<tf2_msgs::TFMessage>();
      if (!m) throw std::runtime_error("not a TFMessage (MD5 differs)");
      for (const geometry_msgs::TransformStamped& t : m->transforms) {
        BagTransform transform;
        stamp_s = transform.stamp_s =
            StampOf(t.header.stamp, message.getTime());
        transform.parent_frame = t.header.frame_id;
        transform.child_frame = t.child_frame_id;
        transform.is_static = topic == "/tf_static";
        std::string what;
        if (!ToTransform(t, &transform.parent_from_child, &what)) {
          *error = MessageError(
              topic,
              index,
              stamp_s,
              t.header.frame_id + " from " + t.child_frame_id + ": " + what);
          return false;
        }
        transforms->push_back(std::move(transform));
      }
    }
  } catch (const std::exception& e) {
    *error = ReadError(topic.empty() ? topics[0] : topic, index, stamp_s, e);
    return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<Bag> OpenBag(const std::string& path, std::string* error) {
  auto bag = std::make_unique<RosBag>(path);
  if (!bag->Open(error)) return nullptr;
  return bag;
}

bool BagSupportBuiltIn() { return true; }

}  // namespace calib
