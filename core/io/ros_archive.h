#pragma once

#include "core/io/camera_yaml.h"
#include "core/io/tar_archive.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace calib {

// ROS camera_calibration's archive (calibrationdata.tar.gz, docs/formats.md):
// a gzip'd tar of the kept views left-0000.png, left-0001.png, ... (a stereo
// archive also has right-NNNN.png), ost.yaml (ROS camera_info YAML) and ost.txt
// (ROS's INI layout of the same calibration). Members have no folder prefix,
// mode 0644, owner "calibrator".

// ---- ost.txt: ROS's INI camera layout ----------------------------------------

// The INI text of `info` as ROS camera_calibration writes it (lrost), line for
// line:
//   # oST version 5.0 parameters
//   (two empty lines)
//   [image]
//   (empty)
//   width
//   640
//   (empty)
//   height
//   480
//   (empty)
//   [<camera_name>]
//   (empty)
//   camera matrix
//   three lines of 3 numbers
//   (empty)
//   distortion
//   one line of the coefficients
//   (empty)
//   rectification
//   three lines of 3 numbers
//   (empty)
//   projection
//   three lines of 4 numbers
//   (empty)
// Numbers are printf's "%8f" (6 decimals), as ROS writes them; so the INI
// text keeps the calibration only to 1e-6 px (ost.yaml keeps every digit).
// The INI layout has no distortion model: a reader takes it from the count
// (CameraInfoFromRosIni).
std::string CameraInfoToRosIni(const CameraInfo& info);

// Reads ROS's INI camera layout: '#' comments, sections "[image]" (keys
// width, height) and "[<camera name>]" (keys "camera matrix", "distortion",
// "rectification", "projection"); each key on its own line, its value the
// numbers on the lines after it, up to the next key or section. Required:
// width and height (positive integers), camera matrix (9 numbers),
// distortion (4: equidistant, 5: plumb_bob, 8: rational_polynomial), the
// others optional (identity R, [K | 0] for P; else 9 and 12 numbers). A
// second camera section (a stereo ost.txt) is ignored: the first camera is
// read. False with *error = "<path>:<line>: <what>" (a line when known) on
// any problem; *info only written on success. Never throws.
bool CameraInfoFromRosIni(const std::string& text,
                          const std::string& path,
                          CameraInfo* info,
                          std::string* error);

// ---- the archive ------------------------------------------------------------

struct RosArchive {
  // The left images, in archive order (ROS's do_tarfile_calibration reads the
  // members whose name starts with "left" and ends in ".png" or ".pgm").
  std::vector<TarMember> left_images;
  // The calibration ROS saved beside them, when present and readable.
  std::optional<CameraInfo> ost_yaml;
  std::optional<CameraInfo> ost_txt;
  // What was wrong with an ost.yaml or ost.txt that is there but could not be
  // read (the images are still usable): "'<path>' ost.txt: <what>".
  std::vector<std::string> warnings;
};

// Reads the archive file `path` (ReadTar; noted as an input of the run).
// False with *error naming `path` when it cannot be read, is not a valid
// archive (ReadTar's messages), has a left image twice, or has no left
// image ("'<path>': no left-NNNN.png (or .pgm) image in the archive (its
// members: ...)").
bool ReadRosArchive(const std::string& path,
                    RosArchive* archive,
                    std::string* error);

// The gzip'd archive of `png_images` (encoded PNG files, written as
// left-0000.png, left-0001.png, ... in order), ost.yaml
// (CameraInfoToRosYaml) and ost.txt (CameraInfoToRosIni) of `info`, each
// member with mode 0644, owner "calibrator" and mtime `mtime_s` (as ROS's
// do_tarfile_save). False with *error when `info` has no ROS distortion model
// (double_sphere) or the tar cannot be made.
bool MakeRosArchive(const std::vector<std::string>& png_images,
                    const CameraInfo& info,
                    int64_t mtime_s,
                    std::string* archive,
                    std::string* error);

}  // namespace calib
