// write_bag: writes a ROS 1 bag from a text spec, for the tests of the apps'
// --bag input (docs/ros.md). Written with librosbag itself, so the bags are
// what `rosbag record` writes.
//
//   write_bag SPEC OUT.bag
//
// SPEC has one message per line ('#' starts a comment; blank lines are
// skipped); the bag's record time of each message is its stamp plus the
// optional `receive=SECONDS` offset (options, `NAME=VALUE` words, go anywhere
// on a line after its kind):
//
//   image TOPIC STAMP_S FRAME_ID ENCODING PATH [blur=PX] [defocus=SIGMA]
//         [receive=S] [label=NAME] [drop_bytes=N]
//       sensor_msgs/Image. PATH is read as it is (cv::IMREAD_UNCHANGED) and
//       converted to ENCODING: bgr8, rgb8, bgra8, rgba8, mono8 (from colour or
//       gray), bayer_rggb8 / bayer_bggr8 / bayer_gbrg8 / bayer_grbg8 (a mosaic
//       of the colour image), mono16 / 16UC1 (a 16-bit file as it is; an 8-bit
//       one times 256), 32FC1 (a 16-bit file times 0.001: millimetres to
//       metres). blur=PX smears the image horizontally over PX pixels (motion
//       blur: it leaves the horizontal edges sharp, so calib's blur test, which
//       looks at the sharpest edges, does not see it on a still board);
//       defocus=SIGMA blurs it with a Gaussian of SIGMA px (an out-of-focus
//       frame, which the blur test sees). STAMP_S 0 writes header.stamp 0
//       (the reader then takes the record time). For the tests of bad
//       messages: label=NAME writes NAME as the message's encoding (the data
//       stay ENCODING's), drop_bytes=N leaves the data's last N bytes out
//       (the data no longer match step * height).
//   compressed TOPIC STAMP_S FRAME_ID FORMAT PATH [receive=S]
//       sensor_msgs/CompressedImage with PATH's bytes as they are; FORMAT is
//       the message's format field ("jpeg", "png", "bgr8; jpeg compressed
//       bgr8").
//   camera_info TOPIC STAMP_S FRAME_ID PATH [receive=S] [model=NAME]
//       sensor_msgs/CameraInfo from an ost.yaml (ROS camera_info YAML);
//       model=NAME writes NAME as its distortion_model (a bad camera_info).
//   tf STAMP_S PARENT CHILD TX TY TZ QX QY QZ QW [receive=S]
//   tf_static STAMP_S PARENT CHILD TX TY TZ QX QY QZ QW [receive=S]
//       one geometry_msgs/TransformStamped (parent_from_child) in a
//       tf2_msgs/TFMessage on /tf or /tf_static.
//   string TOPIC STAMP_S TEXT
//       std_msgs/String (a topic of the wrong type for the tests).
//
// Exit 0 on success; 1 with a message naming the spec's line otherwise.
#include "core/io/camera_yaml.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Line {
  std::vector<std::string> words;
  double blur_px = 0;
  double defocus_sigma_px = 0;
  double receive_offset_s = 0;
  std::string label;             // image: the encoding field, when not empty
  std::size_t drop_bytes = 0;    // image: data bytes left out at the end
  std::string distortion_model;  // camera_info: when not empty
};

ros::Time Stamp(double seconds) {
  ros::Time time;
  time.fromSec(seconds);
  return time;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The Bayer mosaic of a BGR image; `pattern` is the 2x2 top-left block, e.g.
// "rggb".
cv::Mat Mosaic(const cv::Mat& bgr, const std::string& pattern) {
  cv::Mat mosaic(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const char c = pattern[(y % 2) * 2 + (x % 2)];
      const int channel = c == 'b' ? 0 : c == 'g' ? 1 : 2;
      mosaic.at<uint8_t>(y, x) = bgr.at<cv::Vec3b>(y, x)[channel];
    }
  }
  return mosaic;
}

cv::Mat ToBgr(const cv::Mat& image) {
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = image;
  }
  if (bgr.depth() == CV_16U) bgr.convertTo(bgr, CV_8U, 1.0 / 256);
  return bgr;
}

