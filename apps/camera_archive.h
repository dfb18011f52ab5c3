#pragma once

// calib_camera's --tarfile and --tarfile_out: ROS camera_calibration's archive
// (calibrationdata.tar.gz, core/io/ros_archive.h) as an input source and as
// an output (docs/calib_camera.md).

#include "core/io/atomic_file.h"
#include "core/io/camera_yaml.h"
#include "core/io/ros_archive.h"
#include "core/report/report.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace calib {

// --tarfile's images: the archive read, and its left images written into a
// fresh temporary folder (mkdtemp under $TMPDIR or /tmp) under their member
// names (left-0000.png, ...), so that calib_camera reads them as it reads
// --images: the same frames, the same names, the same result. The folder and
// everything in it is removed by the destructor (a process killed by a signal
// leaves it in the temporary folder).
class ArchiveImageFolder {
 public:
  ArchiveImageFolder() = default;
  ~ArchiveImageFolder();
  ArchiveImageFolder(const ArchiveImageFolder&) = delete;
  ArchiveImageFolder& operator=(const ArchiveImageFolder&) = delete;

  // Reads the archive `path` (ReadRosArchive) and extracts its left images.
  // False with *error naming `path` (or the temporary folder) on failure.
  bool Open(const std::string& path, std::string* error);
  // The extracted images, in archive order.
  const std::vector<std::string>& image_paths() const { return paths_; }
  // The archive's ost.yaml / ost.txt and warnings (left_images emptied).
  const RosArchive& archive() const { return archive_; }
  // `message` with each extracted image's path, which is gone once the run
  // ends, named as the member of the archive: "/tmp/calib_camera-tarfile.x/
  // left-0003.png: ..." -> "calibrationdata.tar.gz: left-0003.png: ...".
  std::string InArchive(const std::string& message) const;

 private:
  std::string path_;  // the archive
  std::string folder_;
  std::vector<std::string> paths_;
  RosArchive archive_;
};

// The usage checks of --tarfile_out before any work: kExitSuccess when `path`
// is empty or can be written (not a folder, its folder can take files
// (CheckOutDirWritable), the camera model has a ROS distortion_model, not
// with --verify), else the usage error, printed.
int CheckTarfileOut(const std::string& path, bool ros_model, bool verify);

// The calibration ROS saved in the archive (its ost.yaml, else its ost.txt)
// next to `ours`: fx fy cx cy and the distortion coefficients (when the
// models agree), ROS's, calib's and the difference, as text lines for stdout
// (returned; "" when the archive holds neither file) and as the table
// "ros_archive" of `report`; a warning in `report` when the image sizes or
// the distortion models differ.
std::string CompareWithArchive(const RosArchive& archive,
                               const CameraInfo& ours,
                               Report* report);

// A view's image as a PNG file's bytes for --tarfile_out: the file at `path`
// itself when it is a PNG, else the image (`image` when given, else read
// from `path`) encoded as PNG. False with *error naming the image.
bool ViewImagePng(const std::string& name,
                  const std::string& path,
                  const cv::Mat& image,
                  std::string* png,
                  std::string* error);

// --tarfile_out: the archive of `png_images` and `info` in ROS's layout
// (MakeRosArchive, mtime now) added to `files` as `path`. False with *error.
bool AddTarfileOut(const std::string& path,
                   const std::vector<std::string>& png_images,
                   const CameraInfo& info,
                   AtomicFileSet* files,
                   std::string* error);

}  // namespace calib
