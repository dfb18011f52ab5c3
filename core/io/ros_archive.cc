#include "core/io/ros_archive.h"

#include "core/io/text_parsing.h"

#include <cmath>
#include <cstdio>
#include <map>

namespace calib {
namespace {

// printf's "%8f", as ROS's lrost.
std::string Ros8f(double value) {
  char text[64];
  std::snprintf(text, sizeof(text), "%8f", value);
  return text;
}

template <typename Matrix>
std::string RowText(const Matrix& matrix, int row) {
  std::string line;
  for (int c = 0; c < matrix.cols(); ++c) {
    if (c) line += ' ';
    line += Ros8f(matrix(row, c));
  }
  return line;
}

bool EndsWith(const std::string& text, const std::string& end) {
  return text.size() >= end.size() &&
         text.compare(text.size() - end.size(), end.size(), end) == 0;
}

// One key of an INI camera and the numbers after it.
struct IniValue {
  int line = 0;  // the key's line
  std::vector<double> numbers;
};

}  // namespace

std::string CameraInfoToRosIni(const CameraInfo& info) {
  std::string text = "# oST version 5.0 parameters\n\n\n[image]\n\nwidth\n" +
                     std::to_string(info.image_width) + "\n\nheight\n" +
                     std::to_string(info.image_height) + "\n\n[" +
                     info.camera_name + "]\n\ncamera matrix\n";
  for (int r = 0; r < 3; ++r) text += RowText(info.camera_matrix, r) + "\n";
  text += "\ndistortion\n";
  for (size_t i = 0; i < info.distortion_coefficients.size(); ++i) {
    text += (i ? " " : "") + Ros8f(info.distortion_coefficients[i]);
  }
  text += "\n\nrectification\n";
  for (int r = 0; r < 3; ++r)
    text += RowText(info.rectification_matrix, r) + "\n";
  text += "\nprojection\n";
  for (int r = 0; r < 3; ++r) text += RowText(info.projection_matrix, r) + "\n";
  // ROS joins its lines with "\n" and ends with an empty one: the text ends
  // with the last row's newline.
  return text;
}

bool CameraInfoFromRosIni(const std::string& text,
                          const std::string& path,
                          CameraInfo* info,
                          std::string* error) {
  const auto fail = [&](int line, const std::string& what) {
    *error = path + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what;
    return false;
  };
  if (text.size() > (size_t{1} << 20)) {
    return fail(0, "more than 1 MiB, more than an ost.txt may have");
  }
  if (text.find('\0') != std::string::npos)
    return fail(0, "a NUL byte: not an INI text");
  std::map<std::string, IniValue> values;
  std::string camera_name;
  int camera_sections = 0;
  IniValue* current = nullptr;
  LineReader lines(StripUtf8Bom(text));
  std::string_view raw;
  while (lines.Next(&raw)) {
    const int number = lines.line_number();
    const std::string_view line = TrimSpaces(StripComment(raw));
    if (line.empty()) continue;
    if (line.front() == '[') {
      if (line.back() != ']')
        return fail(number, "a section header without ']'");
      const std::string name(line.substr(1, line.size() - 2));
      current = nullptr;
      if (name == "image") continue;
      if (++camera_sections > 1) break;  // a stereo file's second camera
      camera_name = name;
      continue;
    }
    const std::string key(line);
    if (key == "width" || key == "height" || key == "camera matrix" ||
        key == "distortion" || key == "rectification" || key == "projection") {
      if (values.count(key)) return fail(number, "'" + key + "' given twice");
      current = &values[key];
      current->line = number;
      continue;
    }
    const std::vector<std::string_view> tokens = TokenizeNumericLine(line);
    std::vector<double> numbers;
    for (std::string_view token : tokens) {
      double value = 0;
      if (!ParseFiniteDouble(token, &value)) {
        return fail(
            number,
            current == nullptr
                ? "unknown key '" + PrintableText(line) + "'"
                : "'" + PrintableText(token) + "' is not a finite number");
      }
      numbers.push_back(value);
    }
    if (current == nullptr) return fail(number, "numbers before any key");
    current->numbers.insert(
        current->numbers.end(), numbers.begin(), numbers.end());
  }
  // Each key's count; the size keys positive integers.
  const auto get = [&](const std::string& key,
                       std::vector<size_t> counts,
                       bool required,
                       const IniValue** value) {
    const auto it = values.find(key);
    *value = nullptr;
    if (it == values.end()) {
      return required ? fail(0, "no '" + key + "'") : true;
    }
    const size_t n = it->second.numbers.size();
    if (std::find(counts.begin(), counts.end(), n) == counts.end()) {
      std::string expected;
      for (size_t i = 0; i < counts.size(); ++i) {
        expected += (i == 0                   ? ""
                     : i + 1 == counts.size() ? " or "
                                              : ", ") +
                    std::to_string(counts[i]);
      }
      return fail(it->second.line,
                  "'" + key + "' has " + std::to_string(n) + " numbers, not " +
                      expected);
    }
    *value = &it->second;
    return true;
  };
  const IniValue *width, *height, *k, *d, *r, *p;
  if (!get("width", {1}, true, &width) || !get("height", {1}, true, &height) ||
      !get("camera matrix", {9}, true, &k) ||
      !get("distortion", {4, 5, 8}, true, &d) ||
      !get("rectification", {9}, false, &r) ||
      !get("projection", {12}, false, &p)) {
    return false;
  }
  CameraInfo parsed;
  for (const auto& [value, size] : {std::pair{width, &parsed.image_width},
                                    std::pair{height, &parsed.image_height}}) {
    const double v = value->numbers[0];
    if (!(v >= 1 && v <= 1e6 && v == std::floor(v))) {
      return fail(value->line,
                  "'" + std::string(value == width ? "width" : "height") +
                      "' must be a positive integer");
    }
    *size = static_cast<int>(v);
  }
  parsed.camera_name = camera_name.empty() ? "unknown" : camera_name;
  for (int i = 0; i < 9; ++i)
    parsed.camera_matrix(i / 3, i % 3) = k->numbers[i];
  parsed.distortion_coefficients = d->numbers;
  parsed.distortion_model = d->numbers.size() == 4   ? "equidistant"
                            : d->numbers.size() == 8 ? "rational_polynomial"
                                                     : "plumb_bob";
  parsed.rectification_matrix.setIdentity();
  if (r != nullptr) {
    for (int i = 0; i < 9; ++i)
      parsed.rectification_matrix(i / 3, i % 3) = r->numbers[i];
  }
  parsed.projection_matrix = ProjectionFromCameraMatrix(parsed.camera_matrix);
  if (p != nullptr) {
    for (int i = 0; i < 12; ++i)
      parsed.projection_matrix(i / 4, i % 4) = p->numbers[i];
  }
  std::string why;
  if (!CheckCameraInfo(parsed, &why)) return fail(0, why);
  *info = parsed;
  return true;
}

bool ReadRosArchive(const std::string& path,
                    RosArchive* archive,
                    std::string* error) {
  std::string bytes;
  if (!ReadTextFile(path, &bytes, error)) return false;
  std::vector<TarMember> members;
  if (!ReadTar(bytes, path, &members, error)) return false;
  RosArchive read;
  std::string names;
  for (TarMember& member : members) {
    if (names.size() < 200) names += (names.empty() ? "" : ", ") + member.name;
    if (member.name.rfind("left", 0) == 0 &&
        (EndsWith(member.name, ".png") || EndsWith(member.name, ".pgm"))) {
      for (const TarMember& earlier : read.left_images) {
        if (earlier.name == member.name) {
          *error = "'" + path + "': member '" + member.name +
                   "' is in the archive twice";
          return false;
        }
      }
      read.left_images.push_back(std::move(member));
      continue;
    }
    std::string why;
    CameraInfo info;
    const std::string where = path + ": " + member.name;
    if (member.name == "ost.yaml") {
      if (CameraInfoFromRosYaml(member.data, where, &info, &why)) {
        read.ost_yaml = info;
      } else {
        read.warnings.push_back(why);
      }
    } else if (member.name == "ost.txt") {
      if (CameraInfoFromRosIni(member.data, where, &info, &why)) {
        read.ost_txt = info;
      } else {
        read.warnings.push_back(why);
      }
    }
  }
  if (read.left_images.empty()) {
    *error =
        "'" + path + "': no left-NNNN.png (or .pgm) image in the archive (" +
        (members.empty()
             ? std::string("it is empty")
             : "its members: " + names + (names.size() >= 200 ? ", ..." : "")) +
        ")";
    return false;
  }
  *archive = std::move(read);
  return true;
}

bool MakeRosArchive(const std::vector<std::string>& png_images,
                    const CameraInfo& info,
                    int64_t mtime_s,
                    std::string* archive,
                    std::string* error) {
  if (!NumDistortionCoefficients(info.distortion_model) ||
      info.distortion_model == "double_sphere") {
    *error = "ROS has no distortion_model for '" + info.distortion_model +
             "': no ost.yaml / ost.txt for ROS can be written";
    return false;
  }
  std::vector<TarMember> members;
  const auto add = [&](std::string name, std::string data) {
    TarMember member;
    member.name = std::move(name);
    member.data = std::move(data);
    member.mode = 0644;
    member.mtime_s = mtime_s;
    member.uname = "calibrator";
    members.push_back(std::move(member));
  };
  for (size_t i = 0; i < png_images.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "left-%04zu.png", i);
    add(name, png_images[i]);
  }
  add("ost.yaml", CameraInfoToRosYaml(info));
  add("ost.txt", CameraInfoToRosIni(info));
  std::string tar;
  if (!MakeTar(members, &tar, error)) return false;
  return GzipCompress(tar, archive, error);
}

}  // namespace calib
