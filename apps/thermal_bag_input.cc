#include "apps/thermal_bag_input.h"

#include "apps/app_util.h"
#include "core/detect/frame_selection.h"
#include "core/io/stamp_sync.h"
#include "core/io/yaml_text.h"
#include "core/report/number_format.h"
#include "problems/thermal_rgb/thermal_rgb_types.h"

#include <gflags/gflags.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <map>
#include <memory>

DEFINE_string(bag,
              "",
              "A ROS 1 bag to read the triplets from instead of --frames: "
              "needs --rgb_topic, --depth_topic and --thermal_topic "
              "(docs/calib_thermal.md, \"Bags\").");
DEFINE_string(rgb_topic, "", "--bag: the colour image topic.");
DEFINE_string(depth_topic,
              "",
              "--bag: the depth topic, aligned to the colour image: 16UC1 "
              "(--depth_scale metres per unit) or 32FC1 (metres).");
DEFINE_string(thermal_topic,
              "",
              "--bag: the thermal image topic (mono8, mono16, ...).");
DEFINE_string(rgb_info_topic,
              "",
              "--bag: a sensor_msgs/CameraInfo topic of the colour camera, "
              "read when --rgb_intrinsics is not given.");
DEFINE_string(thermal_info_topic,
              "",
              "--bag: a sensor_msgs/CameraInfo topic of the thermal camera: "
              "the guess when --thermal_intrinsics is not given.");
DEFINE_double(max_sync_dt,
              0.2,
              "--bag: a depth and a thermal message pair with an RGB frame "
              "when each is within this many seconds of it (nearest first, "
              "each message once).");

