#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <random>

namespace calib::testing {

constexpr uint64_t kDefaultSeed = 20261213;

// The PRNG every test draws from; reseeded with kDefaultSeed before each test
// by gtest_main.
inline std::mt19937_64& Random() {
  static std::mt19937_64 rng(kDefaultSeed);
  return rng;
}

inline void ReseedRandom(uint64_t seed) { Random().seed(seed); }

// A rotation uniform on SO(3): a normalized 4-D Gaussian.
inline Eigen::Quaterniond RandomRotation() {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q;
  do {
    q = Eigen::Quaterniond(
        normal(Random()), normal(Random()), normal(Random()), normal(Random()));
  } while (q.norm() < 1e-6);
  return q.normalized();
}

}  // namespace calib::testing
