#include "core/io/transform_yaml.h"

#include "core/io/text_parsing.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// The writer prints the shortest text that reads back as the same double: no
// loss at all.
constexpr double kExact = 0.0;
// Conversions deg <-> rad and m <-> mm cost a few ulps.
constexpr double kUnitConversionTol = 1e-12;

TransformRecord MakeRecord() {
  TransformRecord record;
  record.name = "robot_from_camera";
  record.description = "p_in_robot = robot_from_camera * p_in_camera";
  record.transform =
      Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(
                 0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized())),
             Eigen::Vector3d(0.1, -0.25, 1.0 / 3.0));
  return record;
}

Eigen::Matrix<double, 6, 6> MakeCovariance() {
  Eigen::Matrix<double, 6, 6> a;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) a(r, c) = 1e-3 * std::sin(1.0 + r * 6 + c);
  }
  return a * a.transpose() + 1e-8 * Eigen::Matrix<double, 6, 6>::Identity();
}

std::vector<TransformRecord> ReadOk(const std::string& yaml) {
  std::vector<TransformRecord> records;
  std::string error;
  EXPECT_TRUE(TransformRecordsFromYaml(yaml, "handeye.yaml", &records, &error))
      << error;
  return records;
}

std::string ReadFails(const std::string& yaml) {
  std::vector<TransformRecord> records;
  std::string error;
  EXPECT_FALSE(TransformRecordsFromYaml(yaml, "handeye.yaml", &records, &error))
      << yaml;
  EXPECT_TRUE(records.empty());
  return error;
}

std::vector<double> Numbers(const YAML::Node& sequence) {
  std::vector<double> values;
  for (const YAML::Node& value : sequence) {
    double number = 0.0;
    EXPECT_TRUE(ParseFiniteDouble(value.Scalar(), &number)) << value.Scalar();
    values.push_back(number);
  }
  return values;
}

TEST(TransformRecordsToYaml, LayoutOfARigidRecord) {
  const std::string yaml = TransformRecordsToYaml({MakeRecord()});
  EXPECT_THAT(yaml, StartsWith("schema_version: 1\nrobot_from_camera:\n"));
  EXPECT_THAT(
      yaml,
      HasSubstr(
          "  description: \"p_in_robot = robot_from_camera * p_in_camera\"\n"));
  EXPECT_THAT(yaml,
              HasSubstr("  translation: [0.1, -0.25, 0.3333333333333333]\n"));
  EXPECT_THAT(yaml, HasSubstr(", [0, 0, 0, 1]]\n"));
  EXPECT_THAT(yaml, ::testing::Not(HasSubstr("scale")));
  EXPECT_THAT(yaml, ::testing::Not(HasSubstr("covariance")));
  EXPECT_THAT(yaml, ::testing::Not(HasSubstr("sigma")));

  const YAML::Node root = YAML::Load(yaml);
  const YAML::Node record = root["robot_from_camera"];
  ASSERT_TRUE(record.IsMap());
  const std::vector<std::string> keys = {
      "description", "matrix", "quaternion", "translation"};
  std::vector<std::string> found;
  for (const auto& entry : record) found.push_back(entry.first.Scalar());
  EXPECT_EQ(found, keys);
  ASSERT_EQ(record["matrix"].size(), 4u);
  const Eigen::Matrix4d expected = MakeRecord().transform.ToMatrix4();
  for (int r = 0; r < 4; ++r) {
    const std::vector<double> row = Numbers(record["matrix"][r]);
    ASSERT_EQ(row.size(), 4u);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(row[c], expected(r, c), kExact);
  }
  const Eigen::Quaterniond& q = MakeRecord().transform.rotation;
  EXPECT_EQ(Numbers(record["quaternion"]),
            (std::vector<double>{q.x(), q.y(), q.z(), q.w()}));
}

TEST(TransformRecordsToYaml, SigmasFromCovarianceDiagonal) {
  TransformRecord record = MakeRecord();
  record.covariance = MakeCovariance();
  const YAML::Node root = YAML::Load(TransformRecordsToYaml({record}));
  const YAML::Node node = root["robot_from_camera"];
  const std::vector<double> sigma_rotation_deg =
      Numbers(node["sigma_rotation_deg"]);
  const std::vector<double> sigma_translation_mm =
      Numbers(node["sigma_translation_mm"]);
  ASSERT_EQ(sigma_rotation_deg.size(), 3u);
  ASSERT_EQ(sigma_translation_mm.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const double expected_deg =
        std::sqrt((*record.covariance)(i, i)) * 180.0 / M_PI;
    const double expected_mm =
        std::sqrt((*record.covariance)(i + 3, i + 3)) * 1000.0;
    EXPECT_NEAR(
        sigma_rotation_deg[i], expected_deg, kUnitConversionTol * expected_deg);
    EXPECT_NEAR(
        sigma_translation_mm[i], expected_mm, kUnitConversionTol * expected_mm);
  }
  ASSERT_EQ(node["covariance"].size(), 6u);
  for (int r = 0; r < 6; ++r) {
    const std::vector<double> row = Numbers(node["covariance"][r]);
    ASSERT_EQ(row.size(), 6u);
    for (int c = 0; c < 6; ++c)
      EXPECT_NEAR(row[c], (*record.covariance)(r, c), kExact);
  }
}

