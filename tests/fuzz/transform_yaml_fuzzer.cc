// libFuzzer harness for the transform YAML reader: arbitrary text must not
// crash it, and whatever it accepts must be valid and survive a write/read
// round trip unchanged.
#include "core/io/transform_yaml.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

// Only records the writer accepts (its CHECKed contract) go through the round
// trip.
bool Writable(const std::vector<calib::TransformRecord>& records) {
  for (const calib::TransformRecord& record : records) {
    if (record.name.empty() || record.name == "schema_version") return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<calib::TransformRecord> records;
  std::string error;
  if (!calib::TransformRecordsFromYaml(text, "fuzz.yaml", &records, &error)) {
    Require(!error.empty(), "a failure has a message");
    Require(records.empty(), "records untouched on failure");
    return 0;
  }
  for (const calib::TransformRecord& record : records) {
    Require(std::abs(record.transform.rotation.norm() - 1.0) < 1e-9,
            "unit quaternion");
    Require(record.transform.rotation.coeffs().allFinite(), "finite rotation");
    Require(record.transform.translation.allFinite(), "finite translation");
    Require(std::isfinite(record.scale) && record.scale > 0.0,
            "positive scale");
    if (record.covariance)
      Require(record.covariance->allFinite(), "finite covariance");
  }
  if (!Writable(records)) return 0;

  std::vector<calib::TransformRecord> again;
  std::string again_error;
  const std::string written = calib::TransformRecordsToYaml(records);
  if (!calib::TransformRecordsFromYaml(
          written, "fuzz.yaml", &again, &again_error)) {
    std::fprintf(
        stderr, "%s\n--- written:\n%s\n", again_error.c_str(), written.c_str());
    Require(false, "written records read back");
  }
  Require(again.size() == records.size(), "round trip keeps the count");
  for (size_t i = 0; i < records.size(); ++i) {
    Require(again[i].name == records[i].name, "round trip keeps the name");
    Require(again[i].description == records[i].description,
            "round trip keeps the description");
    Require(again[i].transform.rotation.coeffs() ==
                records[i].transform.rotation.coeffs(),
            "round trip keeps the rotation exactly");
    Require(again[i].transform.translation == records[i].transform.translation,
            "round trip keeps the translation exactly");
    Require(again[i].scale == records[i].scale, "round trip keeps the scale");
    Require(again[i].scale_variance == records[i].scale_variance,
            "round trip keeps variance");
    Require(
        again[i].covariance.has_value() == records[i].covariance.has_value() &&
            (!again[i].covariance ||
             *again[i].covariance == *records[i].covariance),
        "round trip keeps the covariance");
  }
  return 0;
}
