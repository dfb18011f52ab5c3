#pragma once

// Random draws shared by the synthetic data generators of core/synthetic.

#include <Eigen/Core>

#include <random>

namespace calib {

// A direction uniform on the unit sphere: a normalised draw of three
// independent N(0, 1) (drawn again in the ~1e-19 odd case of a norm below
// 1e-6, where normalising would lose precision). Takes three normal draws
// from `rng` per try.
inline Eigen::Vector3d RandomUnitVector(std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(normal(*rng), normal(*rng), normal(*rng));
  } while (v.norm() < 1e-6);
  return v.normalized();
}

}  // namespace calib
