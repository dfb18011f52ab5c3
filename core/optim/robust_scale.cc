#include "core/optim/robust_scale.h"

#include <algorithm>
#include <utility>

namespace calib {

namespace {

double MedianNorm(std::vector<double> norms) {
  auto middle = norms.begin() + norms.size() / 2;
  std::nth_element(norms.begin(), middle, norms.end());
  return *middle;
}

}  // namespace

double RobustSigma2d(std::vector<double> norms) {
  return norms.empty() ? 0.0 : MedianNorm(std::move(norms)) / kRayleighMedian;
}

double RobustSigma3d(std::vector<double> norms) {
  return norms.empty() ? 0.0 : MedianNorm(std::move(norms)) / kChi3Median;
}

double RobustSigma1d(std::vector<double> abs_residuals) {
  return abs_residuals.empty()
             ? 0.0
             : MedianNorm(std::move(abs_residuals)) / kNormalMedian;
}

}  // namespace calib
