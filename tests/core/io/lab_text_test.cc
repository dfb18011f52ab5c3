#include "core/io/lab_text.h"

#include "tests/testing/random.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// The writer prints the shortest text that reads back as the same double, and
// glibc's atof() rounds correctly: the lab's reader loses nothing either. The
// brief's bound, kept as a bound rather than equality so that a different C
// library would not fail the test for a last-bit difference.
constexpr double kLabReaderRelTol = 1e-15;
// A quaternion normalised by the reader is unit to a few ulps.
constexpr double kUnitNormTol = 1e-15;

// The lab's own files, as its tools write them.
constexpr char kRgbIntrinsicTxt[] =
    "rgb_intrinsic: [612.71576, 612.72723, 323.80862, 238.39876]\n";
constexpr char kThermalIntrinsicTxt[] =
    "thermal_intrinsic: [767.94273, 767.06879, 317.24475, 231.64493]\n"
    "thermal_distortion: [-0.50404, 0.26894, 0.00345, -0.00075, 0.00000]\n";

// ---- the lab's reader, re-implemented as it is (fragile on purpose) -------

// One line: text from colon + 2, skip '[', split on ", ", atof each piece (the
// last keeps its ']', which atof ignores).
std::vector<double> LabReadLine(const std::string& line) {
  const size_t colon = line.find(':');
  std::string rest = line.substr(colon + 2).substr(1);
  std::vector<double> values;
  while (true) {
    const size_t separator = rest.find(", ");
    values.push_back(std::atof(rest.substr(0, separator).c_str()));
    if (separator == std::string::npos) break;
    rest = rest.substr(separator + 2);
  }
  return values;
}

// The first four lines, in the lab's fixed order, with 4/5/4/3 values.
bool LabReadCameraModel(const std::string& text,
                        std::vector<std::vector<double>>* lines) {
  std::istringstream stream(text);
  const size_t counts[] = {4, 5, 4, 3};
  lines->clear();
  for (const size_t count : counts) {
    std::string line;
    if (!std::getline(stream, line)) return false;
    lines->push_back(LabReadLine(line));
    if (lines->back().size() != count) return false;
  }
  return true;
}

// ---- helpers ----------------------------------------------------------------

std::vector<LabTextEntry> TextOk(const std::string& content) {
  std::vector<LabTextEntry> entries;
  std::string error;
  EXPECT_TRUE(ParseLabText(content, "lab.txt", &entries, &error)) << error;
  return entries;
}

std::string TextFails(const std::string& content) {
  std::vector<LabTextEntry> entries;
  std::string error;
  EXPECT_FALSE(ParseLabText(content, "lab.txt", &entries, &error)) << content;
  EXPECT_TRUE(entries.empty());
  return error;
}

LabIntrinsics IntrinsicsOk(const std::string& content) {
  LabIntrinsics intrinsics;
  std::string error;
  EXPECT_TRUE(ParseLabIntrinsics(content, "intrinsic.txt", &intrinsics, &error))
      << error;
  return intrinsics;
}

std::string IntrinsicsFail(const std::string& content) {
  LabIntrinsics intrinsics;
  intrinsics.intrinsic = {1, 2, 3, 4};
  std::string error;
  EXPECT_FALSE(
      ParseLabIntrinsics(content, "intrinsic.txt", &intrinsics, &error))
      << content;
  EXPECT_EQ(intrinsics.intrinsic[0], 1.0) << "output written on failure";
  return error;
}

LabCameraModel ModelOk(const std::string& content) {
  LabCameraModel model;
  std::string error;
  EXPECT_TRUE(ParseLabCameraModel(content, "camera_model.txt", &model, &error))
      << error;
  return model;
}

std::string ModelFails(const std::string& content) {
  LabCameraModel model;
  std::string error;
  EXPECT_FALSE(ParseLabCameraModel(content, "camera_model.txt", &model, &error))
      << content;
  EXPECT_EQ(model.intrinsic[0], 0.0) << "output written on failure";
  return error;
}