TEST(TransformRecordsToYaml, ScientificNumbersKeepADecimalPoint) {
  TransformRecord record;
  record.name = "a_from_b";
  record.transform.translation = Eigen::Vector3d(1e-5, 2e22, -3e-300);
  const std::string yaml = TransformRecordsToYaml({record});
  EXPECT_THAT(yaml, HasSubstr("translation: [1.0e-05, 2.0e+22, -3.0e-300]"));
}

TEST(TransformRecordsToYaml, EmptyListIsSchemaVersionOnly) {
  const std::string yaml = TransformRecordsToYaml({});
  EXPECT_EQ(yaml, "schema_version: 1\n");
  EXPECT_TRUE(ReadOk(yaml).empty());
}

TEST(TransformRecordsFromYaml, RoundTripIsExact) {
  TransformRecord rigid = MakeRecord();
  rigid.covariance = MakeCovariance();
  TransformRecord similarity;
  similarity.name = "map_from_odom";
  similarity.description = "with: colons, \"quotes\" and\nnewline";
  similarity.transform = Rigid3(Eigen::Quaterniond(-0.2, 0.4, 0.8, -0.4),
                                Eigen::Vector3d(1, 2, 3));
  similarity.scale = 0.987654321;
  similarity.scale_variance = 2.5e-7;
  TransformRecord unit_scale_with_variance;
  unit_scale_with_variance.name = "x_from_y";
  unit_scale_with_variance.scale_variance = 0.0;

  const std::vector<TransformRecord> written = {
      rigid, similarity, unit_scale_with_variance};
  const std::vector<TransformRecord> read =
      ReadOk(TransformRecordsToYaml(written));
  ASSERT_EQ(read.size(), written.size());
  for (size_t i = 0; i < read.size(); ++i) {
    SCOPED_TRACE(written[i].name);
    EXPECT_EQ(read[i].name, written[i].name);
    EXPECT_EQ(read[i].description, written[i].description);
    EXPECT_EQ(read[i].transform.rotation.coeffs(),
              written[i].transform.rotation.coeffs());
    EXPECT_EQ(read[i].transform.translation, written[i].transform.translation);
    EXPECT_EQ(read[i].scale, written[i].scale);
    EXPECT_EQ(read[i].scale_variance, written[i].scale_variance);
    ASSERT_EQ(read[i].covariance.has_value(),
              written[i].covariance.has_value());
    if (read[i].covariance) {
      EXPECT_EQ(*read[i].covariance, *written[i].covariance);
    }
  }
}

TEST(TransformRecordsFromYaml, MatrixOnly) {
  const std::vector<TransformRecord> records = ReadOk(
      "a_from_b:\n"
      "  matrix: [[0, -1, 0, 0.5], [1, 0, 0, 0], [0, 0, 1, -2], [0, 0, 0, "
      "1]]\n");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].name, "a_from_b");
  EXPECT_NEAR(RotationAngleBetween(records[0].transform.rotation,
                                   Eigen::Quaterniond(Eigen::AngleAxisd(
                                       M_PI / 2, Eigen::Vector3d::UnitZ()))),
              0.0,
              kUnitConversionTol);
  EXPECT_EQ(records[0].transform.translation, Eigen::Vector3d(0.5, 0, -2));
  EXPECT_EQ(records[0].scale, 1.0);
}

TEST(TransformRecordsFromYaml, MatrixWithScale) {
  const std::vector<TransformRecord> records = ReadOk(
      "a_from_b:\n"
      "  matrix: [[2, 0, 0, 1], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]\n"
      "  scale: 2\n");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].scale, 2.0);
  EXPECT_NEAR(records[0].transform.RotationVector().norm(), 0.0, kExact);
}

TEST(TransformRecordsFromYaml, QuaternionAndTranslationOnly) {
  const std::vector<TransformRecord> records = ReadOk(
      "schema_version: 1\n"
      "a_from_b: {quaternion: [0, 0, 0, 1], translation: [1, 2, 3]}\n");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].transform.translation, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(records[0].description.empty());
}