namespace calib {
namespace {

std::string StampText(double stamp_s) { return FormatFixed(stamp_s, 6); }

std::string Label(const Bag& bag, const std::string& topic, double stamp_s) {
  return bag.path() + ": " + topic + " at " + StampText(stamp_s) + " s";
}

std::string SizeText(const Eigen::Vector2i& size) {
  return std::to_string(size.x()) + "x" + std::to_string(size.y());
}

std::string GapText(double gap_s) {
  return std::isfinite(gap_s) ? FormatFixed(gap_s, 3) + " s" : "none";
}

// The image of a message as calib_thermal uses it, or false with *error
// (naming the message) for a type it cannot use. kind: "RGB", "depth",
// "thermal".
bool ConvertImage(const std::string& kind,
                  const std::string& label,
                  double depth_unit_m,
                  BagImage&& message,
                  cv::Mat* image,
                  std::string* error) {
  const int type = message.image.type();
  const std::string what =
      label + ": the " + kind + " image is " + message.encoding + " (" +
      std::to_string(message.image.channels()) + " channel(s), " +
      std::to_string(8 * message.image.elemSize1()) + "-bit)";
  if (kind == "RGB") {
    if (type == CV_8UC3) {
      *image = std::move(message.image);
    } else if (type == CV_8UC1) {
      cv::cvtColor(message.image, *image, cv::COLOR_GRAY2BGR);
    } else {
      *error = what + "; calib_thermal needs an 8-bit colour or mono image";
      return false;
    }
  } else if (kind == "depth") {
    if (type == CV_16UC1) {
      *image = std::move(message.image);
    } else if (type == CV_32FC1) {
      // Metres to units of depth_unit_m; what cannot be a unit count is no
      // depth (0), as a RealSense marks it.
      image->create(message.image.size(), CV_16UC1);
      for (int r = 0; r < image->rows; ++r) {
        const float* in = message.image.ptr<float>(r);
        std::uint16_t* out = image->ptr<std::uint16_t>(r);
        for (int c = 0; c < image->cols; ++c) {
          const double units = std::round(in[c] / depth_unit_m);
          out[c] = std::isfinite(units) && units > 0 && units <= 65535
                       ? static_cast<std::uint16_t>(units)
                       : 0;
        }
      }
    } else {
      *error = what +
               "; calib_thermal needs 16UC1 (depth units, --depth_scale) or "
               "32FC1 (metres)";
      return false;
    }
  } else if (type == CV_8UC1 || type == CV_16UC1 || type == CV_8UC3) {
    *image = std::move(message.image);
  } else {
    *error = what + "; calib_thermal needs mono8, mono16 or 8-bit colour";
    return false;
  }
  return true;
}

// A camera_info message as a CameraSpec, or false with *error naming it.
bool CameraFromInfo(const std::string& label,
                    const CameraInfo& info,
                    CameraSpec* camera,
                    std::string* error) {
  const auto model = CameraModelTypeFromRosName(info.distortion_model);
  std::optional<std::vector<double>> params;
  if (model) {
    params = ParamsFromOpenCV(
        *model, info.camera_matrix, info.distortion_coefficients);
  }
  if (!params) {
    *error = label + ": the camera matrix or distortion of model '" +
             info.distortion_model + "' cannot be used";
    return false;
  }
  camera->type = *model;
  camera->params = *params;
  camera->image_size = Eigen::Vector2i(info.image_width, info.image_height);
  return true;
}

// False for the camera_info of an uncalibrated camera (a driver without a
// calibration publishes a zero camera matrix).
bool Calibrated(const CameraInfo& info) {
  return info.camera_matrix(0, 0) > 0 && info.camera_matrix(1, 1) > 0;
}

// The first message of a camera_info topic, or false with *error.
bool FirstCameraInfo(Bag& bag,
                     const std::string& topic,
                     BagCameraInfo* first,
                     std::string* error) {
  std::vector<BagCameraInfo> infos;
  if (!bag.ReadCameraInfos(topic, &infos, error)) return false;
  if (infos.empty()) {
    *error = bag.path() + ": " + topic + " has no camera_info message";
    return false;
  }
  *first = infos.front();
  return true;
}

// The camera of a camera_info message checked against the images' size: the
// same size (when the message has one) and the principal point inside.
bool CheckCameraAgainstImages(const std::string& label,
                              const std::string& what,
                              const CameraSpec& camera,
                              const Eigen::Vector2i& image_size,
                              std::string* error) {
  if (camera.image_size.x() != 0 && camera.image_size != image_size) {
    *error = label + ": the camera_info is for " + SizeText(camera.image_size) +
             " images, the " + what + " images are " + SizeText(image_size);
    return false;
  }
  const std::vector<double>& p = camera.params;
  if (!(p[2] > 0 && p[3] > 0 && p[2] < image_size.x() &&
        p[3] < image_size.y())) {
    *error = label + ": the principal point (" + FormatFixed(p[2], 1) + ", " +
             FormatFixed(p[3], 1) + ") is outside the " + SizeText(image_size) +
             " " + what + " image: the camera_info of another camera?";
    return false;
  }
  return true;
}

// What the passes over the images know of one triplet.
struct Candidate {
  StampTriplet stamps;
  std::vector<std::optional<Eigen::Vector2d>> rgb_corners;
  std::vector<Eigen::Vector2d> thermal_corners;
  std::string rgb_description, thermal_description;
  double rgb_stamp_s = 0, thermal_stamp_s = 0;
  bool rgb_found = false, thermal_found = false, kept = false;
};

// Decodes the messages of `topic` whose index is a key of `wanted` (the
// candidate it belongs to) and calls visit(candidate, image) with each,
// converted; false with *error at the first failure (visit's included).
bool VisitImages(
    Bag& bag,
    const std::string& kind,
    const std::string& topic,
    const std::map<std::size_t, std::size_t>& wanted,
    double depth_unit_m,
    Eigen::Vector2i* size,
    const std::function<bool(std::size_t, cv::Mat&&, double, std::string*)>&
        visit,
    std::string* error) {
  if (wanted.empty()) return true;
  std::string visit_error;
  const bool read = bag.ReadImages(
      topic,
      [&](std::size_t index) { return wanted.count(index) > 0; },
      [&](BagImage&& message) {
        const auto it = wanted.find(message.index);
        if (it == wanted.end()) return true;
        const std::string label = Label(bag, topic, message.stamp_s);
        const double stamp_s = message.stamp_s;
        cv::Mat image;
        if (!ConvertImage(kind,
                          label,
                          depth_unit_m,
                          std::move(message),
                          &image,
                          &visit_error)) {
          return false;
        }
        const Eigen::Vector2i this_size(image.cols, image.rows);
        if (size->x() == 0) {
          *size = this_size;
        } else if (this_size != *size) {
          visit_error = label + ": the " + kind + " image is " +
                        SizeText(this_size) + ", the " + kind +
                        " images before it " + SizeText(*size);
          return false;
        }
        return visit(it->second, std::move(image), stamp_s, &visit_error);
      },
      error);
  if (!visit_error.empty()) {
    *error = visit_error;
    return false;
  }
  return read;
}

// Pairs the topics' stamps into *candidates, or false with *error when no
// triplet is within max_sync_dt_s.
bool PairStamps(Bag& bag,
                const ThermalBagOptions& options,
                std::vector<Candidate>* candidates,
                ThermalBagData* data,
                std::string* error,
                std::vector<double>* rgb_stamps_s = nullptr) {
  std::vector<double> rgb_s, depth_s, thermal_s;
  if (!bag.ImageStamps(options.rgb_topic, &rgb_s, error) ||
      !bag.ImageStamps(options.depth_topic, &depth_s, error) ||
      !bag.ImageStamps(options.thermal_topic, &thermal_s, error)) {
    return false;
  }
  const StampSyncResult sync =
      SyncTriplets(rgb_s, depth_s, thermal_s, options.max_sync_dt_s);
  const std::string counts =
      std::to_string(rgb_s.size()) + " RGB (" + options.rgb_topic + "), " +
      std::to_string(depth_s.size()) + " depth (" + options.depth_topic +
      "), " + std::to_string(thermal_s.size()) + " thermal (" +
      options.thermal_topic + ") messages";
  if (sync.triplets.empty()) {
    *error = bag.path() + ": " + counts +
             ": no RGB frame has both a depth and a thermal message within "
             "--max_sync_dt=" +
             FormatDouble(options.max_sync_dt_s) +
             " s; the nearest depth message is " +
             GapText(sync.nearest_depth_gap_s) +
             " from an RGB frame, the nearest thermal message " +
             GapText(sync.nearest_thermal_gap_s);
    return false;
  }
  double largest_gap_s = 0;
  for (const StampTriplet& t : sync.triplets) {
    largest_gap_s = std::max(
        {largest_gap_s, std::abs(t.depth_gap_s), std::abs(t.thermal_gap_s)});
    Candidate c;
    c.stamps = t;
    candidates->push_back(std::move(c));
  }
  data->num_triplets = sync.triplets.size();
  data->log.push_back(
      bag.path() + ": " + counts + "; " + std::to_string(data->num_triplets) +
      " triplets within --max_sync_dt=" + FormatDouble(options.max_sync_dt_s) +
      " s (largest gap " + FormatFixed(largest_gap_s * 1e3, 1) +
      " ms); not paired: " + std::to_string(sync.num_unused_rgb) + " RGB, " +
      std::to_string(sync.num_unused_depth) + " depth, " +
      std::to_string(sync.num_unused_thermal) + " thermal");
  if (rgb_stamps_s != nullptr) *rgb_stamps_s = std::move(rgb_s);
  return true;
}

// The cameras of the camera_info topics, read before the images.
bool ReadCameraInfos(Bag& bag,
                     const ThermalBagOptions& options,
                     ThermalBagData* data,
                     std::string* label_rgb,
                     std::string* label_thermal,
                     std::string* error) {
  if (!options.rgb_info_topic.empty()) {
    BagCameraInfo info;
    if (!FirstCameraInfo(bag, options.rgb_info_topic, &info, error))
      return false;
    *label_rgb = Label(bag, options.rgb_info_topic, info.stamp_s);
    if (!Calibrated(info.info)) {
      *error = *label_rgb +
               ": the camera_info has no calibration (its camera matrix is "
               "zero): give --rgb_intrinsics";
      return false;
    }
    CameraSpec camera;
    if (!CameraFromInfo(*label_rgb, info.info, &camera, error)) return false;
    data->rgb_camera = camera;
  }
  if (!options.thermal_info_topic.empty()) {
    BagCameraInfo info;
    if (!FirstCameraInfo(bag, options.thermal_info_topic, &info, error))
      return false;
    *label_thermal = Label(bag, options.thermal_info_topic, info.stamp_s);
    if (!Calibrated(info.info)) {
      data->thermal_info_note =
          *label_thermal +
          ": the camera_info has no calibration (its camera matrix is "
          "zero): no guess, Zhang's seed";
      return true;
    }
    CameraSpec camera;
    if (!CameraFromInfo(*label_thermal, info.info, &camera, error))
      return false;
    if (camera.type == CameraModelType::kPinhole) {
      camera.params.resize(NumParams(thermal_rgb::kThermalModel), 0.0);
      camera.type = thermal_rgb::kThermalModel;
    } else if (camera.type != thermal_rgb::kThermalModel) {
      *error = *label_thermal + ": the thermal camera_info is a " +
               CameraModelName(camera.type) +
               " camera; the thermal camera is calibrated as radtan5 "
               "(plumb_bob)";
      return false;
    }
    data->thermal_camera = camera;
  }
  return true;
}

// Passes 1 and 2 over the images: the board in the RGB image of every
// triplet, then in the thermal image of those where it was found.
bool DetectBoards(Bag& bag,
                  const ThermalBagOptions& options,
                  std::vector<Candidate>* candidates,
                  ThermalBagData* data,
                  std::string* error) {
  const int cols = options.board.board.cols;
  const int rows = options.board.board.rows;
  ChessboardOptions chessboard;
  chessboard.cols = cols;
  chessboard.rows = rows;
  ThermalDetectionOptions thermal_detection;
  thermal_detection.polarity = options.polarity;

  // 1. The RGB images of the triplets: the board.
  std::map<std::size_t, std::size_t> wanted;
  for (std::size_t k = 0; k < candidates->size(); ++k)
    wanted[(*candidates)[k].stamps.rgb] = k;
  if (!VisitImages(
          bag,
          "RGB",
          options.rgb_topic,
          wanted,
          options.depth_unit_m,
          &data->rgb_size,
          [&](std::size_t k, cv::Mat&& image, double stamp_s, std::string*) {
            Candidate& c = (*candidates)[k];
            c.rgb_stamp_s = stamp_s;
            const std::string label = Label(bag, options.rgb_topic, stamp_s);
            BoardDetection found =
                DetectBoard(image, options.board, chessboard, label);
            if (!found.found) {
              data->skipped.push_back(
                  label + ": no board in the RGB image: " + found.reason);
              return true;
            }
            c.rgb_found = true;
            c.rgb_corners = std::move(found.corners);
            c.rgb_description = found.description;
            return true;
          },
          error)) {
    return false;
  }

  // 2. The thermal images of the triplets whose RGB image shows the board.
  wanted.clear();
  for (std::size_t k = 0; k < candidates->size(); ++k) {
    if ((*candidates)[k].rgb_found) wanted[(*candidates)[k].stamps.thermal] = k;
  }
  if (!VisitImages(
          bag,
          "thermal",
          options.thermal_topic,
          wanted,
          options.depth_unit_m,
          &data->thermal_size,
          [&](std::size_t k, cv::Mat&& image, double stamp_s, std::string*) {
            Candidate& c = (*candidates)[k];
            c.thermal_stamp_s = stamp_s;
            const std::string label =
                Label(bag, options.thermal_topic, stamp_s);
            ThermalDetection found = DetectThermalChessboard(
                image, cols, rows, thermal_detection, label);
            if (!found.found) {
              data->skipped.push_back(
                  label + ": no board in the thermal image: " + found.reason);
              return true;
            }
            c.thermal_found = true;
            c.thermal_corners = std::move(found.corners);
            c.thermal_description = found.description;
            return true;
          },
          error)) {
    return false;
  }

  return true;
}

// ROS's rule over the triplets with both boards, by RGB stamp: kept when its
// view differs from every kept one.
void SelectViews(const Bag& bag,
                 const ThermalBagOptions& options,
                 std::vector<Candidate>* candidates,
                 ThermalBagData* data) {
  const int cols = options.board.board.cols;
  const int rows = options.board.board.rows;
  FrameSelectionOptions selection;
  selection.min_difference = options.min_difference;
  selection.max_speed_px = 0;  // the triplets are not a video's frames
  selection.max_blur_px = 0;
  FrameSelector selector(selection);
  int num_similar = 0;
  if (data->rgb_size.x() > 0) {
    const cv::Mat unread(data->rgb_size.y(), data->rgb_size.x(), CV_8UC1);
    for (std::size_t k = 0; k < candidates->size(); ++k) {
      Candidate& c = (*candidates)[k];
      if (!c.rgb_found || !c.thermal_found) continue;
      const std::string label = Label(bag, options.rgb_topic, c.rgb_stamp_s);
      const FrameSelector::Decision decision =
          selector.Offer(unread, cols, rows, c.rgb_corners);
      if (decision == FrameSelector::Decision::kKeep) {
        c.kept = true;
        data->log.push_back(label + ": kept: " + selector.last_reason());
      } else {
        num_similar += decision == FrameSelector::Decision::kSimilar;
        data->log.push_back(label + ": not kept: " + selector.last_reason());
        if (decision != FrameSelector::Decision::kSimilar)
          data->skipped.push_back(label + ": " + selector.last_reason());
      }
    }
  }
  if (num_similar > 0) {
    data->skipped.push_back(
        std::to_string(num_similar) +
        " triplet(s) whose board view is within " +
        FormatDouble(options.min_difference) +
        " of a kept one's (ROS's distance of position, size and skew)");
  }
}

// The last pass: the three images of the kept triplets into data->frames.
bool ReadKeptImages(Bag& bag,
                    const ThermalBagOptions& options,
                    const std::vector<Candidate>& candidates,
                    ThermalBagData* data,
                    std::string* error) {
  std::map<std::size_t, std::size_t> kept_index;  // candidate -> frame
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (!candidates[k].kept) continue;
    kept_index[k] = data->frames.size();
    ThermalBagFrame frame;
    const Candidate& c = candidates[k];
    frame.rgb_stamp_s = c.rgb_stamp_s;
    frame.thermal_stamp_s = c.thermal_stamp_s;
    frame.rgb_label = Label(bag, options.rgb_topic, c.rgb_stamp_s);
    frame.thermal_label = Label(bag, options.thermal_topic, c.thermal_stamp_s);
    for (const auto& corner : c.rgb_corners) frame.rgb_px.push_back(*corner);
    frame.thermal_px = c.thermal_corners;
    frame.rgb_description = c.rgb_description;
    frame.thermal_description = c.thermal_description;
    data->frames.push_back(std::move(frame));
  }
  struct Pass {
    const char* kind;
    const std::string* topic;
    std::size_t StampTriplet::*index;
    cv::Mat ThermalBagFrame::*image;
    Eigen::Vector2i* size;
  };
  Eigen::Vector2i depth_size = Eigen::Vector2i::Zero();
  std::map<std::size_t, std::size_t> wanted;
  for (const Pass& pass : {Pass{"RGB",
                                &options.rgb_topic,
                                &StampTriplet::rgb,
                                &ThermalBagFrame::rgb,
                                &data->rgb_size},
                           Pass{"thermal",
                                &options.thermal_topic,
                                &StampTriplet::thermal,
                                &ThermalBagFrame::thermal,
                                &data->thermal_size},
                           Pass{"depth",
                                &options.depth_topic,
                                &StampTriplet::depth,
                                &ThermalBagFrame::depth,
                                &depth_size}}) {
    wanted.clear();
    for (const auto& [k, f] : kept_index)
      wanted[candidates[k].stamps.*pass.index] = f;
    const bool is_depth = pass.size == &depth_size;
    if (!VisitImages(
            bag,
            pass.kind,
            *pass.topic,
            wanted,
            options.depth_unit_m,
            pass.size,
            [&](std::size_t f,
                cv::Mat&& image,
                double stamp_s,
                std::string* visit_error) {
              ThermalBagFrame& frame = data->frames[f];
              if (is_depth) {
                frame.depth_stamp_s = stamp_s;
                frame.depth_label = Label(bag, *pass.topic, stamp_s);
                if (image.size() != frame.rgb.size()) {
                  *visit_error =
                      frame.depth_label + ": the depth image is " +
                      SizeText({image.cols, image.rows}) + ", its RGB image " +
                      frame.rgb_label + " is " +
                      SizeText({frame.rgb.cols, frame.rgb.rows}) +
                      ": the depth must be aligned to the colour image";
                  return false;
                }
              }
              frame.*pass.image = std::move(image);
              return true;
            },
            error)) {
      return false;
    }
  }
  for (std::size_t f = 0; f < data->frames.size(); ++f) {
    ThermalBagFrame& frame = data->frames[f];
    frame.name = "frame " + std::to_string(f) + " (" + options.rgb_topic +
                 " at " + StampText(frame.rgb_stamp_s) + " s)";
  }

