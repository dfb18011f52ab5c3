#include "core/io/camera_yaml.h"

#include "core/io/text_parsing.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

CameraInfo MakeInfo() {
  CameraInfo info;
  info.camera_name = "narrow_stereo";
  info.image_width = 640;
  info.image_height = 480;
  info.distortion_model = "plumb_bob";
  info.camera_matrix << 536.0734, 0, 342.3703, 0, 536.0163, 235.5368, 0, 0, 1;
  info.distortion_coefficients = {-0.2650, -0.0467, 0.0018, -3.1e-4, 0.2524};
  info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
  return info;
}

void ExpectSameInfo(const CameraInfo& a, const CameraInfo& b) {
  EXPECT_EQ(a.camera_name, b.camera_name);
  EXPECT_EQ(a.image_width, b.image_width);
  EXPECT_EQ(a.image_height, b.image_height);
  EXPECT_EQ(a.distortion_model, b.distortion_model);
  EXPECT_EQ(a.camera_matrix, b.camera_matrix);
  EXPECT_EQ(a.distortion_coefficients, b.distortion_coefficients);
  EXPECT_EQ(a.rectification_matrix, b.rectification_matrix);
  EXPECT_EQ(a.projection_matrix, b.projection_matrix);
}

CameraInfo RosOk(const std::string& yaml) {
  CameraInfo info;
  std::string error;
  EXPECT_TRUE(CameraInfoFromRosYaml(yaml, "ost.yaml", &info, &error)) << error;
  return info;
}

std::string RosFails(const std::string& yaml) {
  CameraInfo info;
  info.camera_name = "untouched";
  std::string error;
  EXPECT_FALSE(CameraInfoFromRosYaml(yaml, "ost.yaml", &info, &error)) << yaml;
  EXPECT_EQ(info.camera_name, "untouched");
  return error;
}

std::string OpenCvText(const CameraInfo& info,
                       const CalibrationQuality& quality = {}) {
  std::string text, error;
  EXPECT_TRUE(CameraInfoToOpenCvYaml(info, quality, &text, &error)) << error;
  return text;
}

std::string OpenCvFails(const std::string& yaml) {
  CameraInfo info;
  info.camera_name = "untouched";
  CalibrationQuality quality;
  std::string error;
  EXPECT_FALSE(
      CameraInfoFromOpenCvYaml(yaml, "camera.yaml", &info, &quality, &error))
      << yaml;
  EXPECT_EQ(info.camera_name, "untouched");
  return error;
}