// PATH converted to `encoding` (see the header comment).
cv::Mat Convert(const cv::Mat& image, const std::string& encoding) {
  namespace enc = sensor_msgs::image_encodings;
  cv::Mat out;
  if (encoding == enc::BGR8) return ToBgr(image);
  if (encoding == enc::RGB8) {
    cv::cvtColor(ToBgr(image), out, cv::COLOR_BGR2RGB);
    return out;
  }
  if (encoding == enc::BGRA8) {
    cv::cvtColor(ToBgr(image), out, cv::COLOR_BGR2BGRA);
    return out;
  }
  if (encoding == enc::RGBA8) {
    cv::cvtColor(ToBgr(image), out, cv::COLOR_BGR2RGBA);
    return out;
  }
  if (encoding == enc::MONO8 || encoding == enc::TYPE_8UC1) {
    if (image.channels() == 1 && image.depth() == CV_8U) return image;
    cv::cvtColor(ToBgr(image), out, cv::COLOR_BGR2GRAY);
    return out;
  }
  if (encoding.rfind("bayer_", 0) == 0 && encoding.size() == 11 &&
      encoding.substr(10) == "8") {
    return Mosaic(ToBgr(image), encoding.substr(6, 4));
  }
  if (encoding == enc::MONO16 || encoding == enc::TYPE_16UC1) {
    if (image.channels() != 1) throw std::runtime_error("needs a gray image");
    if (image.depth() == CV_16U) return image;
    image.convertTo(out, CV_16U, 256);
    return out;
  }
  if (encoding == enc::TYPE_32FC1) {
    if (image.channels() != 1 || image.depth() != CV_16U) {
      throw std::runtime_error("32FC1 needs a 16-bit gray image");
    }
    image.convertTo(out, CV_32F, 0.001);
    return out;
  }
  throw std::runtime_error("unknown encoding '" + encoding + "'");
}

sensor_msgs::Image ImageMessage(const Line& line) {
  const std::string& path = line.words[5];
  cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw std::runtime_error("cannot read image " + path);
  if (line.blur_px > 1) {
    const int length = static_cast<int>(line.blur_px);
    cv::Mat kernel = cv::Mat::ones(1, length, CV_32F) / length;
    cv::filter2D(image, image, -1, kernel);
  }
  if (line.defocus_sigma_px > 0) {
    cv::GaussianBlur(image, image, cv::Size(), line.defocus_sigma_px);
  }
  const cv::Mat converted = Convert(image, line.words[4]);
  sensor_msgs::Image message;
  message.header.stamp = Stamp(std::stod(line.words[2]));
  message.header.frame_id = line.words[3];
  message.encoding = line.label.empty() ? line.words[4] : line.label;
  message.height = converted.rows;
  message.width = converted.cols;
  message.is_bigendian = 0;
  message.step = static_cast<uint32_t>(converted.cols * converted.elemSize());
  message.data.resize(static_cast<size_t>(message.step) * converted.rows);
  for (int y = 0; y < converted.rows; ++y) {
    std::copy(converted.ptr<uint8_t>(y),
              converted.ptr<uint8_t>(y) + message.step,
              message.data.begin() + static_cast<size_t>(y) * message.step);
  }
  if (line.drop_bytes > message.data.size()) {
    throw std::runtime_error("drop_bytes is more than the image's data");
  }
  message.data.resize(message.data.size() - line.drop_bytes);
  return message;
}

sensor_msgs::CameraInfo CameraInfoMessage(const Line& line) {
  const std::string& path = line.words[4];
  calib::CameraInfo info;
  std::string error;
  if (!calib::CameraInfoFromRosYaml(ReadFile(path), path, &info, &error)) {
    throw std::runtime_error(error);
  }
  sensor_msgs::CameraInfo message;
  message.header.stamp = Stamp(std::stod(line.words[2]));
  message.header.frame_id = line.words[3];
  message.width = info.image_width;
  message.height = info.image_height;
  message.distortion_model = line.distortion_model.empty()
                                 ? info.distortion_model
                                 : line.distortion_model;
  message.D = info.distortion_coefficients;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      message.K[r * 3 + c] = info.camera_matrix(r, c);
      message.R[r * 3 + c] = info.rectification_matrix(r, c);
    }
    for (int c = 0; c < 4; ++c) {
      message.P[r * 4 + c] = info.projection_matrix(r, c);
    }
  }
  return message;
}

