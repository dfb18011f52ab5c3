#include "core/io/transform_yaml.h"

#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"

#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <system_error>

namespace calib {
namespace {

constexpr int kSchemaVersion = 1;
constexpr char kSchemaVersionKey[] = "schema_version";
constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kMetresToMm = 1000.0;
// Quaternions and matrices printed with 6 decimals are still rotations at this
// tolerance.
constexpr double kRotationTolerance = 1e-5;
// `matrix` and `quaternion` + `translation` written by us agree to rounding; a
// hand edit of one of them without the other shows as a much larger difference.
constexpr double kConsistencyTolerance = 1e-6;
// A covariance written by us is exactly symmetric; this allows for hand-rounded
// values.
constexpr double kSymmetryTolerance = 1e-6;
// |q|^2 - 1 of a quaternion normalized in double precision is a few ulps.
constexpr double kUnitToRounding = 8.0 * std::numeric_limits<double>::epsilon();
// `matrix` holds scale * R: a scale near the subnormal range would lose R's
// digits there.
constexpr double kMinScale = 1e-100;
constexpr double kMaxScale = 1e100;

template <typename Vector>
void EmitVector(const Vector& values, YAML::Emitter* out) {
  *out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < values.size(); ++i) *out << FormatDouble(values[i]);
  *out << YAML::EndSeq;
}

template <typename Matrix>
void EmitMatrix(const Matrix& matrix, YAML::Emitter* out) {
  *out << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < matrix.rows(); ++r) {
    *out << YAML::BeginSeq;
    for (int c = 0; c < matrix.cols(); ++c) *out << FormatDouble(matrix(r, c));
    *out << YAML::EndSeq;
  }
  *out << YAML::EndSeq;
}

// Reads the records of one document, turning every problem into a message that
// names the file, the line when known, and the key.
class RecordReader : public YamlNodeReader {
 public:
  RecordReader(const std::string& path, std::string* error)
      : YamlNodeReader(path, error) {}

  bool ReadDocument(const YAML::Node& root,
                    std::vector<TransformRecord>* records) {
    if (!root.IsDefined() || root.IsNull()) {
      return FailFile(
          "empty document; expected 'schema_version: 1' and transform records");
    }
    if (!root.IsMap()) {
      return Fail(root, "", "the document must be a map of transform records");
    }
    std::vector<TransformRecord> parsed;
    std::set<std::string> names;
    for (YAML::const_iterator it = root.begin(); it != root.end(); ++it) {
      // Copies: yaml-cpp's iterator hands out a proxy, so references into
      // `it->` dangle.
      const YAML::Node key = it->first;
      const YAML::Node value = it->second;
      if (!key.IsScalar() || key.Scalar().empty()) {
        return Fail(key, "", "every top-level key must be a non-empty name");
      }
      const std::string& name = key.Scalar();
      if (!IsValidUtf8(name))
        return Fail(key, "", "a top-level key is not UTF-8 text");
      if (!names.insert(name).second) return Fail(key, name, "appears twice");
      if (name == kSchemaVersionKey) {
        if (!value.IsScalar() ||
            value.Scalar() != std::to_string(kSchemaVersion)) {
          return Fail(value,
                      name,
                      "is not supported (this reader knows " +
                          std::to_string(kSchemaVersion) + ")");
        }
        continue;
      }
      TransformRecord record;
      if (!ReadRecord(name, value, &record)) return false;
      parsed.push_back(std::move(record));
    }
    *records = std::move(parsed);
    return true;
  }

