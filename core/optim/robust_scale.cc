#include "core/optim/robust_scale.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace calib {

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

double MedianAveraged(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  const double upper = *middle;
  if (values.size() % 2 == 1) return upper;
  // nth_element leaves the smaller half before `middle`: its largest is the
  // lower middle element.
  const double lower = *std::max_element(values.begin(), middle);
  return 0.5 * (lower + upper);
}

double Rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / values.size());
}

double RobustSigma2d(std::vector<double> norms) {
  return norms.empty() ? 0.0 : Median(std::move(norms)) / kRayleighMedian;
}

double RobustSigma3d(std::vector<double> norms) {
  return norms.empty() ? 0.0 : Median(std::move(norms)) / kChi3Median;
}

double RobustSigma1d(std::vector<double> abs_residuals) {
  return abs_residuals.empty()
             ? 0.0
             : Median(std::move(abs_residuals)) / kNormalMedian;
}

}  // namespace calib
