#pragma once

#include "core/geometry/point_pairs.h"
#include "core/geometry/rigid3.h"

#include <cstdint>
#include <random>
#include <vector>

namespace calib {

// The default ground truth of synthetic point pairs: the robot_from_camera of
// the lab's example (rotation of about 92 degrees, translation about 0.77 m).
Rigid3 DefaultRobotFromCamera();

// Noise-free corresponding points: source points drawn uniformly in a box in
// the source (camera) frame, target = target_from_source * source.
struct SyntheticPointPairsOptions {
  Rigid3 target_from_source = DefaultRobotFromCamera();
  int num_pairs = 40;
  // Box of the source points: centre and full side lengths (m). The default is
  // a volume a board on a robot arm sweeps in front of a camera.
  Eigen::Vector3d source_center = Eigen::Vector3d(0.0, 0.0, 0.8);
  Eigen::Vector3d source_extent = Eigen::Vector3d(0.5, 0.4, 0.3);
};

// Fills pairs->source/target (line_numbers 0) and returns them; *ground_truth
// (may be null) receives the noise-free pairs too.
PointPairs SynthesizePointPairs(const SyntheticPointPairsOptions& options,
                                std::mt19937_64* rng,
                                PointPairs* ground_truth = nullptr);

// Measurement noise and gross outliers.
struct PointPairNoiseOptions {
  // 1-sigma of the Gaussian noise added to each source (camera) coordinate (m).
  double noise_sigma_m = 0.001;
  // Fraction of pairs whose source point is moved by a gross error; exactly
  // round(fraction * N) pairs, chosen at random.
  double outlier_fraction = 0.0;
  // Length of a gross error, uniform in [min, max] (m), in a uniformly random
  // direction.
  double outlier_min_m = 0.02;
  double outlier_max_m = 0.10;
};

// Adds noise and outliers to pairs->source in place; *is_outlier (may be null)
// gets one flag per pair.
void SynthesizePointPairNoise(const PointPairNoiseOptions& options,
                              std::mt19937_64* rng,
                              PointPairs* pairs,
                              std::vector<bool>* is_outlier);

}  // namespace calib
