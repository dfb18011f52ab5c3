#include "core/io/camera_yaml.h"

#include "core/camera/camera_model.h"
#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"

#include <glog/logging.h>
#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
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

constexpr char kImageWidth[] = "image_width";
constexpr char kImageHeight[] = "image_height";
constexpr char kCameraName[] = "camera_name";
constexpr char kCameraMatrix[] = "camera_matrix";
constexpr char kDistortionModel[] = "distortion_model";
constexpr char kDistortionCoefficients[] = "distortion_coefficients";
constexpr char kRectificationMatrix[] = "rectification_matrix";
constexpr char kProjectionMatrix[] = "projection_matrix";
constexpr char kAvgReprojectionError[] = "avg_reprojection_error";
constexpr char kPerViewReprojectionErrors[] = "per_view_reprojection_errors";
// ROS' default when a file names no camera (camera_calibration_parsers).
constexpr char kUnknownCameraName[] = "unknown";
constexpr size_t kMaxCameraNameBytes = 1024;

// A decimal integer token (an optional '+' or '-', digits) that fits an int.
bool ParseInt(std::string_view token, int* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  int parsed = 0;
  const std::from_chars_result result =
      std::from_chars(token.data(), token.data() + token.size(), parsed);
  if (result.ec != std::errc() || result.ptr != token.data() + token.size())
    return false;
  *value = parsed;
  return true;
}

bool AllFinite(const std::vector<double>& values) {
  for (double value : values) {
    if (!std::isfinite(value)) return false;
  }
  return true;
}

// The checks common to both readers, on the values read; names the key.
bool CheckValues(const CameraInfo& info, std::string* key, std::string* what) {
  if (info.image_width <= 0) {
    *key = kImageWidth;
    *what = "must be a positive integer";
    return false;
  }
  if (info.image_height <= 0) {
    *key = kImageHeight;
    *what = "must be a positive integer";
    return false;
  }
  if (!IsValidUtf8(info.camera_name)) {
    *key = kCameraName;
    *what = "is not UTF-8 text";
    return false;
  }
  // cv::FileStorage writes strings as C strings (a NUL ends them) and does not
  // escape the other control characters; its scalars are at most 4096 bytes.
  // Names are short words ("narrow_stereo"), so both files get the same rule.
  if (std::any_of(info.camera_name.begin(), info.camera_name.end(), [](char c) {
        const unsigned char u = static_cast<unsigned char>(c);
        return u < 0x20 || u == 0x7F;
      })) {
    *key = kCameraName;
    *what = "has a control character (tab, newline, NUL, ...)";
    return false;
  }
  if (info.camera_name.size() > kMaxCameraNameBytes) {
    *key = kCameraName;
    *what = "is longer than " + std::to_string(kMaxCameraNameBytes) + " bytes";
    return false;
  }
  const std::optional<int> count =
      NumDistortionCoefficients(info.distortion_model);
  if (!count) {
    *key = kDistortionModel;
    *what = "'" + info.distortion_model + "' is not " + KnownDistortionModels();
    return false;
  }
  if (static_cast<int>(info.distortion_coefficients.size()) != *count) {
    *key = kDistortionCoefficients;
    *what = "has " + std::to_string(info.distortion_coefficients.size()) +
            " values; " + info.distortion_model + " needs " +
            std::to_string(*count);
    return false;
  }
  if (!AllFinite(info.distortion_coefficients)) {
    *key = kDistortionCoefficients;
    *what = "has a NaN or infinite value";
    return false;
  }
  if (!info.camera_matrix.allFinite()) {
    *key = kCameraMatrix;
    *what = "has a NaN or infinite value";
    return false;
  }
  if (!info.rectification_matrix.allFinite()) {
    *key = kRectificationMatrix;
    *what = "has a NaN or infinite value";
    return false;
  }
  if (!info.projection_matrix.allFinite()) {
    *key = kProjectionMatrix;
    *what = "has a NaN or infinite value";
    return false;
  }
  return true;
}

// ---- ROS YAML ---------------------------------------------------------------