// A model whose every value has a short exact decimal form.
LabCameraModel FixedModel() {
  LabCameraModel model;
  model.intrinsic = {767.94273, 767.06879, 317.24475, 231.64493};
  model.distortion = {-0.50404, 0.26894, 0.00345, -0.00075, 0.0};
  // 120 degrees about (1, -1, 1) / sqrt(3), given with qw < 0 on purpose: the
  // writer flips it. Every coefficient is +-0.5, so the norm is exactly 1.
  model.thermal_from_rgb.rotation = Eigen::Quaterniond(-0.5, -0.5, 0.5, -0.5);
  model.thermal_from_rgb.translation = Eigen::Vector3d(0.05, -0.012, 1e-05);
  return model;
}

double Uniform(double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(testing::Random());
}

// Full-precision random values over several orders of magnitude, so the
// shortest text needs up to 17 digits and sometimes an exponent.
double RandomValue(double scale) {
  const double exponent = Uniform(-8.0, 2.0);
  return Uniform(-1.0, 1.0) * scale * std::pow(10.0, exponent);
}

LabCameraModel RandomModel() {
  LabCameraModel model;
  model.intrinsic = {Uniform(100.0, 2000.0),
                     Uniform(100.0, 2000.0),
                     Uniform(0.0, 640.0),
                     Uniform(0.0, 480.0)};
  for (double& k : model.distortion) k = RandomValue(1.0);
  model.thermal_from_rgb.rotation = testing::RandomRotation();
  model.thermal_from_rgb.translation =
      Eigen::Vector3d(RandomValue(1.0), RandomValue(1.0), RandomValue(1.0));
  return model;
}

// The rotation the writer puts out for a unit quaternion: the same one, qw >=
// 0.
Eigen::Quaterniond WithPositiveW(const Eigen::Quaterniond& q) {
  return q.w() < 0.0 ? Eigen::Quaterniond(-q.coeffs()) : q;
}

void ExpectNearRel(double expected, double actual, const char* what) {
  EXPECT_LE(std::abs(actual - expected), kLabReaderRelTol * std::abs(expected))
      << what << ": " << expected << " vs " << actual;
}

// ---- the lab's files ------------------------------------------------------

TEST(ParseLabIntrinsics, ReadsTheLabsRgbFileExactly) {
  const LabIntrinsics intrinsics = IntrinsicsOk(kRgbIntrinsicTxt);
  EXPECT_THAT(intrinsics.intrinsic,
              ElementsAre(612.71576, 612.72723, 323.80862, 238.39876));
  EXPECT_FALSE(intrinsics.distortion.has_value());
}

TEST(ParseLabIntrinsics, ReadsTheLabsThermalFileExactly) {
  const LabIntrinsics intrinsics = IntrinsicsOk(kThermalIntrinsicTxt);
  EXPECT_THAT(intrinsics.intrinsic,
              ElementsAre(767.94273, 767.06879, 317.24475, 231.64493));
  ASSERT_TRUE(intrinsics.distortion.has_value());
  EXPECT_THAT(*intrinsics.distortion,
              ElementsAre(-0.50404, 0.26894, 0.00345, -0.00075, 0.0));
}

TEST(ParseLabIntrinsics, ReadsTheIntrinsicsOfACameraModel) {
  const LabIntrinsics intrinsics =
      IntrinsicsOk(LabCameraModelToText(FixedModel()));
  EXPECT_EQ(intrinsics.intrinsic, FixedModel().intrinsic);
  ASSERT_TRUE(intrinsics.distortion.has_value());
  EXPECT_EQ(*intrinsics.distortion, FixedModel().distortion);
}