  return true;
}

}  // namespace

bool ReadThermalBag(Bag& bag,
                    const ThermalBagOptions& options,
                    ThermalBagData* data,
                    std::string* error) {
  *data = ThermalBagData();
  std::vector<Candidate> candidates;
  if (!PairStamps(bag, options, &candidates, data, error)) return false;
  std::string rgb_info_label, thermal_info_label;
  if (!ReadCameraInfos(
          bag, options, data, &rgb_info_label, &thermal_info_label, error) ||
      !DetectBoards(bag, options, &candidates, data, error)) {
    return false;
  }
  SelectViews(bag, options, &candidates, data);
  if (!ReadKeptImages(bag, options, candidates, data, error)) return false;
  if (data->rgb_camera && data->rgb_size.x() > 0 &&
      !CheckCameraAgainstImages(
          rgb_info_label, "RGB", *data->rgb_camera, data->rgb_size, error)) {
    return false;
  }
  if (data->thermal_camera && data->thermal_size.x() > 0 &&
      !CheckCameraAgainstImages(thermal_info_label,
                                "thermal",
                                *data->thermal_camera,
                                data->thermal_size,
                                error)) {
    return false;
  }
  if (data->rgb_camera && data->rgb_camera->image_size.x() == 0)
    data->rgb_camera->image_size = data->rgb_size;
  return true;
}