void EmitRosMatrix(int rows,
                   int cols,
                   const double* row_major,
                   YAML::Emitter* out) {
  *out << YAML::BeginMap;
  *out << YAML::Key << "rows" << YAML::Value << rows;
  *out << YAML::Key << "cols" << YAML::Value << cols;
  *out << YAML::Key << "data" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < rows * cols; ++i) *out << FormatDouble(row_major[i]);
  *out << YAML::EndSeq;
  *out << YAML::EndMap;
}

template <int kRows, int kCols>
std::vector<double> RowMajor(const Eigen::Matrix<double, kRows, kCols>& m) {
  std::vector<double> values;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) values.push_back(m(r, c));
  }
  return values;
}

// Reads one document, turning every problem into a message that names the
// file, the line when known, and the key.
class RosReader : public YamlNodeReader {
 public:
  RosReader(const std::string& path, std::string* error)
      : YamlNodeReader(path, error) {}

  bool Read(const YAML::Node& root, CameraInfo* info) {
    if (!root.IsDefined() || root.IsNull()) {
      return Fail(YAML::Node(), "", "empty document; expected ROS camera_info");
    }
    if (!root.IsMap()) {
      return Fail(root, "", "the document must be a map of camera_info keys");
    }
    std::set<std::string> keys;
    for (YAML::const_iterator it = root.begin(); it != root.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) return Fail(key, "", "every key must be a name");
      if (!keys.insert(key.Scalar()).second)
        return Fail(key, key.Scalar(), "appears twice");
    }

    CameraInfo parsed;
    if (!ReadImageSize(root, kImageWidth, &parsed.image_width) ||
        !ReadImageSize(root, kImageHeight, &parsed.image_height)) {
      return false;
    }
    const YAML::Node name = root[kCameraName];
    if (!name.IsDefined() || name.IsNull()) {
      parsed.camera_name = kUnknownCameraName;
    } else if (!name.IsScalar()) {
      return Fail(name, kCameraName, "must be text");
    } else {
      parsed.camera_name = name.Scalar();
    }