 private:
  bool ReadRecord(const std::string& name,
                  const YAML::Node& node,
                  TransformRecord* record) {
    if (!node.IsMap())
      return Fail(node, name, "must be a map (description, matrix, ...)");
    record->name = name;

    const YAML::Node description = node["description"];
    if (description.IsDefined() && !description.IsNull()) {
      if (!description.IsScalar())
        return Fail(description, name + ".description", "must be text");
      if (!IsValidUtf8(description.Scalar())) {
        return Fail(description, name + ".description", "is not UTF-8 text");
      }
      record->description = description.Scalar();
    }

    const YAML::Node scale = node["scale"];
    if (scale.IsDefined()) {
      if (!ReadNumber(scale, name + ".scale", &record->scale)) return false;
      if (!(record->scale >= kMinScale && record->scale <= kMaxScale)) {
        return Fail(scale, name + ".scale", "must be in [1e-100, 1e100]");
      }
    }
    const YAML::Node scale_variance = node["scale_variance"];
    if (scale_variance.IsDefined()) {
      double variance = 0.0;
      if (!ReadNumber(scale_variance, name + ".scale_variance", &variance))
        return false;
      if (variance < 0.0) {
        return Fail(
            scale_variance, name + ".scale_variance", "must not be negative");
      }
      record->scale_variance = variance;
    }

    const YAML::Node matrix_node = node["matrix"];
    const YAML::Node quaternion_node = node["quaternion"];
    const YAML::Node translation_node = node["translation"];
    const bool has_matrix = matrix_node.IsDefined();
    const bool has_quaternion = quaternion_node.IsDefined();
    const bool has_translation = translation_node.IsDefined();
    if (has_quaternion != has_translation) {
      return Fail(node,
                  name + (has_quaternion ? ".translation" : ".quaternion"),
                  "is missing (quaternion and translation go together)");
    }
    if (!has_matrix && !has_quaternion) {
      return Fail(node,
                  name + ".matrix",
                  "is missing (nor are quaternion and translation given)");
    }

    Rigid3 from_matrix;
    if (has_matrix) {
      Eigen::Matrix4d matrix;
      if (!ReadMatrix(matrix_node, name + ".matrix", &matrix)) return false;
      matrix.topLeftCorner<3, 3>() /= record->scale;
      if (!Rigid3FromMatrix4(matrix, &from_matrix, kRotationTolerance)) {
        return Fail(matrix_node,
                    name + ".matrix",
                    "is not [s*R t; 0 0 0 1] with R a rotation and s the "
                    "record's scale");
      }
      const std::string range_error =
          CoordinateRangeError("translation", from_matrix.translation.data());
      if (!range_error.empty())
        return Fail(matrix_node, name + ".matrix", range_error);
      record->transform = from_matrix;
    }
    if (has_quaternion) {
      Eigen::Vector4d xyzw;
      Eigen::Vector3d translation;
      if (!ReadVector(quaternion_node, name + ".quaternion", &xyzw) ||
          !ReadVector(translation_node, name + ".translation", &translation)) {
        return false;
      }
      if (!(std::abs(xyzw.norm() - 1.0) <= kRotationTolerance)) {
        return Fail(quaternion_node,
                    name + ".quaternion",
                    "is not a unit quaternion [qx, qy, qz, qw] (norm " +
                        FormatDouble(xyzw.norm()) + ", not 1 within 1e-5)");
      }
      const std::string range_error =
          CoordinateRangeError("translation", translation.data());
      if (!range_error.empty())
        return Fail(translation_node, name + ".translation", range_error);
      const Eigen::Quaterniond rotation(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
      record->transform = Rigid3(rotation, translation);
      // Normalizing is not idempotent in floating point; a quaternion that is
      // already unit to rounding (all that we write) is kept as written, so a
      // round trip is exact.
      if (std::abs(xyzw.squaredNorm() - 1.0) <= kUnitToRounding) {
        record->transform.rotation = rotation;
      }
      if (has_matrix) {
        const double angle = RotationAngleBetween(record->transform.rotation,
                                                  from_matrix.rotation);
        const double offset =
            (record->transform.translation - from_matrix.translation).norm();
        if (angle > kConsistencyTolerance ||
            offset > kConsistencyTolerance * (1.0 + translation.norm())) {
          return Fail(matrix_node,
                      name + ".matrix",
                      "disagrees with quaternion and translation");
        }
      }
    }

    const YAML::Node covariance_node = node["covariance"];
    if (covariance_node.IsDefined()) {
      Eigen::Matrix<double, 6, 6> covariance;
      if (!ReadMatrix(covariance_node, name + ".covariance", &covariance))
        return false;
      const double largest = covariance.cwiseAbs().maxCoeff();
      if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() >
          kSymmetryTolerance * largest) {
        return Fail(covariance_node, name + ".covariance", "is not symmetric");
      }
      if ((covariance.diagonal().array() < 0.0).any()) {
        return Fail(
            covariance_node, name + ".covariance", "has a negative variance");
      }
      record->covariance = covariance;
    }
    // sigma_rotation_deg and sigma_translation_mm are derived from the
    // covariance, and other keys are for other readers: neither is read.
    return true;
  }