TEST(TransformRecordsFromYaml, MalformedYamlNamesFileAndLine) {
  const std::string error = ReadFails("a_from_b:\n  matrix: [[1, 0\n");
  EXPECT_THAT(error, StartsWith("handeye.yaml:"));
  EXPECT_THAT(error, HasSubstr("malformed YAML"));
}

TEST(TransformRecordsFromYaml, EmptyDocumentIsAnError) {
  EXPECT_THAT(ReadFails(""), StartsWith("handeye.yaml: empty document"));
  EXPECT_THAT(ReadFails("# only a comment\n"),
              StartsWith("handeye.yaml: empty document"));
}

TEST(TransformRecordsFromYaml, TopLevelMustBeAMap) {
  EXPECT_THAT(ReadFails("[1, 2, 3]\n"), HasSubstr("must be a map"));
  EXPECT_THAT(ReadFails("just text\n"), HasSubstr("must be a map"));
}

TEST(TransformRecordsFromYaml, UnsupportedSchemaVersion) {
  EXPECT_THAT(ReadFails("schema_version: 2\n"),
              HasSubstr("'schema_version' is not supported"));
}

TEST(TransformRecordsFromYaml, DuplicateNames) {
  const std::string record =
      "a_from_b: {quaternion: [0, 0, 0, 1], translation: [1, 2, 3]}\n";
  EXPECT_THAT(ReadFails(record + record),
              HasSubstr("handeye.yaml:2: 'a_from_b' appears twice"));
}

TEST(TransformRecordsFromYaml, RecordMustBeAMap) {
  EXPECT_THAT(ReadFails("a_from_b: 3\n"),
              HasSubstr("'a_from_b' must be a map"));
}

TEST(TransformRecordsFromYaml, MissingTransform) {
  EXPECT_THAT(ReadFails("a_from_b: {description: x}\n"),
              HasSubstr("'a_from_b.matrix' is missing"));
  EXPECT_THAT(ReadFails("a_from_b: {quaternion: [0, 0, 0, 1]}\n"),
              HasSubstr("'a_from_b.translation' is missing"));
  EXPECT_THAT(ReadFails("a_from_b: {translation: [0, 0, 0]}\n"),
              HasSubstr("'a_from_b.quaternion' is missing"));
}

TEST(TransformRecordsFromYaml, WrongSizes) {
  EXPECT_THAT(
      ReadFails("a_from_b: {quaternion: [0, 0, 1], translation: [0, 0, 0]}\n"),
      HasSubstr("'a_from_b.quaternion' must be a list of 4 numbers"));
  EXPECT_THAT(
      ReadFails(
          "a_from_b: {matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]}\n"),
      HasSubstr("'a_from_b.matrix' must be 4 lists of 4 numbers"));
  EXPECT_THAT(
      ReadFails("a_from_b: {matrix: [[1, 0, 0, 0], [0, 1, 0], [0, 0, 1, 0], "
                "[0, 0, 0, 1]]}\n"),
      HasSubstr("'a_from_b.matrix[1]' must be 4 lists of 4 numbers"));
}

TEST(TransformRecordsFromYaml, TextMustBeUtf8) {
  const std::string transform =
      "quaternion: [0, 0, 0, 1], translation: [0, 0, 0]";
  EXPECT_THAT(
      ReadFails("a_from_b: {description: \"caf\xE9\", " + transform + "}\n"),
      HasSubstr("'a_from_b.description' is not UTF-8 text"));
  EXPECT_THAT(ReadFails("a_\xC0\xAF: {" + transform + "}\n"),
              HasSubstr("a top-level key is not UTF-8 text"));
  const std::vector<TransformRecord> records = ReadOk(
      "a_from_b: {description: \"caf\xC3\xA9 \xE2\x86\x92 "
      "\xF0\x9F\x93\xB7\", " +
      transform + "}\n");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].description,
            "caf\xC3\xA9 \xE2\x86\x92 \xF0\x9F\x93\xB7");
  EXPECT_EQ(ReadOk(TransformRecordsToYaml(records))[0].description,
            records[0].description);
}

