#include "core/io/point_cloud_io.h"

#include "tests/testing/random.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

namespace calib {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// Values that pass through text or binary unchanged compare exactly; a normal
// normalised by the reader is within a few ulps of the expected unit vector.
constexpr double kNormalisedTol = 1e-15;

PointCloud ParseOk(std::string_view content,
                   PointCloudFormat format,
                   const std::string& path = "cloud.ply") {
  PointCloud cloud;
  std::string error;
  EXPECT_TRUE(ParsePointCloud(content, path, format, &cloud, &error)) << error;
  EXPECT_TRUE(error.empty());
  return cloud;
}

std::string ParseFails(std::string_view content,
                       PointCloudFormat format,
                       const std::string& path = "cloud.ply") {
  PointCloud cloud;
  cloud.path = "untouched";
  std::string error;
  EXPECT_FALSE(ParsePointCloud(content, path, format, &cloud, &error));
  EXPECT_EQ(cloud.path, "untouched");
  EXPECT_EQ(cloud.size(), 0);
  return error;
}

// Little-endian bytes of `value`, whatever the host's order.
template <typename T>
void Append(T value, std::string* out) {
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(T));
  for (size_t i = 0; i < sizeof(T); ++i)
    out->push_back(static_cast<char>((bits >> (8 * i)) & 0xFF));
}

PointCloud RandomCloud(int size, bool normals) {
  std::uniform_real_distribution<double> uniform(-10.0, 10.0);
  PointCloud cloud;
  for (int i = 0; i < size; ++i) {
    cloud.points.emplace_back(uniform(testing::Random()),
                              uniform(testing::Random()),
                              uniform(testing::Random()) * 1e-7);
    if (normals) {
      cloud.normals.push_back(Eigen::Vector3d(uniform(testing::Random()),
                                              uniform(testing::Random()),
                                              uniform(testing::Random()))
                                  .normalized());
    }
  }
  return cloud;
}

void ExpectSameCloud(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.has_normals(), b.has_normals());
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.points[i], b.points[i]) << "point " << i;
    if (a.has_normals()) {
      EXPECT_EQ(a.normals[i], b.normals[i]) << "point " << i;
    }
  }
}

// ---------------------------------------------------------------------------
// PLY, ASCII

constexpr char kAsciiHeader[] =
    "ply\n"
    "format ascii 1.0\n"
    "comment made by hand\n"
    "obj_info scanner 7\n";

TEST(ParsePly, AsciiWithNormalsColoursAndFaces) {
  const std::string content = std::string(kAsciiHeader) +
                              "element vertex 3\n"
                              "property float x\n"
                              "property float y\n"
                              "property float z\n"
                              "property uchar red\n"
                              "property uchar green\n"
                              "property uchar blue\n"
                              "property float nx\n"
                              "property float ny\n"
                              "property float nz\n"
                              "property float curvature\n"
                              "element face 2\n"
                              "property list uchar int vertex_indices\n"
                              "property uchar flags\n"
                              "end_header\n"
                              "0.5 -1 2 255 0 128 0 0 1 nan\n"
                              "1.25 0 0 1 2 3 0 0.6 0.8 0.1\n"
                              "3 4 5 9 9 9 0 0 -2 inf\n"
                              "3 0 1 2 7\n"
                              "0 1\n";
  const PointCloud cloud = ParseOk(content, PointCloudFormat::kPly);
  ASSERT_EQ(cloud.size(), 3);
  EXPECT_EQ(cloud.path, "cloud.ply");
  EXPECT_EQ(cloud.points[0], Eigen::Vector3d(0.5, -1, 2));
  EXPECT_EQ(cloud.points[2], Eigen::Vector3d(3, 4, 5));
  ASSERT_TRUE(cloud.has_normals());
  EXPECT_EQ(cloud.normals[0], Eigen::Vector3d(0, 0, 1));
  // ASCII values are read as written, whatever the property type.
  EXPECT_LT((cloud.normals[1] - Eigen::Vector3d(0, 0.6, 0.8)).norm(),
            kNormalisedTol);
  EXPECT_EQ(cloud.normals[2], Eigen::Vector3d(0, 0, -1));  // norm 2: divided
}

TEST(ParsePly, AsciiCrlfBomIntegersAndNoNormals) {
  const PointCloud cloud = ParseOk(
      "\xEF\xBB\xBFply\r\n"
      "format ascii 1.0\r\n"
      "element vertex 2\r\n"
      "property int16 x\r\n"
      "property int y\r\n"
      "property double z\r\n"
      "end_header\r\n"
      "-3 7 1e-3\r\n"
      "\r\n"
      "4\t5   6\r\n",
      PointCloudFormat::kPly);
  ASSERT_EQ(cloud.size(), 2);
  EXPECT_FALSE(cloud.has_normals());
  EXPECT_EQ(cloud.points[0], Eigen::Vector3d(-3, 7, 1e-3));
  EXPECT_EQ(cloud.points[1], Eigen::Vector3d(4, 5, 6));
}