  template <int kSize>
  bool ReadVector(const YAML::Node& node,
                  const std::string& key,
                  Eigen::Matrix<double, kSize, 1>* vector) {
    const std::string expected =
        "must be a list of " + std::to_string(kSize) + " numbers";
    if (!node.IsSequence() || static_cast<int>(node.size()) != kSize) {
      return Fail(node, key, expected);
    }
    for (int i = 0; i < kSize; ++i) {
      if (!ReadNumber(
              node[i], key + "[" + std::to_string(i) + "]", &(*vector)[i]))
        return false;
    }
    return true;
  }

  template <int kRows, int kCols>
  bool ReadMatrix(const YAML::Node& node,
                  const std::string& key,
                  Eigen::Matrix<double, kRows, kCols>* matrix) {
    const std::string expected = "must be " + std::to_string(kRows) +
                                 " lists of " + std::to_string(kCols) +
                                 " numbers";
    if (!node.IsSequence() || static_cast<int>(node.size()) != kRows) {
      return Fail(node, key, expected);
    }
    for (int r = 0; r < kRows; ++r) {
      const YAML::Node row = node[r];
      const std::string row_key = key + "[" + std::to_string(r) + "]";
      if (!row.IsSequence() || static_cast<int>(row.size()) != kCols) {
        return Fail(row, row_key, expected);
      }
      for (int c = 0; c < kCols; ++c) {
        if (!ReadNumber(row[c],
                        row_key + "[" + std::to_string(c) + "]",
                        &(*matrix)(r, c))) {
          return false;
        }
      }
    }
    return true;
  }

  bool FailFile(const std::string& what) {
    *error_ = path_ + ": " + what;
    return false;
  }
};

}  // namespace

std::string TransformRecordsToYaml(
    const std::vector<TransformRecord>& records) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << kSchemaVersionKey << YAML::Value << kSchemaVersion;
  std::set<std::string> names;
  for (const TransformRecord& record : records) {
    CHECK(!record.name.empty()) << "a transform record needs a name";
    CHECK_NE(record.name, kSchemaVersionKey) << "reserved key";
    CHECK(names.insert(record.name).second)
        << "two records named " << record.name;

    Eigen::Matrix4d matrix = record.transform.ToMatrix4();
    matrix.topLeftCorner<3, 3>() *= record.scale;
    const Eigen::Quaterniond& q = record.transform.rotation;

    out << YAML::Key << record.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "description" << YAML::Value << YAML::DoubleQuoted
        << record.description;
    out << YAML::Key << "matrix" << YAML::Value;
    EmitMatrix(matrix, &out);
    out << YAML::Key << "quaternion" << YAML::Value;
    EmitVector(Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()), &out);
    out << YAML::Key << "translation" << YAML::Value;
    EmitVector(record.transform.translation, &out);
    if (record.scale != 1.0 || record.scale_variance.has_value()) {
      out << YAML::Key << "scale" << YAML::Value << FormatDouble(record.scale);
    }
    if (record.scale_variance.has_value()) {
      out << YAML::Key << "scale_variance" << YAML::Value
          << FormatDouble(*record.scale_variance);
    }
    if (record.covariance.has_value()) {
      const Eigen::Matrix<double, 6, 1> variances =
          record.covariance->diagonal();
      out << YAML::Key << "covariance" << YAML::Value;
      EmitMatrix(*record.covariance, &out);
      out << YAML::Key << "sigma_rotation_deg" << YAML::Value;
      EmitVector(
          Eigen::Vector3d(variances.head<3>().array().sqrt() * kRadToDeg),
          &out);
      out << YAML::Key << "sigma_translation_mm" << YAML::Value;
      EmitVector(
          Eigen::Vector3d(variances.tail<3>().array().sqrt() * kMetresToMm),
          &out);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  CHECK(out.good()) << "yaml-cpp emitter: " << out.GetLastError();
  return std::string(out.c_str()) + "\n";
}

bool TransformRecordsFromYaml(const std::string& yaml_text,
                              const std::string& path,
                              std::vector<TransformRecord>* records,
                              std::string* error) {
  CHECK(records != nullptr);
  CHECK(error != nullptr);
  return ReadYamlDocument(
      yaml_text,
      path,
      [&](const YAML::Node& root) {
        return RecordReader(path, error).ReadDocument(root, records);
      },
      error);
}

}  // namespace calib