TEST(ParseLabIntrinsics, AcceptsRgbDistortion) {
  const LabIntrinsics intrinsics =
      IntrinsicsOk(std::string(kRgbIntrinsicTxt) +
                   "rgb_distortion: [0.1, -0.2, 0.001, 0.002, 0.03]\n");
  ASSERT_TRUE(intrinsics.distortion.has_value());
  EXPECT_THAT(*intrinsics.distortion,
              ElementsAre(0.1, -0.2, 0.001, 0.002, 0.03));
}

TEST(ParseLabText, EntriesInFileOrderWithLines) {
  const std::vector<LabTextEntry> entries =
      TextOk(std::string("\n# lab\n") + kThermalIntrinsicTxt + "empty: []\n");
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].key, "thermal_intrinsic");
  EXPECT_EQ(entries[0].line, 3);
  EXPECT_EQ(entries[1].key, "thermal_distortion");
  EXPECT_EQ(entries[1].line, 4);
  EXPECT_EQ(entries[1].values.size(), 5u);
  EXPECT_EQ(entries[2].key, "empty");
  EXPECT_TRUE(entries[2].values.empty());
}

TEST(ParseLabText, TolerantLayout) {
  // BOM, CRLF, blank lines, whole-line and trailing comments, spaces and tabs
  // anywhere between tokens, no final newline.
  const std::string content =
      "\xEF\xBB\xBF# written by hand\r\n"
      "\r\n"
      "   \t\r\n"
      "\trgb_intrinsic\t:[ 612.71576 ,612.72723,\t323.80862 , +238.39876 ]  "
      "# fx fy cx cy\r\n"
      "rgb_distortion:[1e-3,-2E-2,0,.5,-0.]";
  const std::vector<LabTextEntry> entries = TextOk(content);
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].line, 4);
  EXPECT_THAT(entries[0].values,
              ElementsAre(612.71576, 612.72723, 323.80862, 238.39876));
  EXPECT_EQ(entries[1].line, 5);
  EXPECT_THAT(entries[1].values, ElementsAre(1e-3, -2e-2, 0.0, 0.5, 0.0));
  EXPECT_TRUE(std::signbit(entries[1].values[4]));
  EXPECT_EQ(IntrinsicsOk(content).intrinsic[3], 238.39876);
}

TEST(ParseLabIntrinsics, IgnoresUnknownKeysAndAnyOrder) {
  const LabIntrinsics intrinsics = IntrinsicsOk(
      "image_size: [640, 480]\n"
      "thermal_distortion: [0, 0, 0, 0, 0.5]\n"
      "thermal_intrinsic: [700, 701, 320, 240]\n");
  EXPECT_THAT(intrinsics.intrinsic, ElementsAre(700, 701, 320, 240));
  EXPECT_EQ((*intrinsics.distortion)[4], 0.5);
}

// ---- writers ----------------------------------------------------------------

TEST(LabIntrinsicsToText, LayoutOfTheLabsFiles) {
  LabIntrinsics rgb;
  rgb.intrinsic = {612.71576, 612.72723, 323.80862, 238.39876};
  EXPECT_EQ(LabIntrinsicsToText("rgb", rgb), kRgbIntrinsicTxt);
  // Without distortion the thermal file still has its distortion line.
  EXPECT_EQ(LabIntrinsicsToText("thermal", rgb),
            "thermal_intrinsic: [612.71576, 612.72723, 323.80862, 238.39876]\n"
            "thermal_distortion: [0, 0, 0, 0, 0]\n");
  LabIntrinsics thermal = IntrinsicsOk(kThermalIntrinsicTxt);
  EXPECT_EQ(LabIntrinsicsToText("thermal", thermal),
            "thermal_intrinsic: [767.94273, 767.06879, 317.24475, 231.64493]\n"
            "thermal_distortion: [-0.50404, 0.26894, 0.00345, -0.00075, 0]\n");
  EXPECT_EQ(LabIntrinsicsToText("rgb", thermal),
            "rgb_intrinsic: [767.94273, 767.06879, 317.24475, 231.64493]\n"
            "rgb_distortion: [-0.50404, 0.26894, 0.00345, -0.00075, 0]\n");
}