bool ThermalBagTriplets::Open(Bag* bag,
                              const ThermalBagOptions& options,
                              std::vector<std::string>* log,
                              std::string* error) {
  bag_ = bag;
  options_ = options;
  triplets_.clear();
  std::vector<Candidate> candidates;
  ThermalBagData data;
  const bool ok =
      PairStamps(*bag, options, &candidates, &data, error, &rgb_stamps_s_);
  log->insert(log->end(), data.log.begin(), data.log.end());
  if (!ok) return false;
  for (const Candidate& c : candidates) triplets_.push_back(c.stamps);
  return true;
}

double ThermalBagTriplets::rgb_stamp_s(std::size_t k) const {
  return rgb_stamps_s_[triplets_[k].rgb];
}

bool ThermalBagTriplets::Read(std::size_t k,
                              ThermalBagFrame* frame,
                              std::string* error) {
  const StampTriplet& t = triplets_[k];
  ThermalBagFrame read;
  struct Pass {
    const char* kind;
    const std::string* topic;
    std::size_t index;
    Eigen::Vector2i* size;
    cv::Mat ThermalBagFrame::*image;
    double ThermalBagFrame::*stamp_s;
    std::string ThermalBagFrame::*label;
  };
  const Pass passes[] = {{"RGB",
                          &options_.rgb_topic,
                          t.rgb,
                          &rgb_size_,
                          &ThermalBagFrame::rgb,
                          &ThermalBagFrame::rgb_stamp_s,
                          &ThermalBagFrame::rgb_label},
                         {"depth",
                          &options_.depth_topic,
                          t.depth,
                          &depth_size_,
                          &ThermalBagFrame::depth,
                          &ThermalBagFrame::depth_stamp_s,
                          &ThermalBagFrame::depth_label},
                         {"thermal",
                          &options_.thermal_topic,
                          t.thermal,
                          &thermal_size_,
                          &ThermalBagFrame::thermal,
                          &ThermalBagFrame::thermal_stamp_s,
                          &ThermalBagFrame::thermal_label}};
  for (const Pass& pass : passes) {
    bool found = false;
    // visit returns false once the one message is had, without an error:
    // VisitImages then stops reading the topic and succeeds.
    if (!VisitImages(
            *bag_,
            pass.kind,
            *pass.topic,
            {{pass.index, 0}},
            options_.depth_unit_m,
            pass.size,
            [&](std::size_t, cv::Mat&& image, double stamp_s, std::string*) {
              read.*pass.image = std::move(image);
              read.*pass.stamp_s = stamp_s;
              read.*pass.label = Label(*bag_, *pass.topic, stamp_s);
              found = true;
              return false;
            },
            error)) {
      return false;
    }
    if (!found) {
      *error = bag_->path() + ": " + *pass.topic + ": message " +
               std::to_string(pass.index) + " was not read";
      return false;
    }
  }
  if (read.depth.size() != read.rgb.size()) {
    *error = read.depth_label + ": the depth image is " +
             SizeText({read.depth.cols, read.depth.rows}) + ", its RGB image " +
             read.rgb_label + " is " +
             SizeText({read.rgb.cols, read.rgb.rows}) +
             ": the depth must be aligned to the colour image";
    return false;
  }
  read.name = "frame " + std::to_string(k) + " (" + options_.rgb_topic +
              " at " + StampText(read.rgb_stamp_s) + " s)";
  *frame = std::move(read);
  return true;
}

