#include "apps/camera_archive.h"

#include "apps/app_util.h"
#include "core/io/image_file.h"
#include "core/io/text_parsing.h"
#include "core/report/number_format.h"

#include <opencv2/imgcodecs.hpp>
#include <stdlib.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>

namespace calib {
namespace {

namespace fs = std::filesystem;

// The names of the distortion coefficients of a ROS distortion model.
std::vector<std::string> DistortionNames(const std::string& model) {
  if (model == "equidistant") return {"k1", "k2", "k3", "k4"};
  std::vector<std::string> names = {"k1", "k2", "p1", "p2", "k3"};
  if (model == "rational_polynomial") {
    for (const char* k : {"k4", "k5", "k6"}) names.push_back(k);
  }
  return names;
}

bool IsPngFile(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

}  // namespace

ArchiveImageFolder::~ArchiveImageFolder() {
  if (folder_.empty()) return;
  std::error_code ec;
  fs::remove_all(folder_, ec);
}

bool ArchiveImageFolder::Open(const std::string& path, std::string* error) {
  RosArchive archive;
  if (!ReadRosArchive(path, &archive, error)) return false;
  std::error_code ec;
  fs::path temp = fs::temp_directory_path(ec);
  if (ec) temp = "/tmp";
  std::string pattern = (temp / "calib_camera-tarfile.XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    *error = "'" + path + "': no temporary folder for its images: " + pattern +
             ": " + std::strerror(errno);
    return false;
  }
  folder_ = pattern;
  path_ = path;
  std::string why;
  if (!WriteTarMembers(archive.left_images, folder_, &paths_, &why)) {
    *error = "'" + path + "': cannot extract its images: " + InArchive(why);
    return false;
  }
  archive.left_images.clear();  // on disk now; the bytes are not needed
  archive_ = std::move(archive);
  return true;
}

std::string ArchiveImageFolder::InArchive(const std::string& message) const {
  if (folder_.empty()) return message;
  const std::string prefix = folder_ + "/";
  std::string out = message;
  for (size_t at = out.find(prefix); at != std::string::npos;
       at = out.find(prefix, at)) {
    out.replace(at, prefix.size(), path_ + ": ");
    at += path_.size() + 2;
  }
  return out;
}

int CheckTarfileOut(const std::string& path, bool ros_model, bool verify) {
  if (path.empty()) return kExitSuccess;
  if (verify) {
    return Fail(kExitUsageError,
                "--tarfile_out writes a calibration; --verify solves none");
  }
  if (!ros_model) {
    return Fail(kExitUsageError,
                "--tarfile_out: ROS camera_info has no distortion_model for "
                "this --model; the archive's ost.yaml would be unusable in "
                "ROS");
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    return Fail(kExitUsageError,
                "--tarfile_out: '" + path + "' is a folder, not a file");
  }
  const fs::path parent = fs::path(path).parent_path();
  return CheckOutDirWritable("--tarfile_out",
                             parent.empty() ? "." : parent.string());
}

std::string CompareWithArchive(const RosArchive& archive,
                               const CameraInfo& ours,
                               Report* report) {
  const bool from_yaml = archive.ost_yaml.has_value();
  if (!from_yaml && !archive.ost_txt) return "";
  const CameraInfo& ros = from_yaml ? *archive.ost_yaml : *archive.ost_txt;
  const std::string file = from_yaml ? "ost.yaml" : "ost.txt";
  std::vector<std::pair<std::string, std::pair<double, double>>> rows = {
      {"fx", {ros.camera_matrix(0, 0), ours.camera_matrix(0, 0)}},
      {"fy", {ros.camera_matrix(1, 1), ours.camera_matrix(1, 1)}},
      {"cx", {ros.camera_matrix(0, 2), ours.camera_matrix(0, 2)}},
      {"cy", {ros.camera_matrix(1, 2), ours.camera_matrix(1, 2)}}};
  const bool same_model =
      ros.distortion_model == ours.distortion_model &&
      ros.distortion_coefficients.size() == ours.distortion_coefficients.size();
  if (same_model) {
    const std::vector<std::string> names =
        DistortionNames(ros.distortion_model);
    for (size_t i = 0; i < ros.distortion_coefficients.size(); ++i) {
      rows.push_back(
          {i < names.size() ? names[i] : "d" + std::to_string(i),
           {ros.distortion_coefficients[i], ours.distortion_coefficients[i]}});
    }
  } else {
    report->warnings.push_back("the archive's " + file + " is a " +
                               ros.distortion_model + " camera, calib's a " +
                               ours.distortion_model +
                               " one: only fx, fy, cx, cy are compared");
  }
  if (ros.image_width != ours.image_width ||
      ros.image_height != ours.image_height) {
    report->warnings.push_back(
        "the archive's " + file + " is for " + std::to_string(ros.image_width) +
        "x" + std::to_string(ros.image_height) + " images, its images are " +
        std::to_string(ours.image_width) + "x" +
        std::to_string(ours.image_height));
  }
  ReportTable table;
  table.name = "ros_archive";
  table.caption = "ROS camera_calibration's calibration in the archive (" +
                  file + ") next to calib's (px for fx fy cx cy)";
  table.label_column = "parameter";
  table.columns = {"ros", "calib", "calib_minus_ros"};
  std::string text = "\nROS camera_calibration's calibration in the archive (" +
                     file + ") next to calib's:\n" +
                     "  parameter          ROS        calib  calib - ROS\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string& name = rows[i].first;
    const auto [ros_value, our_value] = rows[i].second;
    const int decimals = i < 4 ? 3 : 6;  // px, then unitless coefficients
    table.labels.push_back(name);
    table.values.push_back({ros_value, our_value, our_value - ros_value});
    table.flagged.push_back(false);
    char line[160];
    std::snprintf(line,
                  sizeof(line),
                  "  %-9s %12s %12s %12s\n",
                  name.c_str(),
                  FormatFixed(ros_value, decimals).c_str(),
                  FormatFixed(our_value, decimals).c_str(),
                  FormatFixed(our_value - ros_value, decimals).c_str());
    text += line;
  }
  report->tables.push_back(std::move(table));
  return text;
}

bool ViewImagePng(const std::string& name,
                  const std::string& path,
                  const cv::Mat& image,
                  std::string* png,
                  std::string* error) {
  if (image.empty() && !path.empty() && IsPngFile(path)) {
    // The file itself: no decode and encode again, the same pixels.
    return ReadTextFile(path, png, error);
  }
  cv::Mat pixels = image;
  if (pixels.empty() && !path.empty()) {
    std::string what;
    if (!ReadImageFile(path, cv::IMREAD_UNCHANGED, &pixels, &what)) {
      *error = path + ": " + what;
      return false;
    }
  }
  if (pixels.empty()) {
    *error = "the image of view " + name + " is not at hand";
    return false;
  }
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", pixels, bytes)) {
    *error = name + ": OpenCV cannot encode the image as PNG";
    return false;
  }
  png->assign(bytes.begin(), bytes.end());
  return true;
}

bool AddTarfileOut(const std::string& path,
                   const std::vector<std::string>& png_images,
                   const CameraInfo& info,
                   AtomicFileSet* files,
                   std::string* error) {
  std::string archive;
  if (!MakeRosArchive(png_images,
                      info,
                      static_cast<int64_t>(std::time(nullptr)),
                      &archive,
                      error)) {
    return false;
  }
  files->Add(path, std::move(archive));
  return true;
}

}  // namespace calib