    std::vector<double> values;
    if (!ReadMatrix(root, kCameraMatrix, 3, 3, &values)) return false;
    parsed.camera_matrix =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
            values.data());
    if (!ReadMatrix(root, kRectificationMatrix, 3, 3, &values)) return false;
    parsed.rectification_matrix =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
            values.data());
    if (!ReadMatrix(root, kProjectionMatrix, 3, 4, &values)) return false;
    parsed.projection_matrix =
        Eigen::Map<const Eigen::Matrix<double, 3, 4, Eigen::RowMajor>>(
            values.data());

    const YAML::Node model = root[kDistortionModel];
    if (!model.IsDefined() || model.IsNull()) {
      // ROS assumes plumb_bob for files from before the key existed.
      parsed.distortion_model = "plumb_bob";
    } else if (!model.IsScalar()) {
      return Fail(model, kDistortionModel, "must be a model name");
    } else {
      parsed.distortion_model = model.Scalar();
    }
    if (!NumDistortionCoefficients(parsed.distortion_model)) {
      return Fail(model,
                  kDistortionModel,
                  "'" + parsed.distortion_model + "' is not " +
                      KnownDistortionModels());
    }
    if (!ReadMatrix(root,
                    kDistortionCoefficients,
                    -1,
                    -1,
                    &parsed.distortion_coefficients)) {
      return false;
    }
    std::string key, what;
    if (!CheckValues(parsed, &key, &what)) return Fail(root[key], key, what);
    *info = std::move(parsed);
    return true;
  }

 private:
  bool ReadImageSize(const YAML::Node& root, const char* key, int* value) {
    const YAML::Node node = root[key];
    if (!node.IsDefined()) return Fail(root, key, "is missing");
    if (!node.IsScalar() || !ParseInt(node.Scalar(), value) || *value <= 0) {
      return Fail(node, key, "must be a positive integer");
    }
    return true;
  }

  bool ReadDimension(const YAML::Node& matrix,
                     const std::string& key,
                     const char* name,
                     int* value) {
    const YAML::Node node = matrix[name];
    const std::string full_key = key + "." + name;
    if (!node.IsDefined()) return Fail(matrix, full_key, "is missing");
    if (!node.IsScalar() || !ParseInt(node.Scalar(), value) || *value <= 0) {
      return Fail(node, full_key, "must be a positive integer");
    }
    return true;
  }

  // A {rows, cols, data} map with rows * cols == data.size(). `rows` and `cols`
  // are the required shape; -1, -1 means a vector (1xN or Nx1).
  bool ReadMatrix(const YAML::Node& root,
                  const char* key,
                  int rows,
                  int cols,
                  std::vector<double>* values) {
    const YAML::Node node = root[key];
    if (!node.IsDefined()) return Fail(root, key, "is missing");
    if (!node.IsMap())
      return Fail(node, key, "must be a map {rows, cols, data}");
    int found_rows = 0;
    int found_cols = 0;
    if (!ReadDimension(node, key, "rows", &found_rows) ||
        !ReadDimension(node, key, "cols", &found_cols)) {
      return false;
    }
    if (rows > 0) {
      if (found_rows != rows || found_cols != cols) {
        return Fail(node,
                    key,
                    "must be " + std::to_string(rows) + "x" +
                        std::to_string(cols) + ", not " +
                        std::to_string(found_rows) + "x" +
                        std::to_string(found_cols));
      }
    } else if (found_rows != 1 && found_cols != 1) {
      return Fail(node,
                  key,
                  "must be 1xN or Nx1, not " + std::to_string(found_rows) +
                      "x" + std::to_string(found_cols));
    }
    const YAML::Node data = node["data"];
    const std::string data_key = std::string(key) + ".data";
    if (!data.IsDefined()) return Fail(node, data_key, "is missing");
    if (!data.IsSequence()) return Fail(data, data_key, "must be a list");
    // rows and cols are positive ints; their product fits in 64 bits.
    const int64_t expected = static_cast<int64_t>(found_rows) * found_cols;
    if (static_cast<int64_t>(data.size()) != expected) {
      return Fail(data,
                  data_key,
                  "has " + std::to_string(data.size()) +
                      " numbers; rows * cols = " + std::to_string(expected));
    }
    std::vector<double> parsed(data.size());
    for (size_t i = 0; i < data.size(); ++i) {
      if (!ReadNumber(
              data[i], data_key + "[" + std::to_string(i) + "]", &parsed[i]))
        return false;
    }
    *values = std::move(parsed);
    return true;
  }
};

// ---- OpenCV FileStorage -----------------------------------------------------

cv::Mat ToMat(const std::vector<double>& values, int rows, int cols) {
  cv::Mat mat(rows, cols, CV_64F);
  for (int i = 0; i < rows * cols; ++i)
    mat.at<double>(i / cols, i % cols) = values[i];
  return mat;
}

class OpenCvReader {
 public:
  OpenCvReader(const std::string& path, std::string* error)
      : path_(path), error_(error) {}

  // Throws cv::Exception from FileStorage; the caller catches.
  bool Read(const cv::FileStorage& storage,
            CameraInfo* info,
            CalibrationQuality* quality) {
    const cv::FileNode root = storage.root();
    if (root.empty() || root.isNone()) {
      return Fail("", "empty document; expected camera_matrix and more");
    }
    if (!root.isMap()) return Fail("", "the document must be a map of keys");

    CameraInfo parsed;
    if (!ReadImageSize(root, kImageWidth, &parsed.image_width) ||
        !ReadImageSize(root, kImageHeight, &parsed.image_height)) {
      return false;
    }
    const cv::FileNode name = root[kCameraName];
    if (!name.empty() && !name.isNone()) {
      if (!name.isString()) return Fail(kCameraName, "must be text");
      parsed.camera_name = name.string();
    } else {
      parsed.camera_name.clear();
    }

    std::vector<double> values;
    int rows = 0, cols = 0;
    if (!ReadMat(root, kCameraMatrix, true, &values, &rows, &cols))
      return false;
    if (rows != 3 || cols != 3) {
      return Fail(kCameraMatrix,
                  "must be 3x3, not " + std::to_string(rows) + "x" +
                      std::to_string(cols));
    }
    parsed.camera_matrix =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
            values.data());
    if (!ReadMat(root,
                 kDistortionCoefficients,
                 true,
                 &parsed.distortion_coefficients,
                 &rows,
                 &cols)) {
      return false;
    }
    if (rows != 1 && cols != 1) {
      return Fail(kDistortionCoefficients,
                  "must be 1xN or Nx1, not " + std::to_string(rows) + "x" +
                      std::to_string(cols));
    }

