#pragma once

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

}  // namespace calib::testing