// A ROS file with one key's value replaced.
std::string RosWith(const std::string& key, const std::string& value) {
  YAML::Node root = YAML::Load(CameraInfoToRosYaml(MakeInfo()));
  root[key] = YAML::Load(value);
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::string RosWithout(const std::string& key) {
  YAML::Node root = YAML::Load(CameraInfoToRosYaml(MakeInfo()));
  root.remove(key);
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

TEST(NumDistortionCoefficients, RosModels) {
  EXPECT_EQ(NumDistortionCoefficients("plumb_bob"), 5);
  EXPECT_EQ(NumDistortionCoefficients("rational_polynomial"), 8);
  EXPECT_EQ(NumDistortionCoefficients("equidistant"), 4);
  EXPECT_EQ(NumDistortionCoefficients("fisheye"), std::nullopt);
  EXPECT_EQ(NumDistortionCoefficients(""), std::nullopt);
}

// The layout of ROS' camera_calibration_parsers writeCalibrationYml (yaml-cpp:
// a block map of keys; each matrix a block map rows, cols, data with data a
// flow sequence), line by line.
TEST(CameraInfoToRosYaml, ExactRosLayout) {
  const std::string yaml = CameraInfoToRosYaml(MakeInfo());
  const std::vector<std::string_view> lines = SplitLines(yaml);
  const std::vector<std::string> expected = {
      "image_width: 640",
      "image_height: 480",
      "camera_name: narrow_stereo",
      "camera_matrix:",
      "  rows: 3",
      "  cols: 3",
      "  data: [536.0734, 0, 342.3703, 0, 536.0163, 235.5368, 0, 0, 1]",
      "distortion_model: plumb_bob",
      "distortion_coefficients:",
      "  rows: 1",
      "  cols: 5",
      "  data: [-0.265, -0.0467, 0.0018, -0.00031, 0.2524]",
      "rectification_matrix:",
      "  rows: 3",
      "  cols: 3",
      "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]",
      "projection_matrix:",
      "  rows: 3",
      "  cols: 4",
      "  data: [536.0734, 0, 342.3703, 0, 0, 536.0163, 235.5368, 0, 0, 0, 1, "
      "0]",
  };
  ASSERT_EQ(lines.size(), expected.size()) << yaml;
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(lines[i], expected[i]) << "line " << i + 1;
  }
  EXPECT_EQ(yaml.back(), '\n');
}

TEST(CameraInfoFromRosYaml, RoundTripIsExactForEveryModel) {
  for (const auto& [model, count] : std::vector<std::pair<std::string, int>>{
           {"plumb_bob", 5}, {"rational_polynomial", 8}, {"equidistant", 4}}) {
    SCOPED_TRACE(model);
    CameraInfo info = MakeInfo();
    info.distortion_model = model;
    info.distortion_coefficients.clear();
    for (int i = 0; i < count; ++i)
      info.distortion_coefficients.push_back(std::sin(i + 0.1) / 3.0);
    info.camera_matrix(0, 0) = 1.0 / 3.0 * 1e3;
    info.rectification_matrix(0, 1) = 1e-300;
    info.projection_matrix(1, 3) = -2.5e22;
    info.camera_name = "camera: with \"quotes\" # and caf\xC3\xA9";
    ExpectSameInfo(RosOk(CameraInfoToRosYaml(info)), info);
  }
}

// A file as ROS' Python camera_calibration writes it (ost.yaml), and an old
// one without distortion_model and camera_name.
TEST(CameraInfoFromRosYaml, ReadsRosFiles) {
  const CameraInfo info = RosOk(
      "image_width: 640\n"
      "image_height: 480\n"
      "camera_name: narrow_stereo\n"
      "camera_matrix:\n"
      "  rows: 3\n"
      "  cols: 3\n"
      "  data: [ 536.07343,    0.     ,  342.37038,\n"
      "            0.     ,  536.01634,  235.53685,\n"
      "            0.     ,    0.     ,    1.     ]\n"
      "distortion_model: plumb_bob\n"
      "distortion_coefficients:\n"
      "  rows: 1\n"
      "  cols: 5\n"
      "  data: [-0.265084, -0.046683, 0.001837, -0.000315, 0.252485]\n"
      "rectification_matrix:\n"
      "  rows: 3\n"
      "  cols: 3\n"
      "  data: [1., 0., 0., 0., 1., 0., 0., 0., 1.]\n"
      "projection_matrix:\n"
      "  rows: 3\n"
      "  cols: 4\n"
      "  data: [536.07343, 0., 342.37038, 0., 0., 536.01634, 235.53685, 0., "
      "0., 0., 1., 0.]\n");
  EXPECT_EQ(info.camera_name, "narrow_stereo");
  EXPECT_EQ(info.camera_matrix(0, 2), 342.37038);
  EXPECT_EQ(info.distortion_coefficients.size(), 5u);

  const CameraInfo old = RosOk(RosWithout("distortion_model"));
  EXPECT_EQ(old.distortion_model, "plumb_bob");
  EXPECT_EQ(RosOk(RosWithout("camera_name")).camera_name, "unknown");
}

TEST(CameraInfoFromRosYaml, DistortionAsAColumn) {
  const CameraInfo info = RosOk(RosWith(
      "distortion_coefficients", "{rows: 5, cols: 1, data: [1, 2, 3, 4, 5]}"));
  EXPECT_EQ(info.distortion_coefficients, (std::vector<double>{1, 2, 3, 4, 5}));
}

TEST(CameraInfoFromRosYaml, MalformedYamlNamesFileAndLine) {
  EXPECT_THAT(RosFails("image_width: 640\ncamera_matrix: [1, 2\n"),
              StartsWith("ost.yaml:"));
  EXPECT_THAT(RosFails("image_width: 640\ncamera_matrix: [1, 2\n"),
              HasSubstr("malformed YAML"));
  EXPECT_THAT(RosFails(""), StartsWith("ost.yaml: empty document"));
  EXPECT_THAT(RosFails("[1, 2]\n"), HasSubstr("must be a map"));
}

TEST(CameraInfoFromRosYaml, MissingKeys) {
  for (const std::string key : {"image_width",
                                "image_height",
                                "camera_matrix",
                                "distortion_coefficients",
                                "rectification_matrix",
                                "projection_matrix"}) {
    EXPECT_THAT(RosFails(RosWithout(key)),
                HasSubstr("'" + key + "' is missing"));
  }
  EXPECT_THAT(RosFails(RosWith("camera_matrix", "{rows: 3, cols: 3}")),
              HasSubstr("'camera_matrix.data' is missing"));
  EXPECT_THAT(RosFails(RosWith("camera_matrix", "{cols: 3, data: []}")),
              HasSubstr("'camera_matrix.rows' is missing"));
}

TEST(CameraInfoFromRosYaml, DuplicateKey) {
  const std::string yaml = CameraInfoToRosYaml(MakeInfo());
  EXPECT_THAT(RosFails(yaml + "image_width: 320\n"),
              HasSubstr("ost.yaml:21: 'image_width' appears twice"));
}

TEST(CameraInfoFromRosYaml, BadImageSize) {
  EXPECT_THAT(RosFails(RosWith("image_width", "0")),
              HasSubstr("'image_width' must be a positive integer"));
  EXPECT_THAT(RosFails(RosWith("image_height", "-480")),
              HasSubstr("'image_height' must be a positive integer"));
  EXPECT_THAT(RosFails(RosWith("image_height", "480.5")),
              HasSubstr("'image_height' must be a positive integer"));
  EXPECT_THAT(RosFails(RosWith("image_width", "99999999999")),
              HasSubstr("'image_width' must be a positive integer"));
}

TEST(CameraInfoFromRosYaml, SizeMustMatchData) {
  EXPECT_THAT(
      RosFails(RosWith("camera_matrix",
                       "{rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0]}")),
      HasSubstr("'camera_matrix.data' has 8 numbers; rows * cols = 9"));
  EXPECT_THAT(RosFails(RosWith("projection_matrix",
                               "{rows: 4, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, "
                               "0, 1, 0, 0, 0]}")),
              HasSubstr("'projection_matrix' must be 3x4, not 4x3"));
  EXPECT_THAT(
      RosFails(RosWith("distortion_coefficients",
                       "{rows: 2, cols: 3, data: [1, 2, 3, 4, 5, 6]}")),
      HasSubstr("'distortion_coefficients' must be 1xN or Nx1, not 2x3"));
  EXPECT_THAT(RosFails(RosWith("camera_matrix", "[1, 2, 3]")),
              HasSubstr("'camera_matrix' must be a map {rows, cols, data}"));
  EXPECT_THAT(
      RosFails(RosWith("camera_matrix", "{rows: three, cols: 3, data: [1]}")),
      HasSubstr("'camera_matrix.rows' must be a positive integer"));
}

TEST(CameraInfoFromRosYaml, NumbersMustBeFinite) {
  EXPECT_THAT(
      RosFails(RosWith("rectification_matrix",
                       "{rows: 3, cols: 3, data: [1, 0, 0, 0, .nan, 0, 0, 0, "
                       "1]}")),
      HasSubstr(
          "'rectification_matrix.data[4]' '.nan' is not a finite number"));
  EXPECT_THAT(
      RosFails(RosWith("distortion_coefficients",
                       "{rows: 1, cols: 5, data: [0, 0, x, 0, 0]}")),
      HasSubstr(
          "'distortion_coefficients.data[2]' 'x' is not a finite number"));
  EXPECT_THAT(RosFails(RosWith("distortion_coefficients",
                               "{rows: 1, cols: 5, data: [0, 0, [1], 0, 0]}")),
              HasSubstr("'distortion_coefficients.data[2]' must be a number"));
  CameraInfo info = MakeInfo();
  info.camera_matrix(0, 0) = INFINITY;
  EXPECT_THAT(RosFails(CameraInfoToRosYaml(info)),
              HasSubstr("ost.yaml:7: 'camera_matrix.data[0]' '.inf' is not a "
                        "finite number"));
}

TEST(CameraInfoFromRosYaml, DistortionModelAndCount) {
  EXPECT_THAT(RosFails(RosWith("distortion_model", "fisheye")),
              HasSubstr("'distortion_model' 'fisheye' is not plumb_bob, "
                        "rational_polynomial, equidistant or double_sphere"));
  EXPECT_THAT(RosFails(RosWith("distortion_model", "equidistant")),
              HasSubstr("'distortion_coefficients' has 5 values; equidistant "
                        "needs 4"));
  EXPECT_THAT(RosFails(RosWith("distortion_model", "rational_polynomial")),
              HasSubstr("rational_polynomial needs 8"));
  EXPECT_THAT(RosFails(RosWith("distortion_model", "[plumb_bob]")),
              HasSubstr("'distortion_model' must be a model name"));
}

TEST(CameraInfoFromRosYaml, CameraNameMustBeUtf8Text) {
  EXPECT_THAT(RosFails(RosWith("camera_name", "[a, b]")),
              HasSubstr("'camera_name' must be text"));
  EXPECT_THAT(RosFails(RosWith("camera_name", "\"caf\xE9\"")),
              HasSubstr("'camera_name' is not UTF-8 text"));
  EXPECT_THAT(RosFails(RosWith("camera_name", "\"a\\tb\"")),
              HasSubstr("'camera_name' has a control character"));
  EXPECT_THAT(RosFails(RosWith("camera_name", "\"a\\0b\"")),
              HasSubstr("'camera_name' has a control character"));
  EXPECT_THAT(RosFails(RosWith("camera_name", std::string(1025, 'a'))),
              HasSubstr("'camera_name' is longer than 1024 bytes"));
}

TEST(CheckCameraInfo, ValidAndInvalid) {
  std::string error;
  EXPECT_TRUE(CheckCameraInfo(MakeInfo(), &error)) << error;
  CameraInfo info = MakeInfo();
  info.distortion_coefficients.pop_back();
  EXPECT_FALSE(CheckCameraInfo(info, &error));
  EXPECT_EQ(error, "'distortion_coefficients' has 4 values; plumb_bob needs 5");
}

// ---- OpenCV FileStorage
// ------------------------------------------------------

TEST(CameraInfoToOpenCvYaml, ReadByFileStorageDirectly) {
  CalibrationQuality quality;
  quality.avg_reprojection_error = 0.1875;
  quality.per_view_reprojection_errors = {0.125, 0.25, 1.0 / 3.0};
  const std::string text = OpenCvText(MakeInfo(), quality);
  EXPECT_THAT(text, StartsWith("%YAML:1.0\n---\n"));
  EXPECT_THAT(text, HasSubstr("camera_matrix: !!opencv-matrix\n"));

  cv::FileStorage storage(text,
                          cv::FileStorage::READ | cv::FileStorage::MEMORY);
  ASSERT_TRUE(storage.isOpened());
  EXPECT_EQ(static_cast<int>(storage["image_width"]), 640);
  EXPECT_EQ(static_cast<int>(storage["image_height"]), 480);
  EXPECT_EQ(storage["camera_name"].string(), "narrow_stereo");
  EXPECT_EQ(storage["distortion_model"].string(), "plumb_bob");
  cv::Mat camera_matrix, distortion, per_view;
  storage["camera_matrix"] >> camera_matrix;
  storage["distortion_coefficients"] >> distortion;
  storage["per_view_reprojection_errors"] >> per_view;
  ASSERT_EQ(camera_matrix.type(), CV_64F);
  ASSERT_EQ(camera_matrix.rows, 3);
  ASSERT_EQ(camera_matrix.cols, 3);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(camera_matrix.at<double>(r, c), MakeInfo().camera_matrix(r, c));
  }
  ASSERT_EQ(distortion.rows, 1);
  ASSERT_EQ(distortion.cols, 5);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(distortion.at<double>(0, i),
              MakeInfo().distortion_coefficients[i]);
  EXPECT_EQ(static_cast<double>(storage["avg_reprojection_error"]), 0.1875);
  ASSERT_EQ(per_view.rows, 3);
  ASSERT_EQ(per_view.cols, 1);
  EXPECT_EQ(per_view.at<double>(2, 0), 1.0 / 3.0);
}