    const cv::FileNode model = root[kDistortionModel];
    if (!model.empty() && !model.isNone()) {
      if (!model.isString())
        return Fail(kDistortionModel, "must be a model name");
      parsed.distortion_model = model.string();
    } else {
      // OpenCV's own files name no model: the count says which.
      switch (parsed.distortion_coefficients.size()) {
        case 4:
          parsed.distortion_model = "equidistant";
          break;
        case 8:
          parsed.distortion_model = "rational_polynomial";
          break;
        case 5:
          parsed.distortion_model = "plumb_bob";
          break;
        default:
          return Fail(
              kDistortionCoefficients,
              "has " + std::to_string(parsed.distortion_coefficients.size()) +
                  " values and no distortion_model is given; expected "
                  "5 (plumb_bob), 8 (rational_polynomial) or 4 "
                  "(equidistant)");
      }
    }
    parsed.rectification_matrix.setIdentity();
    parsed.projection_matrix = ProjectionFromCameraMatrix(parsed.camera_matrix);
    std::string key, what;
    if (!CheckValues(parsed, &key, &what)) return Fail(key, what);

    CalibrationQuality parsed_quality;
    const cv::FileNode average = root[kAvgReprojectionError];
    if (!average.empty() && !average.isNone()) {
      if (!average.isReal() && !average.isInt())
        return Fail(kAvgReprojectionError, "must be a number");
      const double value = average.real();
      if (!std::isfinite(value) || value < 0.0) {
        return Fail(kAvgReprojectionError, "must be finite and not negative");
      }
      parsed_quality.avg_reprojection_error = value;
    }
    if (!ReadMat(root,
                 kPerViewReprojectionErrors,
                 false,
                 &parsed_quality.per_view_reprojection_errors,
                 &rows,
                 &cols)) {
      return false;
    }
    if (!parsed_quality.per_view_reprojection_errors.empty()) {
      if (rows != 1 && cols != 1) {
        return Fail(kPerViewReprojectionErrors,
                    "must be 1xN or Nx1, not " + std::to_string(rows) + "x" +
                        std::to_string(cols));
      }
      for (double value : parsed_quality.per_view_reprojection_errors) {
        if (value < 0.0) {
          return Fail(kPerViewReprojectionErrors, "has a negative value");
        }
      }
    }
    *info = std::move(parsed);
    if (quality != nullptr) *quality = std::move(parsed_quality);
    return true;
  }

 private:
  bool ReadImageSize(const cv::FileNode& root, const char* key, int* value) {
    const cv::FileNode node = root[key];
    if (node.empty() || node.isNone()) return Fail(key, "is missing");
    if (!node.isInt() || static_cast<int>(node) <= 0) {
      return Fail(key, "must be a positive integer");
    }
    *value = static_cast<int>(node);
    return true;
  }

  // An opencv-matrix of one channel, any depth, read as row-major doubles, all
  // finite. An absent key is an error when `required`, else an empty result.
  bool ReadMat(const cv::FileNode& root,
               const char* key,
               bool required,
               std::vector<double>* values,
               int* rows,
               int* cols) {
    const cv::FileNode node = root[key];
    if (node.empty() || node.isNone()) {
      if (required) return Fail(key, "is missing");
      values->clear();
      return true;
    }
    // cv::read would throw or return an empty Mat on anything else; checking
    // the layout first gives the better message.
    if (!node.isMap() || !node["rows"].isInt() || !node["cols"].isInt() ||
        !node["dt"].isString() || !node["data"].isSeq()) {
      return Fail(key, "must be an opencv-matrix {rows, cols, dt, data}");
    }
    const int node_rows = static_cast<int>(node["rows"]);
    const int node_cols = static_cast<int>(node["cols"]);
    if (node_rows <= 0 || node_cols <= 0) {
      return Fail(key, "must have positive rows and cols");
    }
    const int64_t expected = static_cast<int64_t>(node_rows) * node_cols;
    const std::string dt = node["dt"].string();
    if (dt.size() != 1 ||
        std::string("ucwsifd").find(dt[0]) == std::string::npos) {
      return Fail(
          key,
          "dt '" + dt + "' is not a one-channel type (u, c, w, s, i, f, d)");
    }
    if (static_cast<int64_t>(node["data"].size()) != expected) {
      return Fail(key,
                  "data has " + std::to_string(node["data"].size()) +
                      " numbers; rows * cols = " + std::to_string(expected));
    }
    for (cv::FileNodeIterator it = node["data"].begin();
         it != node["data"].end();
         ++it) {
      if (!(*it).isInt() && !(*it).isReal()) {
        return Fail(key, "data has an entry that is not a number");
      }
    }
    cv::Mat mat;
    cv::read(node, mat);
    if (mat.empty() || mat.channels() != 1 || mat.rows != node_rows ||
        mat.cols != node_cols) {
      return Fail(key, "is not a readable opencv-matrix");
    }
    cv::Mat as_double;
    mat.convertTo(as_double, CV_64F);
    std::vector<double> parsed;
    parsed.reserve(static_cast<size_t>(expected));
    for (int r = 0; r < as_double.rows; ++r) {
      for (int c = 0; c < as_double.cols; ++c) {
        parsed.push_back(as_double.at<double>(r, c));
      }
    }
    if (!AllFinite(parsed)) return Fail(key, "has a NaN or infinite value");
    *values = std::move(parsed);
    *rows = node_rows;
    *cols = node_cols;
    return true;
  }

  bool Fail(const std::string& key, const std::string& what) {
    *error_ = path_ + ": " + (key.empty() ? "" : "'" + key + "' ") + what;
    return false;
  }

  const std::string& path_;
  std::string* error_;
};