TEST(ParsePly, AllZeroNormalsMeanNoNormals) {
  const PointCloud cloud = ParseOk(std::string(kAsciiHeader) +
                                       "element vertex 2\n"
                                       "property float x\n"
                                       "property float y\n"
                                       "property float z\n"
                                       "property float nx\n"
                                       "property float ny\n"
                                       "property float nz\n"
                                       "end_header\n"
                                       "1 2 3 0 0 0\n"
                                       "4 5 6 0 -0 0\n",
                                   PointCloudFormat::kPly);
  EXPECT_EQ(cloud.size(), 2);
  EXPECT_FALSE(cloud.has_normals());
  EXPECT_TRUE(cloud.normals.empty());
}

std::string AsciiXyzHeader(int count) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(count) +
         "\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n";
}

TEST(ParsePly, AsciiLineErrorsNameTheLine) {
  const std::string header = AsciiXyzHeader(3);  // 7 lines
  EXPECT_EQ(ParseFails(header + "1 2 3\n1 2\n4 5 6\n", PointCloudFormat::kPly),
            "cloud.ply:9: vertex 2 of 3: expected 3 values, found 2: '1 2'");
  EXPECT_EQ(
      ParseFails(header + "1 2 3\n1 2 3 4\n4 5 6\n", PointCloudFormat::kPly),
      "cloud.ply:9: vertex 2 of 3: expected 3 values, found 4: '1 2 3 4'");
  EXPECT_EQ(ParseFails(header + "1 2 3\n1 nan 3\n", PointCloudFormat::kPly),
            "cloud.ply:9: vertex 2 of 3: field 2 (y) is NaN or infinite: "
            "'1 nan 3'");
  EXPECT_EQ(ParseFails(header + "1 2 3\n1 2 x\n", PointCloudFormat::kPly),
            "cloud.ply:9: vertex 2 of 3: field 3 (z) 'x' is not a number: "
            "'1 2 x'");
  EXPECT_EQ(ParseFails(header + "1 2 3\n1 -1e7 3\n", PointCloudFormat::kPly),
            "cloud.ply:9: vertex 2 of 3: point y -1e+07 m is beyond the 1e6 m "
            "a coordinate may have: '1 -1e7 3'");
  EXPECT_EQ(ParseFails(header + "1 2 3\n\n4 5 6\n", PointCloudFormat::kPly),
            "cloud.ply: file ends in vertex 3 of 3 (after line 10)");
  EXPECT_EQ(ParseFails(header + "1 2 3\n4 5 6\n7 8 9\n10 11 12\n",
                       PointCloudFormat::kPly),
            "cloud.ply:11: a line after the last element ('vertex', 3 in the "
            "header): '10 11 12'");
}