TEST(CameraInfoFromOpenCvYaml, RoundTripIsExact) {
  for (const auto& [model, count] : std::vector<std::pair<std::string, int>>{
           {"plumb_bob", 5}, {"rational_polynomial", 8}, {"equidistant", 4}}) {
    SCOPED_TRACE(model);
    CameraInfo info = MakeInfo();
    info.distortion_model = model;
    info.distortion_coefficients.clear();
    for (int i = 0; i < count; ++i)
      info.distortion_coefficients.push_back(std::sin(i + 0.1) / 3.0);
    info.camera_matrix(1, 1) = 1e3 / 7.0;
    info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
    CalibrationQuality quality;
    quality.avg_reprojection_error = 0.1 + 1e-17;
    quality.per_view_reprojection_errors = {0.1, 0.2, 1e-300};
    CameraInfo read;
    CalibrationQuality read_quality;
    std::string error;
    ASSERT_TRUE(CameraInfoFromOpenCvYaml(
        OpenCvText(info, quality), "camera.yaml", &read, &read_quality, &error))
        << error;
    ExpectSameInfo(read, info);
    EXPECT_EQ(read_quality.avg_reprojection_error,
              quality.avg_reprojection_error);
    EXPECT_EQ(read_quality.per_view_reprojection_errors,
              quality.per_view_reprojection_errors);
  }
}