TEST(LabCameraModelToText, MatchesTheLabLayoutByteForByte) {
  EXPECT_EQ(LabCameraModelToText(FixedModel()),
            "intrinsic: [767.94273, 767.06879, 317.24475, 231.64493]\n"
            "distortion: [-0.50404, 0.26894, 0.00345, -0.00075, 0]\n"
            "quaternion: [0.5, -0.5, 0.5, 0.5]\n"
            "origin: [0.05, -0.012, 1.0e-05]\n");
}

TEST(LabCameraModelToText, NormalisesTheQuaternion) {
  LabCameraModel model = FixedModel();
  model.thermal_from_rgb.rotation.coeffs() *= -2.0;  // (1, -1, 1, 1)
  EXPECT_THAT(LabCameraModelToText(model),
              HasSubstr("\nquaternion: [0.5, -0.5, 0.5, 0.5]\n"));
}

TEST(LabCameraModelToText, TheLabsReaderReadsItBack) {
  for (int trial = 0; trial < 200; ++trial) {
    const LabCameraModel model = trial == 0 ? FixedModel() : RandomModel();
    const std::string text = LabCameraModelToText(model);
    ASSERT_EQ(text.find(" \n"), std::string::npos) << "trailing space";
    ASSERT_EQ(text.find("  "), std::string::npos) << "double space";
    std::vector<std::vector<double>> lines;
    ASSERT_TRUE(LabReadCameraModel(text, &lines)) << text;
    const Eigen::Quaterniond q = WithPositiveW(model.thermal_from_rgb.rotation);
    for (int k = 0; k < 4; ++k) {
      ExpectNearRel(model.intrinsic[k], lines[0][k], "intrinsic");
      ExpectNearRel(q.coeffs()[k], lines[2][k], "quaternion");
    }
    for (int k = 0; k < 5; ++k)
      ExpectNearRel(model.distortion[k], lines[1][k], "distortion");
    for (int k = 0; k < 3; ++k) {
      ExpectNearRel(
          model.thermal_from_rgb.translation[k], lines[3][k], "origin");
    }
  }
}

// ---- round trips ------------------------------------------------------------

TEST(LabCameraModel, RoundTripIsExact) {
  for (int trial = 0; trial < 200; ++trial) {
    const LabCameraModel model = RandomModel();
    const std::string text = LabCameraModelToText(model);
    const LabCameraModel read = ModelOk(text);
    EXPECT_EQ(read.intrinsic, model.intrinsic);
    EXPECT_EQ(read.distortion, model.distortion);
    EXPECT_EQ(read.thermal_from_rgb.rotation.coeffs(),
              WithPositiveW(model.thermal_from_rgb.rotation).coeffs())
        << text;
    EXPECT_EQ(read.thermal_from_rgb.translation,
              model.thermal_from_rgb.translation);
    // And what was read writes the same text again.
    EXPECT_EQ(LabCameraModelToText(read), text);
  }
}

TEST(LabIntrinsics, RoundTripIsExact) {
  for (int trial = 0; trial < 200; ++trial) {
    const LabCameraModel random = RandomModel();
    LabIntrinsics intrinsics;
    intrinsics.intrinsic = random.intrinsic;
    if (trial % 2 == 0) intrinsics.distortion = random.distortion;
    for (const char* prefix : {"rgb", "thermal"}) {
      const LabIntrinsics read =
          IntrinsicsOk(LabIntrinsicsToText(prefix, intrinsics));
      EXPECT_EQ(read.intrinsic, intrinsics.intrinsic);
      if (intrinsics.distortion.has_value()) {
        ASSERT_TRUE(read.distortion.has_value());
        EXPECT_EQ(*read.distortion, *intrinsics.distortion);
      } else if (std::string(prefix) == "thermal") {
        ASSERT_TRUE(read.distortion.has_value());
        EXPECT_THAT(*read.distortion, ElementsAre(0, 0, 0, 0, 0));
      } else {
        EXPECT_FALSE(read.distortion.has_value());
      }
    }
  }
}