// "<path>:<line>: <what>" from a FileStorage parse error. OpenCV 4.6's parser
// passes its message and function name to cv::error in swapped order, so
// e.func holds "(<line>): <message>" and e.err the parser function's name;
// other versions have the message in e.err. Either way the user sees the line
// and OpenCV's words, without the "OpenCV(4.6.0) /path/file.cpp:123" preamble.
std::string OpenCvParseError(const std::string& path, const cv::Exception& e) {
  for (const std::string& text : {e.func, e.err}) {
    if (text.size() < 4 || text.front() != '(') continue;
    const size_t close = text.find("): ");
    if (close == std::string::npos || close < 2) continue;
    int line = 0;
    if (!ParseInt(std::string_view(text).substr(1, close - 1), &line)) continue;
    return path + ":" + std::to_string(line) +
           ": malformed OpenCV YAML: " + text.substr(close + 3);
  }
  return path + ": malformed OpenCV YAML: " +
         (e.err.empty() ? std::string(e.what()) : e.err);
}

}  // namespace

std::optional<int> NumDistortionCoefficients(const std::string& model) {
  const std::optional<CameraModelType> type = CameraModelTypeFromRosName(model);
  if (!type) return std::nullopt;
  const std::vector<double> zeros(NumParams(*type), 0.0);
  return static_cast<int>(OpenCVDistortion(*type, zeros.data()).size());
}

std::string KnownDistortionModels() {
  std::vector<std::string> names;
  for (const CameraModelType type : kAllCameraModelTypes) {
    const std::string name = RosDistortionModelName(type);
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      names.push_back(name);
    }
  }
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) {
    text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  }
  return text;
}

Eigen::Matrix<double, 3, 4> ProjectionFromCameraMatrix(
    const Eigen::Matrix3d& camera_matrix) {
  Eigen::Matrix<double, 3, 4> projection = Eigen::Matrix<double, 3, 4>::Zero();
  projection.leftCols<3>() = camera_matrix;
  return projection;
}

