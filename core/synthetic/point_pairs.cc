#include "core/synthetic/point_pairs.h"

#include "core/synthetic/random_draws.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace calib {

Rigid3 DefaultRobotFromCamera() {
  // The lab's example result, printed with 8 decimals; its rotation block is
  // projected onto SO(3) so that the ground truth is an exact rotation.
  Eigen::Matrix3d r;
  r << 0.00609639, 0.00918406, 0.99993924,   //
      -0.04944292, 0.99873755, -0.00887158,  //
      -0.99875835, -0.04938583, 0.00654278;
  return Rigid3(Eigen::Quaterniond(NearestRotation(r)),
                Eigen::Vector3d(0.46044048, -0.13002717, 0.61125747));
}

PointPairs SynthesizePointPairs(const SyntheticPointPairsOptions& options,
                                std::mt19937_64* rng,
                                PointPairs* ground_truth) {
  CHECK(rng != nullptr);
  CHECK_GE(options.num_pairs, 0);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  PointPairs pairs;
  pairs.source.reserve(options.num_pairs);
  pairs.target.reserve(options.num_pairs);
  for (int i = 0; i < options.num_pairs; ++i) {
    const Eigen::Vector3d offset(unit(*rng), unit(*rng), unit(*rng));
    const Eigen::Vector3d p_in_source =
        options.source_center + options.source_extent.cwiseProduct(offset);
    pairs.source.push_back(p_in_source);
    pairs.target.push_back(options.target_from_source * p_in_source);
  }
  pairs.line_numbers.assign(options.num_pairs, 0);
  if (ground_truth != nullptr) *ground_truth = pairs;
  return pairs;
}

void SynthesizePointPairNoise(const PointPairNoiseOptions& options,
                              std::mt19937_64* rng,
                              PointPairs* pairs,
                              std::vector<bool>* is_outlier) {
  CHECK(rng != nullptr);
  CHECK(pairs != nullptr);
  const int n = pairs->size();
  std::normal_distribution<double> noise(0.0, options.noise_sigma_m);
  if (options.noise_sigma_m > 0.0) {
    for (Eigen::Vector3d& p : pairs->source)
      p += Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng));
  }
  std::vector<bool> outlier(n, false);
  const int num_outliers = std::clamp(
      static_cast<int>(std::lround(options.outlier_fraction * n)), 0, n);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), *rng);
  std::uniform_real_distribution<double> length(options.outlier_min_m,
                                                options.outlier_max_m);
  for (int k = 0; k < num_outliers; ++k) {
    const int i = order[k];
    outlier[i] = true;
    pairs->source[i] += length(*rng) * RandomUnitVector(rng);
  }
  if (is_outlier != nullptr) *is_outlier = outlier;
}

}  // namespace calib
