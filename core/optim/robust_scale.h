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

// sqrt of the median of chi^2 with 3 degrees of freedom: the median of |r| of a
// 3-D residual with i.i.d. Gaussian components of sigma s is s * kChi3Median.
inline constexpr double kChi3Median = 1.5381722544550522;

// A robust per-axis sigma of 3-D residuals (metres, radians) from their norms:
// the median norm / kChi3Median. 0 for no residuals.
double RobustSigma3d(std::vector<double> norms);

// The median of |r| of a 1-D Gaussian residual of sigma s is s * kNormalMedian
// (the 75 % quantile of the standard normal).
inline constexpr double kNormalMedian = 0.6744897501960817;

// A robust sigma of scalar residuals (point-to-plane distances) from their
// absolute values: the median |r| / kNormalMedian. 0 for no residuals.
double RobustSigma1d(std::vector<double> abs_residuals);

}  // namespace calib