TEST(ParsePly, AsciiListsInOtherElements) {
  const std::string header =
      "ply\nformat ascii 1.0\n"
      "element face 1\n"
      "property list uchar float corners\n"
      "property uchar tag\n"
      "element vertex 1\n"
      "property float x\nproperty float y\nproperty float z\n"
      "end_header\n";  // 10 lines
  EXPECT_EQ(ParseOk(header + "2 0.5 nan 9\n1 2 3\n", PointCloudFormat::kPly)
                .points[0],
            Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(ParseOk(header + "0 9\n1 2 3\n", PointCloudFormat::kPly).size(), 1);
  EXPECT_EQ(ParseFails(header + "3 0.5 1 9\n1 2 3\n", PointCloudFormat::kPly),
            "cloud.ply:11: face 1 of 1: expected 5 values, found 4: "
            "'3 0.5 1 9'");
  EXPECT_EQ(ParseFails(header + "\n", PointCloudFormat::kPly),
            "cloud.ply: file ends in face 1 of 1 (after line 11)");
  EXPECT_EQ(ParseFails(header + "2.5 1 2 9\n1 2 3\n", PointCloudFormat::kPly),
            "cloud.ply:11: face 1 of 1: list 'corners' count '2.5' is not a "
            "non-negative integer: '2.5 1 2 9'");
  EXPECT_EQ(ParseFails(header + "1e12 1 2\n1 2 3\n", PointCloudFormat::kPly),
            "cloud.ply:11: face 1 of 1: expected 1000000000002 values, found "
            "3: '1e12 1 2'");
  EXPECT_EQ(ParseFails(header + "1 word 9\n1 2 3\n", PointCloudFormat::kPly),
            "cloud.ply:11: face 1 of 1: field 2 'word' is not a number: "
            "'1 word 9'");
}

TEST(ParsePly, NoPoints) {
  EXPECT_EQ(ParseFails(AsciiXyzHeader(0), PointCloudFormat::kPly),
            "cloud.ply: no points");
}

// ---------------------------------------------------------------------------
// PLY, binary

// A binary cloud: a face element with lists first, then vertices with mixed
// types (uchar colours between the coordinates, double normals), then an
// element of fixed size.
std::string BinaryPly(int num_vertices, bool truncate_last = false) {
  std::string out =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment binary\n"
      "element face 2\n"
      "property list uchar int vertex_indices\n"
      "property list int8 double weights\n"
      "element vertex " +
      std::to_string(num_vertices) +
      "\n"
      "property float32 x\n"
      "property uint8 red\n"
      "property float y\n"
      "property float z\n"
      "property uchar alpha\n"
      "property double nx\n"
      "property double ny\n"
      "property double nz\n"
      "element camera 1\n"
      "property short id\n"
      "property ushort flags\n"
      "end_header\n";
  Append<uint8_t>(3, &out);
  Append<int32_t>(0, &out);
  Append<int32_t>(1, &out);
  Append<int32_t>(2, &out);
  Append<int8_t>(0, &out);
  Append<uint8_t>(0, &out);
  Append<int8_t>(1, &out);
  Append<double>(0.25, &out);
  for (int i = 0; i < num_vertices; ++i) {
    Append<float>(0.5f * i, &out);
    Append<uint8_t>(200, &out);
    Append<float>(-1.0f, &out);
    Append<float>(1e-3f, &out);
    Append<uint8_t>(255, &out);
    Append<double>(0.0, &out);
    Append<double>(i == 1 ? 1.5 : 1.0, &out);
    Append<double>(0.0, &out);
  }
  Append<int16_t>(-7, &out);
  Append<uint16_t>(65535, &out);
  if (truncate_last) out.resize(out.size() - 1);
  return out;
}

TEST(ParsePly, BinaryWithListsColoursAndTrailingElement) {
  const PointCloud cloud = ParseOk(BinaryPly(3), PointCloudFormat::kPly);
  ASSERT_EQ(cloud.size(), 3);
  ASSERT_TRUE(cloud.has_normals());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(cloud.points[i], Eigen::Vector3d(0.5f * i, -1.0f, 1e-3f));
    EXPECT_EQ(cloud.normals[i], Eigen::Vector3d(0, 1, 0));
  }
}

TEST(ParsePly, BinaryCrlfHeaderAndTrailingNewline) {
  std::string content =
      "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 1\r\n"
      "property double x\r\nproperty double y\r\nproperty double z\r\n"
      "end_header\r\n";
  Append<double>(1.0, &content);
  Append<double>(-2.0, &content);
  // 1e6 m: the largest coordinate magnitude a reader accepts
  // (kMaxCoordinate_m), which needs a double.
  Append<double>(1e6, &content);
  content += "\n";
  const PointCloud cloud = ParseOk(content, PointCloudFormat::kAuto, "a.bin");
  ASSERT_EQ(cloud.size(), 1);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3d(1.0, -2.0, 1e6));
}

TEST(ParsePly, BinaryCoordinateBeyondOneMillionMetresNamesTheVertex) {
  std::string content =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
      "property double x\nproperty double y\nproperty double z\n"
      "end_header\n";
  for (const double v : {1.0, 2.0, 3.0, 1.0, 2.0, 1e300}) {
    Append<double>(v, &content);
  }
  const std::string error = ParseFails(content, PointCloudFormat::kPly);
  EXPECT_NE(error.find("vertex 2 of 2: point z 1e+300 m is beyond the 1e6 m a "
                       "coordinate may have"),
            std::string::npos)
      << error;
  EXPECT_EQ(error.rfind("cloud.ply: byte ", 0), 0u) << error;
}

