#include "problems/registration/registration_types.h"

#include "core/report/number_format.h"

#include <cmath>

namespace calib::registration {

bool Options::Check(std::string* error) const {
  if (!(loss_scale_m >= 0.0) || !std::isfinite(loss_scale_m)) {
    *error =
        "loss scale must be 0 (automatic) or a positive distance in metres";
    return false;
  }
  if (!(sigma_m >= 0.0) || !std::isfinite(sigma_m)) {
    *error =
        "point sigma must be 0 (estimate it) or a positive distance in metres";
    return false;
  }
  if (!(outlier_sigma > 0.0) || !std::isfinite(outlier_sigma)) {
    *error = "outlier threshold must be a positive number of sigmas";
    return false;
  }
  return solve.Check(error);
}

std::string DescribeSpreads(const Eigen::Vector3d& spreads_m) {
  return "principal spreads " + FormatSignificant(spreads_m[0], 3) + ", " +
         FormatSignificant(spreads_m[1], 3) + ", " +
         FormatSignificant(spreads_m[2], 3) + " m";
}

}  // namespace calib::registration