int CheckThermalBagFlags(bool frames_given) {
  const bool bag = !FLAGS_bag.empty();
  if (bag && frames_given) {
    return Fail(kExitUsageError,
                "give the frames with --bag or with --frames / --frames_list, "
                "not both");
  }
  if (!bag) {
    for (const char* name : {"rgb_topic",
                             "depth_topic",
                             "thermal_topic",
                             "rgb_info_topic",
                             "thermal_info_topic",
                             "max_sync_dt"}) {
      if (!gflags::GetCommandLineFlagInfoOrDie(name).is_default) {
        return Fail(kExitUsageError, std::string("--") + name + " needs --bag");
      }
    }
    return kExitSuccess;
  }
  for (const auto& [name, value] : {std::pair<const char*, const std::string*>{
                                        "rgb_topic", &FLAGS_rgb_topic},
                                    {"depth_topic", &FLAGS_depth_topic},
                                    {"thermal_topic", &FLAGS_thermal_topic}}) {
    if (value->empty()) {
      return Fail(kExitUsageError,
                  std::string("--bag needs --") + name +
                      " (the bag's topics are listed when one is not in it)");
    }
  }
  if (!(FLAGS_max_sync_dt >= 0.0 && std::isfinite(FLAGS_max_sync_dt))) {
    return Fail(kExitUsageError, "--max_sync_dt must be >= 0 (seconds)");
  }
  return kExitSuccess;
}