TEST(CameraInfoFromOpenCvYaml, WithoutQuality) {
  CameraInfo read;
  CalibrationQuality quality;
  quality.avg_reprojection_error = 1.0;
  std::string error;
  ASSERT_TRUE(CameraInfoFromOpenCvYaml(
      OpenCvText(MakeInfo()), "camera.yaml", &read, &quality, &error))
      << error;
  EXPECT_FALSE(quality.avg_reprojection_error.has_value());
  EXPECT_TRUE(quality.per_view_reprojection_errors.empty());
  ASSERT_TRUE(CameraInfoFromOpenCvYaml(
      OpenCvText(MakeInfo()), "camera.yaml", &read, nullptr, &error))
      << error;
}

// What OpenCV's calibration sample writes: no model name, no camera name, float
// per-view errors, distortion as a column.
TEST(CameraInfoFromOpenCvYaml, ReadsOpenCvSampleFile) {
  const std::string text =
      "%YAML:1.0\n"
      "---\n"
      "calibration_time: \"Sun Dec 13 2026\"\n"
      "nframes: 3\n"
      "image_width: 640\n"
      "image_height: 480\n"
      "board_width: 9\n"
      "board_height: 6\n"
      "square_size: 1.\n"
      "flags: 0\n"
      "camera_matrix: !!opencv-matrix\n"
      "   rows: 3\n"
      "   cols: 3\n"
      "   dt: d\n"
      "   data: [ 5.3e+02, 0., 3.4e+02, 0., 5.3e+02, 2.3e+02, 0., 0., 1. ]\n"
      "distortion_coefficients: !!opencv-matrix\n"
      "   rows: 5\n"
      "   cols: 1\n"
      "   dt: d\n"
      "   data: [ -2.8e-01, 2.5e-02, 1.2e-03, -1.3e-04, 1.6e-01 ]\n"
      "avg_reprojection_error: 4.0e-01\n"
      "per_view_reprojection_errors: !!opencv-matrix\n"
      "   rows: 3\n"
      "   cols: 1\n"
      "   dt: f\n"
      "   data: [ 0.25, 0.5, 0.375 ]\n";
  CameraInfo info;
  CalibrationQuality quality;
  std::string error;
  ASSERT_TRUE(
      CameraInfoFromOpenCvYaml(text, "camera.yaml", &info, &quality, &error))
      << error;
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  EXPECT_EQ(info.camera_name, "");
  EXPECT_EQ(info.camera_matrix(0, 2), 3.4e+02);
  EXPECT_EQ(info.distortion_coefficients[4], 1.6e-01);
  EXPECT_EQ(info.rectification_matrix, Eigen::Matrix3d::Identity());
  EXPECT_EQ(info.projection_matrix,
            ProjectionFromCameraMatrix(info.camera_matrix));
  EXPECT_EQ(quality.avg_reprojection_error, 0.4);
  EXPECT_EQ(quality.per_view_reprojection_errors,
            (std::vector<double>{0.25, 0.5, 0.375}));
}

