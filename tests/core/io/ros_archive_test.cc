#include "core/io/ros_archive.h"

#include "tests/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::WriteAll;

CameraInfo SampleInfo() {
  CameraInfo info;
  info.camera_name = "narrow_stereo";
  info.image_width = 640;
  info.image_height = 480;
  info.camera_matrix << 500.123456, 0, 320.5, 0, 501.25, 240.75, 0, 0, 1;
  info.distortion_coefficients = {-0.1, 0.02, 0.001, -0.0005, 0};
  info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
  return info;
}

// What ROS camera_calibration's lrost writes for SampleInfo (printf "%8f").
constexpr char kRosIni[] =
    "# oST version 5.0 parameters\n"
    "\n"
    "\n"
    "[image]\n"
    "\n"
    "width\n"
    "640\n"
    "\n"
    "height\n"
    "480\n"
    "\n"
    "[narrow_stereo]\n"
    "\n"
    "camera matrix\n"
    "500.123456 0.000000 320.500000\n"
    "0.000000 501.250000 240.750000\n"
    "0.000000 0.000000 1.000000\n"
    "\n"
    "distortion\n"
    "-0.100000 0.020000 0.001000 -0.000500 0.000000\n"
    "\n"
    "rectification\n"
    "1.000000 0.000000 0.000000\n"
    "0.000000 1.000000 0.000000\n"
    "0.000000 0.000000 1.000000\n"
    "\n"
    "projection\n"
    "500.123456 0.000000 320.500000 0.000000\n"
    "0.000000 501.250000 240.750000 0.000000\n"
    "0.000000 0.000000 1.000000 0.000000\n";

TEST(RosIniTest, WritesRosLayout) {
  EXPECT_EQ(CameraInfoToRosIni(SampleInfo()), kRosIni);
}

TEST(RosIniTest, RoundTrips) {
  CameraInfo info;
  std::string error;
  ASSERT_TRUE(CameraInfoFromRosIni(kRosIni, "ost.txt", &info, &error)) << error;
  const CameraInfo expected = SampleInfo();
  EXPECT_EQ(info.camera_name, "narrow_stereo");
  EXPECT_EQ(info.image_width, 640);
  EXPECT_EQ(info.image_height, 480);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  EXPECT_TRUE(info.camera_matrix.isApprox(expected.camera_matrix, 1e-12));
  EXPECT_EQ(info.distortion_coefficients, expected.distortion_coefficients);
  EXPECT_TRUE(info.projection_matrix.isApprox(expected.projection_matrix));
  EXPECT_TRUE(info.rectification_matrix.isIdentity());
}

TEST(RosIniTest, ModelFromTheCoefficientCount) {
  CameraInfo info = SampleInfo();
  info.distortion_model = "rational_polynomial";
  info.distortion_coefficients = {0.1, 0.2, 0, 0, 0.3, 0.4, 0.5, 0.6};
  CameraInfo read;
  std::string error;
  ASSERT_TRUE(
      CameraInfoFromRosIni(CameraInfoToRosIni(info), "o", &read, &error))
      << error;
  EXPECT_EQ(read.distortion_model, "rational_polynomial");
  info.distortion_model = "equidistant";
  info.distortion_coefficients = {0.1, 0.2, 0.3, 0.4};
  ASSERT_TRUE(
      CameraInfoFromRosIni(CameraInfoToRosIni(info), "o", &read, &error))
      << error;
  EXPECT_EQ(read.distortion_model, "equidistant");
}

TEST(RosIniTest, StereoReadsTheFirstCamera) {
  const std::string stereo = std::string(kRosIni) +
                             "\n[narrow_stereo/right]\n\ncamera matrix\n1 2\n"
                             "\ntranslation\nbad\n";
  CameraInfo info;
  std::string error;
  ASSERT_TRUE(CameraInfoFromRosIni(stereo, "ost.txt", &info, &error)) << error;
  EXPECT_EQ(info.camera_name, "narrow_stereo");
}