TEST(ParsePly, BinaryErrorsNameTheByte) {
  const std::string full = BinaryPly(3);
  const std::string header_end = "end_header\n";
  const size_t body = full.find(header_end) + header_end.size();
  const size_t faces = (1 + 12 + 1) + (1 + 1 + 8);       // 24 bytes
  const size_t vertex_size = 4 + 1 + 4 + 4 + 1 + 3 * 8;  // 38 bytes

  // Cut inside the third vertex.
  const std::string cut = full.substr(0, body + faces + 2 * vertex_size + 5);
  EXPECT_EQ(ParseFails(cut, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(cut.size()) +
                ": file ends in vertex 3 of 3");
  // Cut in the last element.
  const std::string short_camera = BinaryPly(3, true);
  EXPECT_EQ(ParseFails(short_camera, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(short_camera.size()) +
                ": file ends in camera 1 of 1");
  // Cut inside the first face's list.
  const std::string short_face = full.substr(0, body + 6);
  EXPECT_EQ(ParseFails(short_face, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(body + 6) +
                ": file ends in face 1 of 2");
  // Bytes after the last element.
  EXPECT_EQ(ParseFails(full + "xyz", PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(full.size()) +
                ": 3 bytes after the last element ('camera', 1 in the "
                "header)");

  // A NaN y in vertex 2.
  std::string nan = full;
  const float quiet_nan = std::numeric_limits<float>::quiet_NaN();
  const size_t y_offset = body + faces + vertex_size + 5;
  std::memcpy(&nan[y_offset], &quiet_nan, 4);
  EXPECT_EQ(ParseFails(nan, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(y_offset) +
                ": vertex 2 of 3: y is NaN or infinite");

  // A negative list count (int8 -1) in the second face.
  std::string negative = full;
  negative[body + 13 + 1 + 1] = static_cast<char>(-1);
  EXPECT_EQ(ParseFails(negative, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(body + 15) +
                ": face 2 of 2: list 'weights' has a negative count (-1.0)");
}

TEST(ParsePly, BinaryNormalErrors) {
  std::string content =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
      "property float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "end_header\n";
  const size_t body = content.size();
  std::string zero_first = content;
  for (const float v :
       {1.f, 2.f, 3.f, 0.f, 0.f, 0.f, 4.f, 5.f, 6.f, 1.f, 0.f, 0.f})
    Append<float>(v, &zero_first);
  EXPECT_EQ(ParseFails(zero_first, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(body) +
                ": vertex 1 of 2: normal is (0, 0, 0) but other points have "
                "normals");
  std::string short_normal = content;
  for (const float v :
       {1.f, 2.f, 3.f, 0.f, 0.f, 1.f, 4.f, 5.f, 6.f, 0.25f, 0.f, 0.f})
    Append<float>(v, &short_normal);
  EXPECT_EQ(ParseFails(short_normal, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(body + 24) +
                ": vertex 2 of 2: normal (0.25, 0.0, 0.0) has norm 0.25, not "
                "within [0.5, 2]");
}

TEST(ParsePly, HostileCountsFailFastWithoutAllocating) {
  std::string content =
      "ply\nformat binary_little_endian 1.0\n"
      "element vertex 1000000000000000000\n"
      "property double x\nproperty double y\nproperty double z\n"
      "end_header\n";
  Append<double>(1.0, &content);
  Append<double>(2.0, &content);
  Append<double>(3.0, &content);
  EXPECT_EQ(ParseFails(content, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(content.size()) +
                ": file ends in vertex 2 of 1000000000000000000");

  // 10^18 faces of lists before the vertices: one byte per face at least.
  const std::string faces =
      "ply\nformat binary_little_endian 1.0\n"
      "element face 1000000000000000000\n"
      "property list uint int indices\n"
      "element vertex 1\n"
      "property float x\nproperty float y\nproperty float z\n"
      "end_header\n";
  std::string huge_list = faces;
  Append<uint32_t>(4000000000u, &huge_list);
  EXPECT_EQ(ParseFails(huge_list, PointCloudFormat::kPly),
            "cloud.ply: byte " + std::to_string(huge_list.size()) +
                ": file ends in face 1 of 1000000000000000000");

  // 10000 properties and a huge element without properties.
  std::string wide =
      "ply\nformat ascii 1.0\nelement nothing 1000000000000000000\n"
      "element vertex 1000000000000\n";
  for (int i = 0; i < 10000; ++i)
    wide += "property uchar p" + std::to_string(i) + "\n";
  wide += "property float x\nproperty float y\nproperty float z\nend_header\n";
  std::string line;
  for (int i = 0; i < 10003; ++i) line += "1 ";
  EXPECT_EQ(ParseFails(wide + line + "\n", PointCloudFormat::kPly),
            "cloud.ply: file ends in vertex 2 of 1000000000000 (after line " +
                std::to_string(10009) + ")");
}

TEST(ParsePly, HeaderErrors) {
  const auto fails = [](const std::string& header) {
    return ParseFails(header, PointCloudFormat::kPly);
  };
  EXPECT_EQ(fails(""), "cloud.ply: empty file, not a PLY file");
  EXPECT_EQ(fails("1 2 3\n"),
            "cloud.ply:1: not a PLY file (the first line must be 'ply'): "
            "'1 2 3'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex 1\n"),
            "cloud.ply: the PLY header has no end_header line");
  EXPECT_EQ(fails("ply\nformat binary_big_endian 1.0\n"),
            "cloud.ply:2: binary_big_endian PLY is not supported (only ascii "
            "and binary_little_endian; convert the file, e.g. with "
            "CloudCompare or Open3D): 'format binary_big_endian 1.0'");
  EXPECT_EQ(fails("ply\nformat ascii 2.0\n"),
            "cloud.ply:2: expected 'format ascii 1.0' or 'format "
            "binary_little_endian 1.0': 'format ascii 2.0'");
  EXPECT_EQ(fails("ply\nformat utf8 1.0\n"),
            "cloud.ply:2: unknown PLY format 'utf8' (ascii or "
            "binary_little_endian): 'format utf8 1.0'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex "
                  "99999999999999999999\n"),
            "cloud.ply:3: element count '99999999999999999999' is too large: "
            "'element vertex 99999999999999999999'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex -5\n"),
            "cloud.ply:3: element count '-5' is not a non-negative integer: "
            "'element vertex -5'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex 1e3\n"),
            "cloud.ply:3: element count '1e3' is not a non-negative integer: "
            "'element vertex 1e3'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nproperty float x\n"),
            "cloud.ply:3: property before any element: 'property float x'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex 1\n"
                  "property float128 x\n"),
            "cloud.ply:4: unknown property type 'float128': 'property "
            "float128 x'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex 1\n"
                  "property list uchar int x\n"),
            "cloud.ply:4: list property 'x' in the vertex element is not "
            "supported: 'property list uchar int x'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement face 1\n"
                  "property list float int x\n"),
            "cloud.ply:4: list count type 'float' is not an integer type: "
            "'property list float int x'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex 1\n"
                  "property float x\nproperty float x\n"),
            "cloud.ply:5: vertex property 'x' given twice: 'property float "
            "x'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex 1\n"
                  "element vertex 1\n"),
            "cloud.ply:4: a second vertex element: 'element vertex 1'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nvertices 3\n"),
            "cloud.ply:3: unknown PLY header line (expected comment, "
            "obj_info, format, element, property or end_header): "
            "'vertices 3'");
  EXPECT_EQ(fails("ply\nelement vertex 1\nend_header\n"),
            "cloud.ply:3: no format line before end_header: 'end_header'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement face 1\nend_header\n"),
            "cloud.ply: no vertex element in the PLY header");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex 1\n"
                  "property float x\nproperty float y\nend_header\n1 2\n"),
            "cloud.ply:3: the vertex element has no 'z' property: 'element "
            "vertex 1'");
  EXPECT_EQ(fails("ply\nformat ascii 1.0\nelement vertex 1\n"
                  "property float x\nproperty float y\nproperty float z\n"
                  "property float nx\nproperty float nz\nend_header\n"),
            "cloud.ply:3: the vertex element has nx, nz but not ny (normals "
            "need all three): 'element vertex 1'");
}