std::string OpenCvWith(const std::string& key, const std::string& value) {
  // The written file, with `key`'s entry (one line, or a matrix block)
  // replaced.
  const std::string text = OpenCvText(MakeInfo(), {0.5, {0.25, 0.75}});
  std::string out;
  bool skipping = false;
  for (std::string_view line : SplitLines(text)) {
    if (skipping && line.substr(0, 1) == " ") continue;
    skipping = false;
    if (line.substr(0, key.size() + 1) == key + ":") {
      skipping = true;
      if (!value.empty()) out += key + ": " + value + "\n";
      continue;
    }
    out += std::string(line) + "\n";
  }
  return out;
}

TEST(CameraInfoFromOpenCvYaml, MissingKeys) {
  for (const std::string key : {"image_width",
                                "image_height",
                                "camera_matrix",
                                "distortion_coefficients"}) {
    EXPECT_EQ(OpenCvFails(OpenCvWith(key, "")),
              "camera.yaml: '" + key + "' is missing");
  }
}

TEST(CameraInfoFromOpenCvYaml, MalformedOrEmpty) {
  EXPECT_EQ(
      OpenCvFails("%YAML:1.0\n---\nimage_width: 1\ncamera_matrix: [1, 2\n"),
      "camera.yaml:4: malformed OpenCV YAML: Missing , between the "
      "elements");
  EXPECT_THAT(OpenCvFails("image_width: 640\n"),
              StartsWith("camera.yaml: malformed OpenCV YAML: "));
  EXPECT_THAT(OpenCvFails("%YAML:1.0\n---\n"), StartsWith("camera.yaml: "));
  EXPECT_THAT(OpenCvFails("%YAML:1.0\n---\n- 1\n- 2\n"),
              HasSubstr("must be a map"));
}

