#pragma once

// Report metrics of a pose against its ground truth, for the problems whose
// synthetic data comes with one (hand-eye, registration).

#include "core/geometry/rigid3.h"
#include "core/report/report.h"
#include "core/report/units.h"

#include <string>

namespace calib {

// Appends the errors of `estimated` against the ground truth `truth`:
// "<prefix>_rotation_error_deg", the angle between the two rotations, and
// "<prefix>_translation_error_mm", the distance between the two translations.
inline void AddPoseErrorMetrics(Report* report,
                                const std::string& prefix,
                                const Rigid3& estimated,
                                const Rigid3& truth) {
  AddMetric(
      report,
      prefix + "_rotation_error_deg",
      RotationAngleBetween(estimated.rotation, truth.rotation) * kRadToDeg,
      "deg",
      "angle between the estimate and the ground truth");
  AddMetric(report,
            prefix + "_translation_error_mm",
            (estimated.translation - truth.translation).norm() * kMToMm,
            "mm",
            "distance between the estimated and the true translation");
}

}  // namespace calib
