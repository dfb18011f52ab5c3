#pragma once

#include <vector>

namespace calib {

// The median of `values`: the element of rank n / 2 (0-based) in sorted order,
// so an even count takes the UPPER of the two middle elements (Median({1, 2, 3,
// 4}) = 3, Median({3, 1, 2}) = 2); 0 for no values. No averaging, so the result
// is one of the values, bit for bit. NaNs are not allowed (nth_element's order
// is then undefined). Used by RobustSigma*.
double Median(std::vector<double> values);

// The median that averages on an even count: the middle element for an odd
// count, the mean of the two middle elements for an even one
// (MedianAveraged({1, 2, 3, 4}) = 2.5, MedianAveraged({3, 1, 2}) = 2); NaN for
// no values. What the report writers show as a column's median.
double MedianAveraged(std::vector<double> values);

// Root mean square of `values`: sqrt(sum v^2 / n), summed in order; 0 for no
// values (e.g. Rms({3, 4}) = sqrt(12.5)). In the values' units.
double Rms(const std::vector<double>& values);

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