TEST(CameraInfoFromOpenCvYaml, BadValues) {
  EXPECT_EQ(OpenCvFails(OpenCvWith("image_width", "-5")),
            "camera.yaml: 'image_width' must be a positive integer");
  EXPECT_EQ(OpenCvFails(OpenCvWith("image_height", "4.5")),
            "camera.yaml: 'image_height' must be a positive integer");
  EXPECT_EQ(OpenCvFails(OpenCvWith("camera_matrix", "[1, 2, 3]")),
            "camera.yaml: 'camera_matrix' must be an opencv-matrix {rows, "
            "cols, dt, data}");
  EXPECT_EQ(
      OpenCvFails(OpenCvWith("camera_matrix",
                             "!!opencv-matrix {rows: 2, cols: 2, dt: d, data: "
                             "[1, 0, 0, 1]}")),
      "camera.yaml: 'camera_matrix' must be 3x3, not 2x2");
  EXPECT_EQ(
      OpenCvFails(OpenCvWith("camera_matrix",
                             "!!opencv-matrix {rows: 3, cols: 3, dt: d, data: "
                             "[1, 0, 0, 1]}")),
      "camera.yaml: 'camera_matrix' data has 4 numbers; rows * cols = 9");
  EXPECT_EQ(
      OpenCvFails(OpenCvWith("camera_matrix",
                             "!!opencv-matrix {rows: 3, cols: 3, dt: d, data: "
                             "[1, 0, 0, 0, .Nan, 0, 0, 0, 1]}")),
      "camera.yaml: 'camera_matrix' has a NaN or infinite value");
  EXPECT_EQ(
      OpenCvFails(OpenCvWith("distortion_coefficients",
                             "!!opencv-matrix {rows: 1, cols: 4, dt: d, data: "
                             "[1, 0, 0, 1]}")),
      "camera.yaml: 'distortion_coefficients' has 4 values; plumb_bob needs "
      "5");
  EXPECT_EQ(OpenCvFails(OpenCvWith("distortion_model", "pinhole")),
            "camera.yaml: 'distortion_model' 'pinhole' is not plumb_bob, "
            "rational_polynomial, equidistant or double_sphere");
  EXPECT_EQ(OpenCvFails(OpenCvWith("avg_reprojection_error", "-1.0")),
            "camera.yaml: 'avg_reprojection_error' must be finite and not "
            "negative");
  EXPECT_EQ(
      OpenCvFails(OpenCvWith("per_view_reprojection_errors",
                             "!!opencv-matrix {rows: 2, cols: 2, dt: d, data: "
                             "[1, 0, 0, 1]}")),
      "camera.yaml: 'per_view_reprojection_errors' must be 1xN or Nx1, not "
      "2x2");
}

TEST(CameraInfoFromOpenCvYaml, ModelFromCountWhenUnnamed) {
  std::string text = OpenCvWith("distortion_model", "");
  text = text.substr(0, text.find("distortion_coefficients")) +
         "distortion_coefficients: !!opencv-matrix {rows: 4, cols: 1, dt: d, "
         "data: [0.1, 0.2, 0.3, 0.4]}\n";
  CameraInfo info;
  std::string error;
  ASSERT_TRUE(
      CameraInfoFromOpenCvYaml(text, "camera.yaml", &info, nullptr, &error))
      << error << "\n"
      << text;
  EXPECT_EQ(info.distortion_model, "equidistant");

  text = text.substr(0, text.find("distortion_coefficients")) +
         "distortion_coefficients: !!opencv-matrix {rows: 1, cols: 3, dt: d, "
         "data: [0.1, 0.2, 0.3]}\n";
  EXPECT_THAT(OpenCvFails(text),
              HasSubstr("'distortion_coefficients' has 3 values and no "
                        "distortion_model is given"));
}

}  // namespace
}  // namespace calib