tf2_msgs::TFMessage TransformMessage(const Line& line) {
  if (line.words.size() != 11) {
    throw std::runtime_error("a tf line has 10 fields after its kind");
  }
  geometry_msgs::TransformStamped transform;
  transform.header.stamp = Stamp(std::stod(line.words[1]));
  transform.header.frame_id = line.words[2];
  transform.child_frame_id = line.words[3];
  transform.transform.translation.x = std::stod(line.words[4]);
  transform.transform.translation.y = std::stod(line.words[5]);
  transform.transform.translation.z = std::stod(line.words[6]);
  transform.transform.rotation.x = std::stod(line.words[7]);
  transform.transform.rotation.y = std::stod(line.words[8]);
  transform.transform.rotation.z = std::stod(line.words[9]);
  transform.transform.rotation.w = std::stod(line.words[10]);
  tf2_msgs::TFMessage message;
  message.transforms.push_back(transform);
  return message;
}

void WriteLine(const Line& line, rosbag::Bag* bag) {
  const std::vector<std::string>& w = line.words;
  const std::string& kind = w[0];
  auto need = [&](size_t n) {
    if (w.size() != n) {
      throw std::runtime_error("'" + kind + "' needs " + std::to_string(n - 1) +
                               " fields");
    }
  };
  if (kind == "tf" || kind == "tf_static") {
    need(11);
    const double stamp_s = std::stod(w[1]);
    bag->write(kind == "tf" ? "/tf" : "/tf_static",
               Stamp(std::max(stamp_s, 1e-3) + line.receive_offset_s),
               TransformMessage(line));
    return;
  }
  if (w.size() < 3) throw std::runtime_error("too few fields");
  const ros::Time record_time =
      Stamp(std::max(std::stod(w[2]), 1e-3) + line.receive_offset_s);
  if (kind == "image") {
    need(6);
    bag->write(w[1], record_time, ImageMessage(line));
  } else if (kind == "compressed") {
    need(6);
    sensor_msgs::CompressedImage message;
    message.header.stamp = Stamp(std::stod(w[2]));
    message.header.frame_id = w[3];
    message.format = w[4];
    const std::string bytes = ReadFile(w[5]);
    message.data.assign(bytes.begin(), bytes.end());
    bag->write(w[1], record_time, message);
  } else if (kind == "camera_info") {
    need(5);
    bag->write(w[1], record_time, CameraInfoMessage(line));
  } else if (kind == "string") {
    need(4);
    std_msgs::String message;
    message.data = w[3];
    bag->write(w[1], record_time, message);
  } else {
    throw std::runtime_error("unknown kind '" + kind + "'");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: write_bag SPEC OUT.bag\n";
    return 2;
  }
  std::ifstream spec(argv[1]);
  if (!spec) {
    std::cerr << argv[1] << ": cannot read\n";
    return 1;
  }
  rosbag::Bag bag;
  try {
    bag.open(argv[2], rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    std::cerr << argv[2] << ": " << e.what() << "\n";
    return 1;
  }
  std::string text;
  int number = 0;
  while (std::getline(spec, text)) {
    ++number;
    const size_t hash = text.find('#');
    if (hash != std::string::npos) text.erase(hash);
    Line line;
    std::istringstream words(text);
    for (std::string word; words >> word;) {
      if (word.rfind("blur=", 0) == 0) {
        line.blur_px = std::stod(word.substr(5));
      } else if (word.rfind("defocus=", 0) == 0) {
        line.defocus_sigma_px = std::stod(word.substr(8));
      } else if (word.rfind("receive=", 0) == 0) {
        line.receive_offset_s = std::stod(word.substr(8));
      } else if (word.rfind("label=", 0) == 0) {
        line.label = word.substr(6);
      } else if (word.rfind("drop_bytes=", 0) == 0) {
        line.drop_bytes = std::stoul(word.substr(11));
      } else if (word.rfind("model=", 0) == 0) {
        line.distortion_model = word.substr(6);
      } else {
        line.words.push_back(word);
      }
    }
    if (line.words.empty()) continue;
    try {
      WriteLine(line, &bag);
    } catch (const std::exception& e) {
      std::cerr << argv[1] << ":" << number << ": " << e.what() << "\n";
      bag.close();
      std::remove(argv[2]);
      return 1;
    }
  }
  bag.close();
  return 0;
}