// ---------------------------------------------------------------------------
// XYZ and CSV

TEST(ParseXyz, CalibrationTxtRules) {
  const PointCloud cloud = ParseOk(
      "\xEF\xBB\xBF# scan of the board\r\n"
      "x y z\r\n"
      "\r\n"
      "1 2 3\r\n"
      "[4, 5, 6]   # brackets and a comment\r\n"
      "7\t8,9",
      PointCloudFormat::kXyz,
      "cloud.xyz");
  ASSERT_EQ(cloud.size(), 3);
  EXPECT_FALSE(cloud.has_normals());
  EXPECT_EQ(cloud.points[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(cloud.points[2], Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(cloud.path, "cloud.xyz");
}

TEST(ParseXyz, SixColumnsAreNormals) {
  const PointCloud cloud = ParseOk(
      "1 2 3 0 0 1\n4 5 6 0 3e-1 4e-1\n", PointCloudFormat::kXyz, "c.xyz");
  ASSERT_TRUE(cloud.has_normals());
  EXPECT_EQ(cloud.normals[0], Eigen::Vector3d(0, 0, 1));
  EXPECT_LT((cloud.normals[1] - Eigen::Vector3d(0, 0.6, 0.8)).norm(),
            kNormalisedTol);
}

TEST(ParseXyz, Errors) {
  const auto fails = [](const std::string& content) {
    return ParseFails(content, PointCloudFormat::kXyz, "c.xyz");
  };
  EXPECT_EQ(fails("1 2 3 4\n"),
            "c.xyz:1: expected 3 or 6 numbers, found 4: '1 2 3 4'");
  EXPECT_EQ(fails("# c\n1 2 3\n\n1 2 3 0 0 1\n"),
            "c.xyz:4: expected 3 numbers (as on line 2), found 6: "
            "'1 2 3 0 0 1'");
  EXPECT_EQ(fails("1 2 3\n1 nan 3\n"),
            "c.xyz:2: field 2 is NaN or infinite: '1 nan 3'");
  EXPECT_EQ(fails("1 2 3\n1 2 1e999\n"),
            "c.xyz:2: field 3 '1e999' is too large for a double: '1 2 1e999'");
  EXPECT_EQ(fails("x y z\n1 2 3\nx y z\n"),
            "c.xyz:3: field 1 'x' is not a number: 'x y z'");
  EXPECT_EQ(fails("1 2 3\n1e6 -1e6 0\n1 2.5e6 3\n"),
            "c.xyz:3: point y 2.5e+06 m is beyond the 1e6 m a coordinate may "
            "have: '1 2.5e6 3'");
  EXPECT_EQ(fails(""), "c.xyz: no points");
  EXPECT_EQ(fails("# only a comment\nx y z\n"), "c.xyz: no points");
  EXPECT_EQ(fails("1 2 3 0 0 1\n1 2 3 0 0 0\n"),
            "c.xyz:2: normal is (0, 0, 0) but other points have normals: "
            "'1 2 3 0 0 0'");
  EXPECT_EQ(fails("1 2 3 0 0 1\n1 2 3 0 0 3\n"),
            "c.xyz:2: normal (0.0, 0.0, 3.0) has norm 3.0, not within [0.5, "
            "2]: '1 2 3 0 0 3'");
}

TEST(ParseCsv, HeaderNamesColumnsInAnyOrder) {
  const PointCloud cloud = ParseOk(
      "\"id\",\"NZ\",\"z\",\"intensity\",\"x\",\"nx\",\"y\",\"ny\"\r\n"
      "7,1,3,0.5,1,0,2,0\r\n"
      "8,0,6,0.5,4,1,5,0\r\n",
      PointCloudFormat::kCsv,
      "c.csv");
  ASSERT_EQ(cloud.size(), 2);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(cloud.points[1], Eigen::Vector3d(4, 5, 6));
  ASSERT_TRUE(cloud.has_normals());
  EXPECT_EQ(cloud.normals[0], Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(cloud.normals[1], Eigen::Vector3d(1, 0, 0));
}

TEST(ParseCsv, WithoutNamesTheColumnsArePositional) {
  EXPECT_EQ(
      ParseOk("a,b,c\n1,2,3\n", PointCloudFormat::kCsv, "c.csv").points[0],
      Eigen::Vector3d(1, 2, 3));
  const PointCloud normals =
      ParseOk("1,2,3,0,1,0\n", PointCloudFormat::kCsv, "c.csv");
  ASSERT_TRUE(normals.has_normals());
  EXPECT_EQ(normals.normals[0], Eigen::Vector3d(0, 1, 0));
}

TEST(ParseCsv, Errors) {
  const auto fails = [](const std::string& content) {
    return ParseFails(content, PointCloudFormat::kCsv, "c.csv");
  };
  EXPECT_EQ(fails("x,y,z,intensity\n1,2,3,4\n1,2,3\n"),
            "c.csv:3: expected 4 numbers (the header's columns), found 3: "
            "'1,2,3'");
  EXPECT_EQ(fails("x,y,intensity\n1,2,3\n"),
            "c.csv:1: the header names x, y but not z: 'x,y,intensity'");
  EXPECT_EQ(fails("x,y,z,nx\n1,2,3,1\n"),
            "c.csv:1: the header names nx but not ny, nz (normals need all "
            "three): 'x,y,z,nx'");
  EXPECT_EQ(fails("nx,ny,nz,a\n"),
            "c.csv:1: the header names nx, ny, nz but not x, y, z: "
            "'nx,ny,nz,a'");
  EXPECT_EQ(fails("x,y,z,X\n"),
            "c.csv:1: column 'x' appears twice in the header: 'x,y,z,X'");
  EXPECT_EQ(fails("x,y,z,label\n1,2,3,car\n"),
            "c.csv:2: field 4 'car' is not a number: '1,2,3,car'");
}

// ---------------------------------------------------------------------------
// Round trips, formats, files

TEST(PointCloudWriters, RoundTripsAreExact) {
  for (const bool normals : {false, true}) {
    const PointCloud cloud = RandomCloud(50, normals);
    const std::string ascii = PointCloudToPly(cloud, false, "line\none");
    EXPECT_THAT(ascii, HasSubstr("\ncomment line one\n"));
    ExpectSameCloud(cloud, ParseOk(ascii, PointCloudFormat::kPly));
    const std::string binary = PointCloudToPly(cloud, true);
    EXPECT_THAT(binary, StartsWith("ply\nformat binary_little_endian 1.0\n"));
    ExpectSameCloud(cloud, ParseOk(binary, PointCloudFormat::kAuto, ""));
    ExpectSameCloud(
        cloud, ParseOk(PointCloudToXyz(cloud), PointCloudFormat::kXyz, "a"));
  }
}

TEST(PointCloudWriters, Layout) {
  PointCloud cloud;
  cloud.points = {Eigen::Vector3d(1, 0.5, -2e-5)};
  EXPECT_EQ(PointCloudToXyz(cloud), "1 0.5 -2.0e-05\n");
  EXPECT_EQ(PointCloudToPly(cloud, false),
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\n"
            "property double y\nproperty double z\nend_header\n"
            "1 0.5 -2.0e-05\n");
  cloud.normals = {Eigen::Vector3d(0, 0, 1)};
  EXPECT_EQ(PointCloudToXyz(cloud), "1 0.5 -2.0e-05 0 0 1\n");
  const std::string binary = PointCloudToPly(cloud, true);
  EXPECT_THAT(binary,
              HasSubstr("property double nz\nend_header\n" +
                        std::string("\0\0\0\0\0\0\xF0\x3F", 8)));
  EXPECT_EQ(binary.size(), binary.find("end_header\n") + 11 + 6 * 8);
}

TEST(PointCloudFormats, ParseAndGuess) {
  PointCloudFormat format = PointCloudFormat::kAuto;
  EXPECT_TRUE(ParsePointCloudFormat("csv", &format));
  EXPECT_EQ(format, PointCloudFormat::kCsv);
  EXPECT_TRUE(ParsePointCloudFormat("ply", &format));
  EXPECT_EQ(format, PointCloudFormat::kPly);
  EXPECT_TRUE(ParsePointCloudFormat("xyz", &format));
  EXPECT_EQ(format, PointCloudFormat::kXyz);
  EXPECT_FALSE(ParsePointCloudFormat("pcd", &format));
  EXPECT_EQ(format, PointCloudFormat::kXyz);

  EXPECT_EQ(GuessPointCloudFormat("a/b.PLY", "1,2,3"), PointCloudFormat::kPly);
  EXPECT_EQ(GuessPointCloudFormat("b.xyz", "ply\n"), PointCloudFormat::kXyz);
  EXPECT_EQ(GuessPointCloudFormat("b.txt", ""), PointCloudFormat::kXyz);
  EXPECT_EQ(GuessPointCloudFormat("b.pts", ""), PointCloudFormat::kXyz);
  EXPECT_EQ(GuessPointCloudFormat("b.Csv", ""), PointCloudFormat::kCsv);
  EXPECT_EQ(GuessPointCloudFormat("dir.ply/cloud", "ply\r\nformat"),
            PointCloudFormat::kPly);
  EXPECT_EQ(GuessPointCloudFormat("cloud", "\xEF\xBB\xBFply\n"),
            PointCloudFormat::kPly);
  EXPECT_EQ(GuessPointCloudFormat("cloud", "# a, b\n\n1 2 3\n"),
            PointCloudFormat::kXyz);
  EXPECT_EQ(GuessPointCloudFormat("cloud", "# a\nx,y,z\n1,2,3\n"),
            PointCloudFormat::kCsv);
  EXPECT_EQ(GuessPointCloudFormat("cloud", ""), PointCloudFormat::kXyz);
}

class ReadPointCloudTest : public testing::TempDirTest {};

TEST_F(ReadPointCloudTest, ReadsByExtensionAndNamesMissingFiles) {
  const std::string path = (folder_ / "scan.csv").string();
  testing::WriteAll(path, "x,y,z\n1,2,3\n");
  PointCloud cloud;
  std::string error;
  ASSERT_TRUE(ReadPointCloud(path, PointCloudFormat::kAuto, &cloud, &error))
      << error;
  EXPECT_EQ(cloud.path, path);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3d(1, 2, 3));

  const std::string missing = (folder_ / "missing.ply").string();
  EXPECT_FALSE(
      ReadPointCloud(missing, PointCloudFormat::kAuto, &cloud, &error));
  EXPECT_EQ(error, missing + ": No such file or directory");
  EXPECT_FALSE(ReadPointCloud(
      folder_.string(), PointCloudFormat::kAuto, &cloud, &error));
  EXPECT_EQ(error, folder_.string() + ": Is a directory");
}

// ---------------------------------------------------------------------------
// ParseRigidTransformText

Rigid3 TransformOk(const std::string& text) {
  Rigid3 transform;
  std::string error;
  EXPECT_TRUE(ParseRigidTransformText(text, "--init", &transform, &error))
      << error;
  return transform;
}

std::string TransformFails(const std::string& text) {
  Rigid3 transform(Eigen::Quaterniond(0, 1, 0, 0), Eigen::Vector3d(1, 2, 3));
  std::string error;
  EXPECT_FALSE(ParseRigidTransformText(text, "--init", &transform, &error));
  EXPECT_EQ(transform.translation, Eigen::Vector3d(1, 2, 3));
  return error;
}

TEST(ParseRigidTransformText, MatrixRowByRow) {
  // 90 degrees about z, printed as numpy does.
  const Rigid3 t = TransformOk(
      "[[0, -1, 0, 0.5],\n"
      " [1,  0, 0, -1],  # second row\n"
      " [0,  0, 1, 2e-3],\n"
      " [0,  0, 0, 1]]\n");
  EXPECT_EQ(t.translation, Eigen::Vector3d(0.5, -1, 2e-3));
  const Eigen::Vector3d x_axis = t.rotation * Eigen::Vector3d::UnitX();
  EXPECT_LT((x_axis - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(ParseRigidTransformText, SevenNumbersNormaliseTheQuaternion) {
  const Rigid3 t = TransformOk("1 2 3 0 0 0.6 0.9");
  EXPECT_EQ(t.translation, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(t.rotation.norm(), 1.0, 1e-15);
  const Eigen::Quaterniond expected =
      Eigen::Quaterniond(0.9, 0, 0, 0.6).normalized();
  EXPECT_LT(t.rotation.angularDistance(expected), 1e-15);
}

TEST(ParseRigidTransformText, PrintedRotationIsProjected) {
  // A rotation printed with 5 decimals is off SO(3) by about 1e-5.
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  std::string text;
  char buffer[32];
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      const double v = row < 3 ? (col < 3 ? r(row, col) : 0.1 * row)
                               : (col == 3 ? 1.0 : 0.0);
      std::snprintf(buffer, sizeof(buffer), "%.5f ", v);
      text += buffer;
    }
    text += "\n";
  }
  const Rigid3 t = TransformOk(text);
  EXPECT_NEAR(t.rotation.norm(), 1.0, 1e-15);
  // 5 decimals: each entry within 5e-6, the projected rotation as close.
  EXPECT_LT(t.rotation.angularDistance(Eigen::Quaterniond(r)), 2e-5);
}

TEST(ParseRigidTransformText, Errors) {
  EXPECT_EQ(TransformFails("1 2 3 4 5"),
            "--init: expected 16 numbers (a 4x4 matrix) or 7 "
            "(x,y,z,qx,qy,qz,qw), found 5");
  EXPECT_EQ(TransformFails(""),
            "--init: expected 16 numbers (a 4x4 matrix) or 7 "
            "(x,y,z,qx,qy,qz,qw), found 0");
  EXPECT_EQ(TransformFails("1 2 abc 0 0 0 1"),
            "--init: value 3 'abc' is not a number");
  EXPECT_EQ(TransformFails("1 2 nan 0 0 0 1"),
            "--init: value 3 is NaN or infinite");
  EXPECT_EQ(TransformFails("1 2 3e6 0 0 0 1"),
            "--init: translation z 3e+06 m is beyond the 1e6 m a coordinate "
            "may have");
  EXPECT_EQ(TransformFails("1 0 0 0  0 1 0 -1e300  0 0 1 0  0 0 0 1"),
            "--init: translation y -1e+300 m is beyond the 1e6 m a coordinate "
            "may have");
  EXPECT_EQ(TransformFails("1 2 3 0 0 0 0.5"),
            "--init: quaternion norm 0.5 is not within [0.9, 1.1]");
  EXPECT_EQ(TransformFails("-1 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1"),
            "--init: the 3x3 block is not a rotation (det -1.0)");
  EXPECT_EQ(TransformFails("1 0 0 0  0 1.01 0 0  0 0 1 0  0 0 0 1"),
            "--init: the 3x3 block is not a rotation (|R^T R - I| = 0.0201, "
            "more than 1e-4)");
  EXPECT_EQ(TransformFails("1 0 0 0  0 1 0 0  0 0 1 0  0 0 1 1"),
            "--init: the bottom row is 0.0 0.0 1.0 1.0, not 0 0 0 1");
}

}  // namespace
}  // namespace calib