bool CheckCameraInfo(const CameraInfo& info, std::string* error) {
  CHECK(error != nullptr);
  std::string key, what;
  if (CheckValues(info, &key, &what)) return true;
  *error = "'" + key + "' " + what;
  return false;
}

std::string CameraInfoToRosYaml(const CameraInfo& info) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << kImageWidth << YAML::Value << info.image_width;
  out << YAML::Key << kImageHeight << YAML::Value << info.image_height;
  out << YAML::Key << kCameraName << YAML::Value << info.camera_name;
  out << YAML::Key << kCameraMatrix << YAML::Value;
  EmitRosMatrix(3, 3, RowMajor(info.camera_matrix).data(), &out);
  out << YAML::Key << kDistortionModel << YAML::Value << info.distortion_model;
  out << YAML::Key << kDistortionCoefficients << YAML::Value;
  EmitRosMatrix(1,
                static_cast<int>(info.distortion_coefficients.size()),
                info.distortion_coefficients.data(),
                &out);
  out << YAML::Key << kRectificationMatrix << YAML::Value;
  EmitRosMatrix(3, 3, RowMajor(info.rectification_matrix).data(), &out);
  out << YAML::Key << kProjectionMatrix << YAML::Value;
  EmitRosMatrix(3, 4, RowMajor(info.projection_matrix).data(), &out);
  out << YAML::EndMap;
  CHECK(out.good()) << "yaml-cpp emitter: " << out.GetLastError();
  return std::string(out.c_str()) + "\n";
}

bool CameraInfoFromRosYaml(const std::string& yaml_text,
                           const std::string& path,
                           CameraInfo* info,
                           std::string* error) {
  CHECK(info != nullptr);
  CHECK(error != nullptr);
  return ReadYamlDocument(
      yaml_text,
      path,
      [&](const YAML::Node& root) {
        return RosReader(path, error).Read(root, info);
      },
      error);
}

bool CameraInfoToOpenCvYaml(const CameraInfo& info,
                            const CalibrationQuality& quality,
                            std::string* text,
                            std::string* error) {
  CHECK(text != nullptr);
  CHECK(error != nullptr);
  try {
    // With MEMORY the name only selects the format.
    cv::FileStorage storage(".yaml",
                            cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    storage << kCameraName << info.camera_name;
    storage << kImageWidth << info.image_width;
    storage << kImageHeight << info.image_height;
    storage << kDistortionModel << info.distortion_model;
    storage << kCameraMatrix << ToMat(RowMajor(info.camera_matrix), 3, 3);
    const int num_coefficients =
        static_cast<int>(info.distortion_coefficients.size());
    if (num_coefficients > 0) {
      storage << kDistortionCoefficients
              << ToMat(info.distortion_coefficients, 1, num_coefficients);
    }
    if (quality.avg_reprojection_error) {
      storage << kAvgReprojectionError << *quality.avg_reprojection_error;
    }
    const int num_views =
        static_cast<int>(quality.per_view_reprojection_errors.size());
    if (num_views > 0) {
      storage << kPerViewReprojectionErrors
              << ToMat(quality.per_view_reprojection_errors, num_views, 1);
    }
    *text = storage.releaseAndGetString();
    return true;
  } catch (const cv::Exception& e) {
    *error = "cannot write the OpenCV YAML: " + std::string(e.what());
  } catch (const std::exception& e) {
    *error = std::string("cannot write the OpenCV YAML: ") + e.what();
  }
  return false;
}

bool CameraInfoFromOpenCvYaml(const std::string& yaml_text,
                              const std::string& path,
                              CameraInfo* info,
                              CalibrationQuality* quality,
                              std::string* error) {
  CHECK(info != nullptr);
  CHECK(error != nullptr);
  try {
    cv::FileStorage storage(yaml_text,
                            cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!storage.isOpened()) {
      *error = path + ": malformed OpenCV YAML: cannot be opened";
      return false;
    }
    return OpenCvReader(path, error).Read(storage, info, quality);
  } catch (const cv::Exception& e) {
    *error = OpenCvParseError(path, e);
  } catch (const std::exception& e) {
    *error = path + ": cannot read the OpenCV YAML: " + e.what();
  }
  return false;
}

}  // namespace calib
