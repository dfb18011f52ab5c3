// libFuzzer harness for the readers of the lab's text files (rgb_intrinsic.txt,
// thermal_intrinsic.txt, camera_model.txt): arbitrary bytes must not crash
// ParseLabText, ParseLabIntrinsics or ParseLabCameraModel; whatever they accept
// is well-formed and survives the writers + readers bit for bit; a refusal is
// one non-empty line naming the file.
#include "core/io/lab_text.h"
#include "core/io/text_parsing.h"
#include "core/io/yaml_text.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace {

constexpr char kPath[] = "fuzz.txt";
// A quaternion the reader normalised is unit to a few ulps.
constexpr double kUnitNormTol = 1e-14;

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

// Bit for bit (so -0 and 0 differ).
bool Same(double a, double b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

template <typename Container>
bool SameValues(const Container& a, const Container& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!Same(a[i], b[i])) return false;
  }
  return true;
}

void CheckError(const std::string& error) {
  Require(!error.empty(), "a refusal says why");
  Require(error.find('\n') == std::string::npos, "the reason is one line");
  Require(error.rfind(std::string(kPath) + ":", 0) == 0,
          "the reason names the file");
}

// The entries as the lab's layout, which ParseLabText must read back.
std::string EntriesToText(const std::vector<calib::LabTextEntry>& entries) {
  std::string text;
  for (const calib::LabTextEntry& entry : entries) {
    text += entry.key + ": [";
    for (size_t i = 0; i < entry.values.size(); ++i) {
      if (i > 0) text += ", ";
      text += calib::FormatDouble(entry.values[i]);
    }
    text += "]\n";
  }
  return text;
}

void CheckEntries(const std::vector<calib::LabTextEntry>& entries,
                  int num_lines) {
  std::set<std::string> keys;
  int previous_line = 0;
  for (const calib::LabTextEntry& entry : entries) {
    Require(!entry.key.empty(), "keys are not empty");
    Require(keys.insert(entry.key).second, "keys are unique");
    Require(entry.line > previous_line && entry.line <= num_lines,
            "lines increase within the file");
    previous_line = entry.line;
    for (const double value : entry.values)
      Require(std::isfinite(value), "values are finite");
  }
  std::vector<calib::LabTextEntry> again;
  std::string error;
  Require(calib::ParseLabText(EntriesToText(entries), kPath, &again, &error),
          "re-serialised entries parse");
  Require(again.size() == entries.size(), "round trip keeps the entries");
  for (size_t i = 0; i < entries.size(); ++i) {
    Require(again[i].key == entries[i].key, "round trip keeps the keys");
    Require(again[i].line == static_cast<int>(i) + 1, "one entry per line");
    Require(SameValues(again[i].values, entries[i].values),
            "round trip keeps the values");
  }
}

void CheckIntrinsics(const calib::LabIntrinsics& intrinsics) {
  Require(intrinsics.intrinsic[0] > 0.0 && intrinsics.intrinsic[1] > 0.0,
          "fx, fy positive");
  for (const std::string prefix : {"rgb", "thermal"}) {
    const std::string text = calib::LabIntrinsicsToText(prefix, intrinsics);
    calib::LabIntrinsics again;
    std::string error;
    Require(calib::ParseLabIntrinsics(text, kPath, &again, &error),
            "written intrinsics parse");
    Require(SameValues(again.intrinsic, intrinsics.intrinsic),
            "round trip keeps the intrinsics");
    Require(again.distortion.has_value() ==
                (intrinsics.distortion.has_value() || prefix == "thermal"),
            "distortion present as documented");
    if (intrinsics.distortion.has_value()) {
      Require(SameValues(*again.distortion, *intrinsics.distortion),
              "round trip keeps the distortion");
    }
  }
}

void CheckCameraModel(const calib::LabCameraModel& model) {
  const Eigen::Quaterniond& q = model.thermal_from_rgb.rotation;
  Require(std::abs(q.norm() - 1.0) <= kUnitNormTol, "quaternion is unit");
  Require(!(q.w() < 0.0), "qw >= 0");
  Require(model.intrinsic[0] > 0.0 && model.intrinsic[1] > 0.0,
          "fx, fy positive");
  const std::string text = calib::LabCameraModelToText(model);
  calib::LabCameraModel again;
  std::string error;
  Require(calib::ParseLabCameraModel(text, kPath, &again, &error),
          "written model parses");
  Require(SameValues(again.intrinsic, model.intrinsic) &&
              SameValues(again.distortion, model.distortion),
          "round trip keeps the camera");
  for (int k = 0; k < 4; ++k) {
    Require(Same(again.thermal_from_rgb.rotation.coeffs()[k], q.coeffs()[k]),
            "round trip keeps the quaternion");
  }
  for (int k = 0; k < 3; ++k) {
    Require(Same(again.thermal_from_rgb.translation[k],
                 model.thermal_from_rgb.translation[k]),
            "round trip keeps the origin");
  }
  Require(calib::LabCameraModelToText(again) == text,
          "written text is a fixed point");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  const int num_lines = static_cast<int>(calib::SplitLines(content).size());

  std::vector<calib::LabTextEntry> entries;
  std::string text_error;
  const bool text_ok =
      calib::ParseLabText(content, kPath, &entries, &text_error);
  if (text_ok) {
    CheckEntries(entries, num_lines);
  } else {
    CheckError(text_error);
  }

  calib::LabIntrinsics intrinsics;
  std::string intrinsics_error;
  if (calib::ParseLabIntrinsics(
          content, kPath, &intrinsics, &intrinsics_error)) {
    Require(text_ok, "intrinsics only from a valid lab text");
    CheckIntrinsics(intrinsics);
  } else {
    CheckError(intrinsics_error);
    Require(text_ok || intrinsics_error == text_error,
            "a syntax error is reported as ParseLabText does");
  }

  calib::LabCameraModel model;
  std::string model_error;
  if (calib::ParseLabCameraModel(content, kPath, &model, &model_error)) {
    Require(text_ok, "a model only from a valid lab text");
    CheckCameraModel(model);
  } else {
    CheckError(model_error);
    Require(text_ok || model_error == text_error,
            "a syntax error is reported as ParseLabText does");
  }
  return 0;
}
