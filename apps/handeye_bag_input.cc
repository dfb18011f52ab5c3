#include "apps/handeye_bag_input.h"

#include "apps/app_util.h"
#include "core/geometry/transform_buffer.h"
#include "core/report/number_format.h"

#include <opencv2/imgproc.hpp>

#include <iostream>
#include <map>
#include <set>
#include <utility>

namespace calib {
namespace {

std::string SizeText(const Eigen::Vector2i& size) {
  return std::to_string(size.x()) + "x" + std::to_string(size.y());
}

// The camera of request's --intrinsics, or of the first message on
// --camera_info_topic.
int ReadBagCamera(Bag* bag,
                  const BagStationsRequest& request,
                  CameraSpec* camera) {
  std::string error;
  if (!request.intrinsics_path.empty()) {
    if (!ReadCameraFile(
            "--intrinsics", request.intrinsics_path, camera, &error))
      return FailOnFile(request.intrinsics_path, error);
    return kExitSuccess;
  }
  std::vector<BagCameraInfo> infos;
  if (!bag->ReadCameraInfos(request.camera_info_topic, &infos, &error))
    return Fail(kExitDataError, error);
  const std::string where = request.bag_path + ": " + request.camera_info_topic;
  if (infos.empty())
    return Fail(kExitDataError,
                where + " has no messages (give --intrinsics instead)");
  const CameraInfo& info = infos.front().info;
  const std::optional<CameraModelType> model =
      CameraModelTypeFromRosName(info.distortion_model);
  std::optional<std::vector<double>> params;
  if (model)
    params = ParamsFromOpenCV(
        *model, info.camera_matrix, info.distortion_coefficients);
  if (!params || info.image_width <= 0 || info.image_height <= 0)
    return Fail(kExitDataError,
                where + " at " + StampText(infos.front().stamp_s) +
                    ": the camera matrix, distortion (model '" +
                    info.distortion_model + "') or image size " +
                    std::to_string(info.image_width) + "x" +
                    std::to_string(info.image_height) + " cannot be used");
  camera->type = *model;
  camera->params = *params;
  camera->image_size = Eigen::Vector2i(info.image_width, info.image_height);
  return kExitSuccess;
}

// Every transform of the bag's /tf and /tf_static in a TransformBuffer.
int ReadBagTransforms(Bag* bag,
                      const BagStationsRequest& request,
                      TransformBuffer* tf) {
  std::vector<BagTransform> transforms;
  std::string error;
  if (!bag->ReadTransforms(&transforms, &error))
    return Fail(kExitDataError, error);
  for (const BagTransform& t : transforms) {
    if (!tf->Add(t.parent_frame,
                 t.child_frame,
                 t.stamp_s,
                 t.parent_from_child,
                 t.is_static,
                 &error))
      return Fail(kExitDataError,
                  request.bag_path + ": " +
                      (t.is_static ? "/tf_static" : "/tf") + ": " + error);
  }
  return kExitSuccess;
}

// The message when no image is still: how many images, how many moved, how
// many are outside the tf data.
std::string NoStillStationMessage(const BagStationsRequest& request,
                                  const handeye::StillStations& still,
                                  size_t num_images) {
  std::string text =
      request.bag_path + ": no still station among the " +
      std::to_string(num_images) + " images on " + request.image_topic + ": " +
      std::to_string(still.num_moving) + " were taken while '" +
      request.gripper_frame + "' moved in '" + request.base_frame + "' by " +
      FormatSignificant(request.still.tolerance_m, 6) + " m or " +
      FormatSignificant(request.still.tolerance_deg, 6) +
      " deg or more within the --still_window_s of " +
      FormatSignificant(request.still.window_s, 6) + " s";
  if (still.num_no_tf > 0) {
    for (size_t k = 0; k < still.no_tf_reason.size(); ++k) {
      if (still.no_tf_reason[k].empty()) continue;
      text += "; " + std::to_string(still.num_no_tf) +
              " are outside the tf data (first: " + still.no_tf_reason[k] + ")";
      break;
    }
  }
  return text +
         " (check --still_tolerance_m, --still_tolerance_deg, "
         "--still_window_s)";
}

// The lines of stderr that list the stations by stamp.
void PrintStations(const BagStationsRequest& request,
                   const std::vector<double>& stamps_s,
                   const handeye::StillStations& still) {
  std::cerr << AppName() << ": " << still.stops.size()
            << " stations (still images) of " << stamps_s.size()
            << " images on " << request.image_topic << " (" << still.num_moving
            << " moving, " << still.num_no_tf << " outside the tf data):\n";
  for (size_t i = 0; i < still.stops.size(); ++i) {
    const auto& stop = still.stops[i];
    std::cerr << "  station " << i + 1 << ": image " << stop.station << " at "
              << StampText(stamps_s[stop.station]) << " (still from "
              << StampText(stamps_s[stop.images.front()]) << " to "
              << StampText(stamps_s[stop.images.back()]) << ", "
              << stop.images.size() << " images)\n";
  }
}

// An image of the bag as 8-bit gray for board detection.
bool BagImageToGray(const cv::Mat& image, cv::Mat* gray, std::string* problem) {
  switch (image.type()) {
    case CV_8UC1:
      *gray = image;
      return true;
    case CV_8UC3:
      cv::cvtColor(image, *gray, cv::COLOR_BGR2GRAY);
      return true;
    case CV_16UC1:
      image.convertTo(*gray, CV_8U, 1.0 / 256.0);
      return true;
    default:
      *problem = "not a board image (a depth or float image)";
      return false;
  }
}

// The station images of the bag, decoded, by their index on the topic.
int ReadStationImages(Bag* bag,
                      const BagStationsRequest& request,
                      const std::vector<int>& stations,
                      std::map<int, cv::Mat>* images) {
  const std::set<int> wanted(stations.begin(), stations.end());
  std::string error;
  const bool ok = bag->ReadImages(
      request.image_topic,
      [&](std::size_t index) { return wanted.count(static_cast<int>(index)); },
      [&](BagImage&& image) {
        (*images)[static_cast<int>(image.index)] = std::move(image.image);
        return images->size() < wanted.size();
      },
      &error);
  if (!ok) return Fail(kExitDataError, error);
  return kExitSuccess;
}

// The exit status of ImageStationsFromSource's result, its failure printed.
int StationsStatus(const BagStationsRequest& request,
                   const handeye::ImageStations& stations,
                   const handeye::ImageStationsOptions& options,
                   const CameraSpec& camera) {
  using handeye::ImageStationsFailure;
  const std::string camera_source =
      request.intrinsics_path.empty()
          ? "the camera_info on " + request.camera_info_topic
          : "--intrinsics";
  switch (stations.failure) {
    case ImageStationsFailure::kNone:
      return kExitSuccess;
    case ImageStationsFailure::kImageSizeMismatch:
      return Fail(kExitDataError,
                  stations.failed_image + ": image is " +
                      SizeText(stations.failed_image_size) + " but " +
                      camera_source + " is for " + SizeText(camera.image_size));
    case ImageStationsFailure::kBoardNotInFirstImages:
      return Fail(kExitDataError,
                  request.bag_path + ": the board --board=" +
                      request.board_text + " was found in none of the first " +
                      std::to_string(options.max_leading_misses) + " of " +
                      std::to_string(stations.num_images) +
                      " stations (first: " + stations.skipped[0] +
                      "); check --board (inner corners COLSxROWS)");
    case ImageStationsFailure::kUnreadableImage:
    case ImageStationsFailure::kTooFewStations:
      break;
  }
  return Fail(kExitDataError, request.bag_path + ": " + stations.message);
}

}  // namespace

int ReadBagStationsFrom(Bag* bag,
                        const BagStationsRequest& request,
                        ImageStations* out) {
  if (const int status = ReadBagCamera(bag, request, &out->camera))
    return status;
  std::vector<double> stamps_s;
  std::string error;
  if (!bag->ImageStamps(request.image_topic, &stamps_s, &error))
    return Fail(kExitDataError, error);
  if (stamps_s.empty())
    return Fail(
        kExitDataError,
        request.bag_path + ": " + request.image_topic + " has no images");
  TransformBuffer tf(request.max_tf_gap_s);
  if (const int status = ReadBagTransforms(bag, request, &tf)) return status;
  handeye::StillStations& still = out->still;
  if (!handeye::FindStillStations(tf,
                                  request.base_frame,
                                  request.gripper_frame,
                                  stamps_s,
                                  request.still,
                                  &still,
                                  &error))
    return Fail(kExitDataError,
                request.bag_path + ": cannot look up '" + request.base_frame +
                    "' from '" + request.gripper_frame + "' at " +
                    StampText(stamps_s.front()) + " (the first image on " +
                    request.image_topic + "): " + error +
                    " (check --base_frame and --gripper_frame)");
  if (still.stations.empty())
    return Fail(kExitDataError,
                NoStillStationMessage(request, still, stamps_s.size()));
  PrintStations(request, stamps_s, still);

  std::map<int, cv::Mat> images;
  if (const int status =
          ReadStationImages(bag, request, still.stations, &images))
    return status;
  std::vector<std::string> names, sources;
  StationPoses robot;
  robot.path = request.bag_path;
  for (size_t i = 0; i < still.stations.size(); ++i) {
    const int k = still.stations[i];
    names.push_back("image " + std::to_string(k) + " at " +
                    StampText(stamps_s[k]));
    sources.push_back(request.bag_path + ": " + request.image_topic + " " +
                      names.back());
    robot.base_from_gripper.push_back(still.base_from_gripper[i]);
    robot.line_numbers.push_back(0);
  }
  const auto read = [&](int i, cv::Mat* gray, std::string* problem) {
    const auto it = images.find(still.stations[i]);
    if (it == images.end()) {
      *problem = "not in the bag";
      return false;
    }
    return BagImageToGray(it->second, gray, problem);
  };
  const handeye::ImageStationsOptions options;
  out->stations = handeye::ImageStationsFromSource(
      names, sources, read, request.board, out->camera, robot, options);
  if (const int status =
          StationsStatus(request, out->stations, options, out->camera))
    return status;
  // The stamps of the stations that show the board (labels are the names).
  for (const std::string& label : out->stations.poses.labels) {
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == label)
        out->stamps_s.push_back(stamps_s[still.stations[i]]);
  }
  for (std::string& label : out->stations.poses.labels)
    label = request.image_topic + " " + label;
  return kExitSuccess;
}

int ReadBagStations(const BagStationsRequest& request, ImageStations* out) {
  std::string error;
  const std::unique_ptr<Bag> bag = OpenBag(request.bag_path, &error);
  if (!bag) return Fail(kExitDataError, error);
  return ReadBagStationsFrom(bag.get(), request, out);
}

void AddBagStationsReport(const ImageStations& stations, Report* report) {
  const handeye::StillStations& still = stations.still;
  std::string stamps;
  for (const double t : stations.stamps_s)
    stamps += (stamps.empty() ? "" : ", ") + StampText(t);
  report->notes.push_back(
      "--bag: " + std::to_string(still.stops.size()) +
      " stops of the arm (still images, one station each) among " +
      std::to_string(still.motion.size()) + " images (" +
      std::to_string(still.num_moving) + " moving, " +
      std::to_string(still.num_no_tf) +
      " outside the tf data); the stations used, by stamp: " + stamps + ".");
}

}  // namespace calib