int LoadThermalBag(const BoardSpec& board,
                   ThermalPolarity polarity,
                   double depth_scale_m,
                   ThermalBagData* data) {
  std::string error;
  std::unique_ptr<Bag> bag = OpenBag(FLAGS_bag, &error);
  if (!bag) {
    return Fail(BagSupportBuiltIn() ? kExitDataError : kExitUsageError,
                "--bag: " + error);
  }
  ThermalBagOptions options;
  options.rgb_topic = FLAGS_rgb_topic;
  options.depth_topic = FLAGS_depth_topic;
  options.thermal_topic = FLAGS_thermal_topic;
  // A camera file given on the command line wins over the bag's camera_info.
  const bool rgb_file = !gflags::GetCommandLineFlagInfoOrDie("rgb_intrinsics")
                             .current_value.empty();
  const bool thermal_file =
      !gflags::GetCommandLineFlagInfoOrDie("thermal_intrinsics")
           .current_value.empty();
  if (!rgb_file) options.rgb_info_topic = FLAGS_rgb_info_topic;
  if (!thermal_file) options.thermal_info_topic = FLAGS_thermal_info_topic;
  options.max_sync_dt_s = FLAGS_max_sync_dt;
  options.depth_unit_m = depth_scale_m;
  options.board = board;
  options.polarity = polarity;
  const bool ok = ReadThermalBag(*bag, options, data, &error);
  for (const std::string& line : data->log) std::cerr << line << "\n";
  if (!ok) return Fail(kExitDataError, error);
  if (data->frames.empty()) {
    for (const std::string& s : data->skipped)
      std::cerr << "skipped " << s << "\n";
    return Fail(kExitDataError,
                FLAGS_bag + ": no usable frame: of the " +
                    std::to_string(data->num_triplets) +
                    " triplets none shows the board in both the RGB and the "
                    "thermal image (see above)");
  }
  if (rgb_file && !FLAGS_rgb_info_topic.empty()) {
    std::cerr << "--rgb_intrinsics given: --rgb_info_topic not read\n";
  }
  if (thermal_file && !FLAGS_thermal_info_topic.empty()) {
    std::cerr << "--thermal_intrinsics given: --thermal_info_topic not read\n";
  }
  if (!data->thermal_info_note.empty())
    std::cerr << data->thermal_info_note << "\n";
  return kExitSuccess;
}

void AddThermalBagInputs(
    const ThermalBagData& data,
    std::vector<std::pair<std::string, std::string>>* inputs) {
  for (auto& [name, value] : *inputs) {
    if (name == "rgb_intrinsics" && data.rgb_camera) {
      value = FLAGS_rgb_info_topic + " (camera_info of " + FLAGS_bag + ", " +
              CameraModelName(data.rgb_camera->type) + ")";
    }
    if (name == "thermal_intrinsics" && data.thermal_camera) {
      value = FLAGS_thermal_info_topic + " (camera_info of " + FLAGS_bag + ")";
    }
  }
  inputs->push_back({"bag", FLAGS_bag});
  inputs->push_back({"topics",
                     FLAGS_rgb_topic + ", " + FLAGS_depth_topic + ", " +
                         FLAGS_thermal_topic});
  inputs->push_back(
      {"triplets",
       std::to_string(data.num_triplets) +
           " within --max_sync_dt=" + FormatDouble(FLAGS_max_sync_dt) + " s, " +
           std::to_string(data.frames.size()) + " kept"});
}

}  // namespace calib
