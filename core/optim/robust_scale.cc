#include "core/optim/robust_scale.h"

#include <algorithm>

namespace calib {

double RobustSigma2d(std::vector<double> norms) {
  if (norms.empty()) return 0.0;
  auto middle = norms.begin() + norms.size() / 2;
  std::nth_element(norms.begin(), middle, norms.end());
  return *middle / kRayleighMedian;
}

}  // namespace calib