TEST(ParseLabCameraModel, AnyOrderAndANearlyUnitQuaternion) {
  const LabCameraModel model = ModelOk(
      "origin: [0.1, 0.2, 0.3]\n"
      "# the lab may add lines\n"
      "rms_px: [0.31]\n"
      "quaternion: [0, 0, 0, -1.05]\n"
      "distortion: [0, 0, 0, 0, 0]\n"
      "intrinsic: [700, 700, 320, 240]\n");
  EXPECT_THAT(model.thermal_from_rgb.rotation.coeffs(),
              ElementsAre(0, 0, 0, 1));
  EXPECT_EQ(model.thermal_from_rgb.translation, Eigen::Vector3d(0.1, 0.2, 0.3));

  const LabCameraModel tilted = ModelOk(
      "intrinsic: [700, 700, 320, 240]\ndistortion: [0, 0, 0, 0, 0]\n"
      "quaternion: [0.1, -0.2, 0.3, 0.92]\norigin: [0, 0, 0]\n");
  EXPECT_NEAR(tilted.thermal_from_rgb.rotation.norm(), 1.0, kUnitNormTol);
  EXPECT_GT(tilted.thermal_from_rgb.rotation.w(), 0.0);
}

// ---- malformed input: each gives its message with the line ------------------

TEST(ParseLabText, MalformedLines) {
  struct Case {
    std::string content;
    std::string error;
  };
  const std::vector<Case> cases = {
      {"a: [1]\nfx = 3\n",
       "lab.txt:2: expected 'key: [numbers]' (no ':' after the key), found "
       "'fx = 3'"},
      {"[1, 2]\n",
       "lab.txt:1: expected 'key: [numbers]' (no key), found "
       "'[1, 2]'"},
      {"9key: [1]\n",
       "lab.txt:1: expected 'key: [numbers]' (no key), found "
       "'9key: [1]'"},
      {"origin: 1, 2, 3\n",
       "lab.txt:1: expected 'key: [numbers]' (no '[' after ':'), found "
       "'origin: 1, 2, 3'"},
      {"origin: [1, 2, 3\n",
       "lab.txt:1: expected 'key: [numbers]' (no closing ']'), found "
       "'origin: [1, 2, 3'"},
      {"origin: [1, 2, 3] m\n",
       "lab.txt:1: expected 'key: [numbers]' (text after ']'), found "
       "'origin: [1, 2, 3] m'"},
      {"origin: [1] [2]\n",
       "lab.txt:1: expected 'key: [numbers]' (text after ']'), found "
       "'origin: [1] [2]'"},
      {"my key: [1]\n",
       "lab.txt:1: expected 'key: [numbers]' (no ':' after the key), found "
       "'my key: [1]'"},
      {"origin: [1,, 3]\n", "lab.txt:1: 'origin' value 2 is empty"},
      {"origin: [1, 2, 3,]\n", "lab.txt:1: 'origin' value 4 is empty"},
      {"origin: [1 2 3]\n",
       "lab.txt:1: 'origin' value 1 '1 2 3' is not a finite number"},
      {"\n\nrgb_intrinsic: [612.7, nan, 323.8, 238.4]\n",
       "lab.txt:3: 'rgb_intrinsic' value 2 'nan' is not a finite number"},
      {"origin: [inf, 0, 0]\n",
       "lab.txt:1: 'origin' value 1 'inf' is not a finite number"},
      {"origin: [0, 1e999, 0]\n",
       "lab.txt:1: 'origin' value 2 '1e999' is not a finite number"},
      {"origin: [0, 0, 0x10]\n",
       "lab.txt:1: 'origin' value 3 '0x10' is not a finite number"},
      {"origin: [0, 0, 1.5m]\n",
       "lab.txt:1: 'origin' value 3 '1.5m' is not a finite number"},
      {"origin: [0, 0, \xC2\xB5]\n",
       "lab.txt:1: 'origin' value 3 '\\xC2\\xB5' is not a finite number"},
      {"thermal_intrinsic: [1, 2, 3, 4]\n# again\nthermal_intrinsic: [1, 2, 3, "
       "4]\n",
       "lab.txt:3: 'thermal_intrinsic' given again (first on line 1)"},
  };
  for (const Case& c : cases) EXPECT_EQ(TextFails(c.content), c.error);
}