TEST(RosIniTest, RefusesMalformedText) {
  const std::string ini = kRosIni;
  const struct {
    std::string text;
    std::string message;
  } cases[] = {
      {"", "ost.txt: no 'width'"},
      {ini.substr(0, ini.find("distortion")), "ost.txt: no 'distortion'"},
      {[&] {
         std::string t = ini;
         t.replace(t.find("-0.100000 "), 19, "");
         return t;
       }(),
       "ost.txt:19: 'distortion' has 3 numbers, not 4, 5 or 8"},
      {[&] {
         std::string t = ini;
         t.replace(t.find("480"), 3, "48.5");
         return t;
       }(),
       "ost.txt:9: 'height' must be a positive integer"},
      {[&] {
         std::string t = ini;
         t.replace(t.find("501.250000"), 10, "nan");
         return t;
       }(),
       "ost.txt:16: 'nan' is not a finite number"},
      {"[image]\nsize\n640\n", "ost.txt:2: unknown key 'size'"},
      {"640\n", "ost.txt:1: numbers before any key"},
      {"[image\n", "ost.txt:1: a section header without ']'"},
      {ini + "\nwidth\n3\n", "ost.txt:32: 'width' given twice"},
  };
  for (const auto& c : cases) {
    CameraInfo info;
    std::string error;
    EXPECT_FALSE(CameraInfoFromRosIni(c.text, "ost.txt", &info, &error))
        << c.message;
    EXPECT_EQ(error.rfind(c.message, 0), 0u) << error;
  }
}

class RosArchiveTest : public calib::testing::TempDirTest {};

TEST_F(RosArchiveTest, MakeAndReadBack) {
  std::string archive, error;
  ASSERT_TRUE(MakeRosArchive(
      {"png0", "png1"}, SampleInfo(), 1766400000, &archive, &error))
      << error;
  std::vector<TarMember> members;
  ASSERT_TRUE(ReadTar(archive, "a", &members, &error)) << error;
  ASSERT_EQ(members.size(), 4u);
  EXPECT_EQ(members[0].name, "left-0000.png");
  EXPECT_EQ(members[1].name, "left-0001.png");
  EXPECT_EQ(members[2].name, "ost.yaml");
  EXPECT_EQ(members[3].name, "ost.txt");
  EXPECT_EQ(members[3].data, kRosIni);

  const std::string path = (folder_ / "calibrationdata.tar.gz").string();
  WriteAll(path, archive);
  RosArchive read;
  ASSERT_TRUE(ReadRosArchive(path, &read, &error)) << error;
  ASSERT_EQ(read.left_images.size(), 2u);
  EXPECT_EQ(read.left_images[1].data, "png1");
  ASSERT_TRUE(read.ost_yaml.has_value());
  ASSERT_TRUE(read.ost_txt.has_value());
  EXPECT_EQ(read.ost_yaml->camera_matrix, SampleInfo().camera_matrix);
  EXPECT_TRUE(read.warnings.empty());
}

TEST_F(RosArchiveTest, NoLeftImagesIsAnError) {
  TarMember member;
  member.name = "right-0000.png";
  member.data = "x";
  std::string tar, error;
  ASSERT_TRUE(MakeTar({member}, &tar, &error));
  const std::string path = (folder_ / "a.tar").string();
  WriteAll(path, tar);
  RosArchive read;
  EXPECT_FALSE(ReadRosArchive(path, &read, &error));
  EXPECT_EQ(error,
            "'" + path +
                "': no left-NNNN.png (or .pgm) image in the archive "
                "(its members: right-0000.png)");
}

TEST_F(RosArchiveTest, ALeftImageTwiceIsAnError) {
  TarMember member;
  member.name = "left-0000.png";
  std::string tar, error;
  ASSERT_TRUE(MakeTar({member, member}, &tar, &error));
  const std::string path = (folder_ / "a.tar").string();
  WriteAll(path, tar);
  RosArchive read;
  EXPECT_FALSE(ReadRosArchive(path, &read, &error));
  EXPECT_EQ(error,
            "'" + path + "': member 'left-0000.png' is in the archive twice");
}

TEST_F(RosArchiveTest, ABadOstTxtIsAWarning) {
  std::vector<TarMember> members(2);
  members[0].name = "left-0000.png";
  members[1].name = "ost.txt";
  members[1].data = "[image]\nwidth\n-3\n";
  std::string tar, error;
  ASSERT_TRUE(MakeTar(members, &tar, &error));
  const std::string path = (folder_ / "a.tar").string();
  WriteAll(path, tar);
  RosArchive read;
  ASSERT_TRUE(ReadRosArchive(path, &read, &error)) << error;
  ASSERT_EQ(read.warnings.size(), 1u);
  EXPECT_EQ(read.warnings[0].rfind(path + ": ost.txt", 0), 0u)
      << read.warnings[0];
  EXPECT_FALSE(read.ost_txt.has_value());
}

TEST(RosArchiveMakeTest, RefusesAModelRosHasNot) {
  CameraInfo info = SampleInfo();
  info.distortion_model = "double_sphere";
  info.distortion_coefficients = {0.1, 0.6};
  std::string archive, error;
  EXPECT_FALSE(MakeRosArchive({}, info, 0, &archive, &error));
  EXPECT_NE(error.find("double_sphere"), std::string::npos);
}

}  // namespace
}  // namespace calib