TEST(TransformRecordsFromYaml, NotFiniteOrNotANumber) {
  EXPECT_THAT(
      ReadFails(
          "a_from_b: {quaternion: [0, 0, 0, 1], translation: [0, .nan, 0]}\n"),
      HasSubstr("'a_from_b.translation[1]' '.nan' is not a finite number"));
  EXPECT_THAT(
      ReadFails(
          "a_from_b: {quaternion: [0, 0, 0, 1], translation: [0, 0, .inf]}\n"),
      HasSubstr("'a_from_b.translation[2]' '.inf' is not a finite number"));
  EXPECT_THAT(
      ReadFails(
          "a_from_b: {quaternion: [0, 0, 0, x], translation: [0, 0, 0]}\n"),
      HasSubstr("'a_from_b.quaternion[3]' 'x' is not a finite number"));
  EXPECT_THAT(
      ReadFails(
          "a_from_b: {quaternion: [0, 0, 0, [1]], translation: [0, 0, 0]}\n"),
      HasSubstr("'a_from_b.quaternion[3]' must be a number"));
}

TEST(TransformRecordsFromYaml, TranslationBeyondOneMillionMetres) {
  EXPECT_THAT(
      ReadFails("a_from_b: {quaternion: [0, 0, 0, 1], translation: [0, 1e308, "
                "0]}\n"),
      HasSubstr("'a_from_b.translation' translation y 1e+308 m is beyond the "
                "1e6 m a coordinate may have"));
  EXPECT_THAT(ReadFails("a_from_b:\n  matrix: [[1, 0, 0, -3e6], [0, 1, 0, 0], "
                        "[0, 0, 1, 0], [0, 0, 0, 1]]\n"),
              HasSubstr("'a_from_b.matrix' translation x -3e+06 m is beyond"));
  // At the limit: accepted.
  const std::vector<TransformRecord> records = ReadOk(
      "a_from_b: {quaternion: [0, 0, 0, 1], translation: [1e6, 0, -1e6]}\n");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].transform.translation, Eigen::Vector3d(1e6, 0, -1e6));
}

TEST(TransformRecordsFromYaml, NotARotation) {
  EXPECT_THAT(
      ReadFails(
          "a_from_b: {quaternion: [0, 0, 0, 2], translation: [0, 0, 0]}\n"),
      HasSubstr("'a_from_b.quaternion' is not a unit quaternion"));
  EXPECT_THAT(
      ReadFails("a_from_b:\n  matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, "
                "0], [0, 0, 0, 1]]\n"),
      HasSubstr("handeye.yaml:2: 'a_from_b.matrix' is not [s*R t; 0 0 0 1]"));
  EXPECT_THAT(
      ReadFails("a_from_b: {matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], "
                "[0, 0, 1, 1]]}\n"),
      HasSubstr("'a_from_b.matrix' is not"));
}

TEST(TransformRecordsFromYaml, MatrixDisagreesWithQuaternion) {
  EXPECT_THAT(
      ReadFails(
          "a_from_b:\n"
          "  matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n"
          "  quaternion: [0, 0, 0, 1]\n"
          "  translation: [0.1, 0, 0]\n"),
      HasSubstr("'a_from_b.matrix' disagrees with quaternion and translation"));
}

TEST(TransformRecordsFromYaml, BadScale) {
  const std::string transform =
      "quaternion: [0, 0, 0, 1], translation: [0, 0, 0]";
  EXPECT_THAT(ReadFails("a_from_b: {" + transform + ", scale: 0}\n"),
              HasSubstr("'a_from_b.scale' must be in [1e-100, 1e100]"));
  EXPECT_THAT(ReadFails("a_from_b: {" + transform + ", scale: 1e-300}\n"),
              HasSubstr("'a_from_b.scale' must be in [1e-100, 1e100]"));
  EXPECT_THAT(ReadFails("a_from_b: {" + transform + ", scale_variance: -1}\n"),
              HasSubstr("'a_from_b.scale_variance' must not be negative"));
}

TEST(TransformRecordsFromYaml, BadCovariance) {
  TransformRecord record = MakeRecord();
  Eigen::Matrix<double, 6, 6> covariance = MakeCovariance();
  covariance(0, 5) += 1.0;
  record.covariance = covariance;
  EXPECT_THAT(ReadFails(TransformRecordsToYaml({record})),
              HasSubstr("'robot_from_camera.covariance' is not symmetric"));

  covariance = -Eigen::Matrix<double, 6, 6>::Identity();
  record.covariance = covariance;
  EXPECT_THAT(
      ReadFails(TransformRecordsToYaml({record})),
      HasSubstr("'robot_from_camera.covariance' has a negative variance"));

  record.covariance = Eigen::Matrix<double, 6, 6>::Constant(std::nan(""));
  EXPECT_THAT(ReadFails(TransformRecordsToYaml({record})),
              HasSubstr("'robot_from_camera.covariance[0][0]' '.nan' is not a "
                        "finite number"));
}

}  // namespace
}  // namespace calib
