#pragma once

#include <vector>

namespace calib {

// The median of |r| of a 2-D residual with i.i.d. Gaussian components of sigma
// s is s sqrt(2 ln 2) (a Rayleigh distribution's median).
inline constexpr double kRayleighMedian = 1.1774100225154747;

// A robust per-axis sigma of 2-D residuals (pixels) from their norms: the
// median norm / kRayleighMedian. Unaffected by up to half the residuals being
// gross errors. 0 for no residuals.
double RobustSigma2d(std::vector<double> norms);

}  // namespace calib