TEST(ParseLabText, RefusesMoreThanOneMebibyte) {
  const std::string line = "origin: [1, 2, 3]\n";
  std::string content = line + std::string((1 << 20) - line.size(), '\n');
  ASSERT_EQ(content.size(), size_t{1} << 20);
  EXPECT_EQ(TextOk(content).size(), 1u);
  content += '\n';
  EXPECT_EQ(TextFails(content),
            "lab.txt: 1048577 bytes, more than the 1 MiB a lab text file may "
            "have");
}

TEST(ParseLabIntrinsics, Refusals) {
  struct Case {
    std::string content;
    std::string error;
  };
  const std::vector<Case> cases = {
      {"",
       "intrinsic.txt: no 'rgb_intrinsic', 'thermal_intrinsic' or "
       "'intrinsic' line"},
      {"# nothing\nimage_size: [640, 480]\n",
       "intrinsic.txt: no 'rgb_intrinsic', 'thermal_intrinsic' or 'intrinsic' "
       "line"},
      {"thermal_distortion: [0, 0, 0, 0, 0]\n",
       "intrinsic.txt: no 'thermal_intrinsic' line (for 'thermal_distortion' "
       "on line 1)"},
      {"rgb_intrinsic: [612.71576, 612.72723, 323.80862]\n",
       "intrinsic.txt:1: 'rgb_intrinsic' has 3 values, expected 4 (fx, fy, "
       "cx, cy)"},
      {"\nintrinsic: [612.7]\n",
       "intrinsic.txt:2: 'intrinsic' has 1 value, expected 4 (fx, fy, cx, cy)"},
      {"rgb_intrinsic: [-612.7, 612.7, 323.8, 238.4]\n",
       "intrinsic.txt:1: 'fx' must be positive, found -612.7"},
      {"rgb_intrinsic: [612.7, 0, 323.8, 238.4]\n",
       "intrinsic.txt:1: 'fy' must be positive, found 0"},
      {"thermal_intrinsic: [700, 700, 320, 240]\n"
       "thermal_distortion: [0, 0, 0, 0]\n",
       "intrinsic.txt:2: 'thermal_distortion' has 4 values, expected 5 (k1, "
       "k2, p1, p2, k3)"},
      {"rgb_intrinsic: [700, 700, 320, 240]\n"
       "thermal_intrinsic: [700, 700, 320, 240]\n",
       "intrinsic.txt:2: 'thermal_intrinsic' given with 'rgb_intrinsic' (line "
       "1): expected only one intrinsic key"},
      {"intrinsic: [700, 700, 320, 240]\n"
       "rgb_intrinsic: [700, 700, 320, 240]\n",
       "intrinsic.txt:2: 'rgb_intrinsic' given with 'intrinsic' (line 1): "
       "expected only one intrinsic key"},
      {"rgb_intrinsic: [700, 700, 320, 240]\n"
       "thermal_distortion: [0, 0, 0, 0, 0]\n",
       "intrinsic.txt:2: 'thermal_distortion' does not go with "
       "'rgb_intrinsic' (line 1)"},
      {"rgb_intrinsic: [700, 700, 320, nan]\n",
       "intrinsic.txt:1: 'rgb_intrinsic' value 4 'nan' is not a finite number"},
  };
  for (const Case& c : cases) EXPECT_EQ(IntrinsicsFail(c.content), c.error);
}

TEST(ParseLabCameraModel, Refusals) {
  const std::string intrinsic = "intrinsic: [700, 700, 320, 240]\n";
  const std::string distortion = "distortion: [0, 0, 0, 0, 0]\n";
  const std::string quaternion = "quaternion: [0, 0, 0, 1]\n";
  const std::string origin = "origin: [0, 0, 0]\n";
  struct Case {
    std::string content;
    std::string error;
  };
  const std::vector<Case> cases = {
      {distortion + quaternion + origin,
       "camera_model.txt: no 'intrinsic' line"},
      {intrinsic + quaternion + origin,
       "camera_model.txt: no 'distortion' line"},
      {intrinsic + distortion + origin,
       "camera_model.txt: no 'quaternion' line"},
      {intrinsic + distortion + quaternion,
       "camera_model.txt: no 'origin' line"},
      {intrinsic + distortion + quaternion + "origin: [0, 0]\n",
       "camera_model.txt:4: 'origin' has 2 values, expected 3 (x, y, z)"},
      {intrinsic + distortion + "quaternion: [0, 0, 1]\n" + origin,
       "camera_model.txt:3: 'quaternion' has 3 values, expected 4 (qx, qy, "
       "qz, qw)"},
      {intrinsic + "distortion: [0, 0, 0, 0, 0, 0]\n" + quaternion + origin,
       "camera_model.txt:2: 'distortion' has 6 values, expected 5 (k1, k2, "
       "p1, p2, k3)"},
      {"intrinsic: [700, -1, 320, 240]\n" + distortion + quaternion + origin,
       "camera_model.txt:1: 'fy' must be positive, found -1"},
      {intrinsic + distortion + "quaternion: [0, 0, 0, 0.5]\n" + origin,
       "camera_model.txt:3: 'quaternion' has norm 0.5, expected a unit "
       "quaternion (within [0.9, 1.1])"},
      {intrinsic + distortion + "quaternion: [0, 0, 0, 0]\n" + origin,
       "camera_model.txt:3: 'quaternion' has norm 0, expected a unit "
       "quaternion (within [0.9, 1.1])"},
      {intrinsic + distortion + "quaternion: [1e300, 1e300, 0, 0]\n" + origin,
       "camera_model.txt:3: 'quaternion' has norm 1.4142135623730952e+300, "
       "expected a unit quaternion (within [0.9, 1.1])"},
      {intrinsic + distortion + quaternion + "origin: [0, -1e308, 0]\n",
       "camera_model.txt:4: 'origin' y -1e+308 m is beyond the 1e6 m a "
       "coordinate may have"},
      {intrinsic + distortion + quaternion + origin + quaternion,
       "camera_model.txt:5: 'quaternion' given again (first on line 3)"},
  };
  for (const Case& c : cases) EXPECT_EQ(ModelFails(c.content), c.error);
}

// ---- writer contracts
// ---------------------------------------------------------

TEST(LabTextWritersDeathTest, RefuseWhatTheLabCannotRead) {
  LabIntrinsics intrinsics;
  intrinsics.intrinsic = {700, 700, 320, 240};
  EXPECT_DEATH(LabIntrinsicsToText("depth", intrinsics), "prefix must be");
  intrinsics.intrinsic[2] = std::nan("");
  EXPECT_DEATH(LabIntrinsicsToText("rgb", intrinsics), "not finite");
  LabCameraModel model = FixedModel();
  model.thermal_from_rgb.translation.x() = INFINITY;
  EXPECT_DEATH(LabCameraModelToText(model), "not finite");
  model = FixedModel();
  model.thermal_from_rgb.rotation.coeffs().setZero();
  EXPECT_DEATH(LabCameraModelToText(model), "zero norm");
}

}  // namespace
}  // namespace calib
