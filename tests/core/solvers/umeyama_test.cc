#include "core/solvers/umeyama.h"

#include "core/geometry/rigid3.h"
#include "core/synthetic/point_pairs.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;
using calib::testing::RandomRotation;

// Noise-free data of O(1) m: the closed form is exact up to a 3x3 SVD's
// round-off.
constexpr double kNoiseFreeTol = 1e-9;
// Two implementations of the same closed form in double precision on O(1) data.
constexpr double kSameAlgorithmTol = 1e-10;
constexpr int kNumTrials = 50;

Rigid3 RandomRigid3() {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Rigid3(
      RandomRotation(),
      Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random())));
}

// Rotations by angle, translations by norm.
void ExpectRigid3Near(const Rigid3& expected,
                      const Rigid3& actual,
                      double tolerance) {
  EXPECT_LE(RotationAngleBetween(expected.rotation, actual.rotation),
            tolerance);
  EXPECT_LE((expected.translation - actual.translation).norm(), tolerance);
}

// Noise-free pairs target = scale * R source + t for a random ground truth.
struct Similarity {
  Rigid3 target_from_source;
  double scale = 1.0;
};

PointPairs SimilarityPairs(const Similarity& truth, int num_pairs) {
  SyntheticPointPairsOptions options;
  options.num_pairs = num_pairs;
  options.target_from_source = truth.target_from_source;
  PointPairs pairs = SynthesizePointPairs(options, &Random());
  for (int i = 0; i < num_pairs; ++i) {
    pairs.target[i] =
        truth.scale * (truth.target_from_source.rotation * pairs.source[i]) +
        truth.target_from_source.translation;
  }
  return pairs;
}

// Noisy pairs with outliers, the registration defaults (1 mm, 10 %).
PointPairs NoisyPairs(int num_pairs, const Rigid3& truth) {
  SyntheticPointPairsOptions options;
  options.num_pairs = num_pairs;
  options.target_from_source = truth;
  PointPairs pairs = SynthesizePointPairs(options, &Random());
  PointPairNoiseOptions noise;
  noise.noise_sigma_m = 0.001;
  noise.outlier_fraction = 0.1;
  SynthesizePointPairNoise(noise, &Random(), &pairs, nullptr);
  return pairs;
}

Eigen::Matrix3Xd ToMatrix(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd matrix(3, points.size());
  for (size_t i = 0; i < points.size(); ++i) matrix.col(i) = points[i];
  return matrix;
}

void ExpectExactRecovery(const Similarity& truth,
                         int num_pairs,
                         bool with_scale) {
  const PointPairs pairs = SimilarityPairs(truth, num_pairs);
  double scale = -1.0;
  std::string why;
  const std::optional<Rigid3> estimate = SeedTargetFromSource(
      pairs.source, pairs.target, with_scale, &scale, &why);
  ASSERT_TRUE(estimate.has_value()) << why;
  ExpectRigid3Near(truth.target_from_source, *estimate, kNoiseFreeTol);
  EXPECT_NEAR(scale, truth.scale, kNoiseFreeTol);
  for (int i = 0; i < num_pairs; ++i) {
    EXPECT_LE((scale * (estimate->rotation * pairs.source[i]) +
               estimate->translation - pairs.target[i])
                  .norm(),
              kNoiseFreeTol);
  }
}

TEST(SeedTargetFromSource, ExactOnNoiseFreeMinimalData) {
  for (int trial = 0; trial < kNumTrials; ++trial) {
    ExpectExactRecovery({RandomRigid3(), 1.0}, 3, /*with_scale=*/false);
    ExpectExactRecovery({RandomRigid3(), 1.0}, 3, /*with_scale=*/true);
    const double scale =
        std::uniform_real_distribution<double>(0.2, 5.0)(Random());
    ExpectExactRecovery({RandomRigid3(), scale}, 3, /*with_scale=*/true);
  }
  ExpectExactRecovery({DefaultRobotFromCamera(), 1.0}, 3, false);
}

TEST(SeedTargetFromSource, ExactOnNoiseFreeOverdeterminedData) {
  for (int trial = 0; trial < kNumTrials; ++trial) {
    ExpectExactRecovery({RandomRigid3(), 1.0}, 40, /*with_scale=*/false);
    const double scale =
        std::uniform_real_distribution<double>(0.2, 5.0)(Random());
    ExpectExactRecovery({RandomRigid3(), scale}, 40, /*with_scale=*/true);
  }
  // Far from the origin: the centring must keep the precision.
  Similarity far{Rigid3(RandomRotation(), Eigen::Vector3d(1e3, -2e3, 5e2)),
                 1.0};
  ExpectExactRecovery(far, 100, false);
}

TEST(SeedTargetFromSource, ScaleIsNullableWithoutScale) {
  const PointPairs pairs = SimilarityPairs({RandomRigid3(), 1.0}, 10);
  EXPECT_TRUE(SeedTargetFromSource(
      pairs.source, pairs.target, false, nullptr, nullptr));
}

TEST(SeedTargetFromSource, EqualsEigenUmeyamaOnNoisyData) {
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const int num_pairs = trial < 5 ? 3 + trial : 50;
    const PointPairs pairs = NoisyPairs(num_pairs, RandomRigid3());
    const Eigen::Matrix3Xd src = ToMatrix(pairs.source);
    const Eigen::Matrix3Xd dst = ToMatrix(pairs.target);

    const Eigen::Matrix4d eigen_rigid = Eigen::umeyama(src, dst, false);
    const std::optional<Rigid3> ours = SeedTargetFromSource(
        pairs.source, pairs.target, false, nullptr, nullptr);
    ASSERT_TRUE(ours.has_value());
    const Rigid3 expected(
        Eigen::Quaterniond(Eigen::Matrix3d(eigen_rigid.topLeftCorner<3, 3>())),
        eigen_rigid.topRightCorner<3, 1>());
    ExpectRigid3Near(expected, *ours, kSameAlgorithmTol);

    const Eigen::Matrix4d eigen_similarity = Eigen::umeyama(src, dst, true);
    const Eigen::Matrix3d scaled_rotation =
        eigen_similarity.topLeftCorner<3, 3>();
    const double eigen_scale = std::cbrt(scaled_rotation.determinant());
    double scale = -1.0;
    const std::optional<Rigid3> ours_scaled =
        SeedTargetFromSource(pairs.source, pairs.target, true, &scale, nullptr);
    ASSERT_TRUE(ours_scaled.has_value());
    EXPECT_NEAR(scale, eigen_scale, kSameAlgorithmTol * eigen_scale);
    const Rigid3 expected_scaled(
        Eigen::Quaterniond(Eigen::Matrix3d(scaled_rotation / eigen_scale)),
        eigen_similarity.topRightCorner<3, 1>());
    ExpectRigid3Near(expected_scaled, *ours_scaled, kSameAlgorithmTol);
  }
}

TEST(SeedTargetFromSource, CoplanarPointsGiveARotation) {
  for (int trial = 0; trial < kNumTrials; ++trial) {
    // A board: every source point at z = 0.8.
    SyntheticPointPairsOptions options;
    options.num_pairs = trial % 2 == 0 ? 4 : 30;
    options.source_extent.z() = 0.0;
    options.target_from_source = RandomRigid3();
    PointPairs pairs = SynthesizePointPairs(options, &Random());
    const std::optional<Rigid3> exact = SeedTargetFromSource(
        pairs.source, pairs.target, false, nullptr, nullptr);
    ASSERT_TRUE(exact.has_value());
    EXPECT_NEAR(
        exact->rotation.toRotationMatrix().determinant(), 1.0, kNoiseFreeTol);
    ExpectRigid3Near(options.target_from_source, *exact, kNoiseFreeTol);

    // Noisy, and matching Eigen there too.
    PointPairNoiseOptions noise;
    SynthesizePointPairNoise(noise, &Random(), &pairs, nullptr);
    const std::optional<Rigid3> noisy = SeedTargetFromSource(
        pairs.source, pairs.target, false, nullptr, nullptr);
    ASSERT_TRUE(noisy.has_value());
    EXPECT_NEAR(
        noisy->rotation.toRotationMatrix().determinant(), 1.0, kNoiseFreeTol);
    const Eigen::Matrix4d eigen =
        Eigen::umeyama(ToMatrix(pairs.source), ToMatrix(pairs.target), false);
    EXPECT_LE(
        RotationAngleBetween(
            Eigen::Quaterniond(Eigen::Matrix3d(eigen.topLeftCorner<3, 3>())),
            noisy->rotation),
        kSameAlgorithmTol);
  }
}

TEST(SeedTargetFromSource, MirroredTargetStillGivesARotation) {
  // target = a reflection of the source: the least-squares ROTATION, never the
  // reflection.
  for (int trial = 0; trial < kNumTrials; ++trial) {
    SyntheticPointPairsOptions options;
    options.num_pairs = 20;
    PointPairs pairs = SynthesizePointPairs(options, &Random());
    for (Eigen::Vector3d& p : pairs.target)
      p = Eigen::Vector3d(-p.x(), p.y(), p.z());
    const std::optional<Rigid3> estimate = SeedTargetFromSource(
        pairs.source, pairs.target, false, nullptr, nullptr);
    ASSERT_TRUE(estimate.has_value());
    EXPECT_NEAR(estimate->rotation.toRotationMatrix().determinant(),
                1.0,
                kNoiseFreeTol);
    const Eigen::Matrix4d eigen =
        Eigen::umeyama(ToMatrix(pairs.source), ToMatrix(pairs.target), false);
    EXPECT_NEAR(Eigen::Matrix3d(eigen.topLeftCorner<3, 3>()).determinant(),
                1.0,
                kNoiseFreeTol);
    EXPECT_LE(
        RotationAngleBetween(
            Eigen::Quaterniond(Eigen::Matrix3d(eigen.topLeftCorner<3, 3>())),
            estimate->rotation),
        kSameAlgorithmTol);
  }
}

// The reason of a rejected input, checked to contain `expected`.
void ExpectDegenerate(const std::vector<Eigen::Vector3d>& source,
                      const std::vector<Eigen::Vector3d>& target,
                      const std::string& expected) {
  for (const bool with_scale : {false, true}) {
    std::string why;
    double scale = 0.0;
    EXPECT_FALSE(SeedTargetFromSource(source, target, with_scale, &scale, &why)
                     .has_value())
        << expected;
    EXPECT_NE(why.find(expected), std::string::npos)
        << "'" << why << "' lacks '" << expected << "'";
    // No reason asked for: still no crash.
    EXPECT_FALSE(
        SeedTargetFromSource(source, target, with_scale, &scale, nullptr)
            .has_value());
  }
}

TEST(SeedTargetFromSource, DegenerateInputIsNullopt) {
  const Rigid3 truth = RandomRigid3();
  const auto transform = [&](const std::vector<Eigen::Vector3d>& points) {
    std::vector<Eigen::Vector3d> result;
    for (const Eigen::Vector3d& p : points) result.push_back(truth * p);
    return result;
  };
  const Eigen::Vector3d a(0.1, 0.2, 0.8), b(0.3, -0.1, 0.9), c(-0.2, 0.1, 0.7);

  // Too few pairs.
  ExpectDegenerate({}, {}, "at least 3");
  ExpectDegenerate({a}, transform({a}), "at least 3");
  ExpectDegenerate({a, b}, transform({a, b}), "at least 3");

  // All points in one place (exactly, and within 1e-12 m).
  const std::vector<Eigen::Vector3d> same = {a, a, a, a};
  ExpectDegenerate(same, transform(same), "coincide");
  const std::vector<Eigen::Vector3d> nearly_same = {
      a, a + Eigen::Vector3d(1e-12, 0.0, 0.0), a};
  ExpectDegenerate(nearly_same, transform(nearly_same), "coincide");
  // Only the target set is degenerate: the reason names it.
  const std::vector<Eigen::Vector3d> good = {a, b, c};
  ExpectDegenerate(good, {b, b, b}, "coincide");
  ExpectDegenerate(good, {b, b, b}, "target");

  // Collinear (exactly, and off the line by 1e-11 m, 1e-10 of its length).
  const Eigen::Vector3d direction = (b - a).normalized();
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 6; ++i) line.push_back(a + 0.05 * i * direction);
  ExpectDegenerate(line, transform(line), "collinear");
  ExpectDegenerate(line, transform(line), "source");
  std::vector<Eigen::Vector3d> nearly_line = line;
  nearly_line[2] += 1e-11 * direction.unitOrthogonal();
  ExpectDegenerate(nearly_line, transform(nearly_line), "collinear");
  ExpectDegenerate(good, {a, b, b + (b - a)}, "collinear");
  ExpectDegenerate(good, {a, b, b + (b - a)}, "target");
}

std::vector<double> BruteForceLeaveOneOut(const PointPairs& pairs,
                                          const std::vector<bool>& in_subset,
                                          bool with_scale) {
  const auto fit = [&](int excluded, Rigid3* rigid, double* scale) {
    std::vector<Eigen::Vector3d> source, target;
    for (int j = 0; j < pairs.size(); ++j) {
      if (!in_subset[j] || j == excluded) continue;
      source.push_back(pairs.source[j]);
      target.push_back(pairs.target[j]);
    }
    const std::optional<Rigid3> result =
        SeedTargetFromSource(source, target, with_scale, scale, nullptr);
    if (result) *rigid = *result;
    return result.has_value();
  };
  std::vector<double> errors(pairs.size(), std::nan(""));
  for (int i = 0; i < pairs.size(); ++i) {
    Rigid3 rigid;
    double scale = 1.0;
    if (!fit(in_subset[i] ? i : -1, &rigid, &scale)) continue;
    errors[i] = (scale * (rigid.rotation * pairs.source[i]) +
                 rigid.translation - pairs.target[i])
                    .norm();
  }
  return errors;
}

TEST(CheckPointSet, PointsExactlyOnAnAxisAreCollinear) {
  // A double zero eigenvalue: the closed-form 3x3 eigensolver put the second
  // singular value at 6e-5 of the first here, and the line passed.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 20; ++i) line.emplace_back(0.01 * i, 0, 0);
  std::string why;
  EXPECT_FALSE(CheckPointSet(line, "source", &why));
  EXPECT_NE(why.find("source points are collinear"), std::string::npos) << why;
  const Eigen::Vector3d spreads = PrincipalSpreads(line);
  EXPECT_NEAR(spreads[0], 0.01 * std::sqrt((20.0 * 20.0 - 1.0) / 12.0), 1e-15);
  EXPECT_LT(spreads[1], 1e-12);
  EXPECT_LT(spreads[2], 1e-12);
}

TEST(PrincipalSpreads, RmsSpreadAlongEachAxisLargestFirst) {
  // +-a along x, +-b along y, +-c along z (c > a > b), rotated: the RMS spreads
  // are a, b, c over sqrt(3) (two of the six points on each axis).
  const double a = 0.3, b = 0.1, c = 0.5;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  std::vector<Eigen::Vector3d> points;
  for (const double sign : {-1.0, 1.0}) {
    points.push_back(r * Eigen::Vector3d(sign * a, 0, 0));
    points.push_back(r * Eigen::Vector3d(0, sign * b, 0));
    points.push_back(r * Eigen::Vector3d(0, 0, sign * c));
  }
  const Eigen::Vector3d spreads = PrincipalSpreads(points);
  const double k = 1.0 / std::sqrt(3.0);
  EXPECT_NEAR(spreads[0], c * k, 1e-15);
  EXPECT_NEAR(spreads[1], a * k, 1e-15);
  EXPECT_NEAR(spreads[2], b * k, 1e-15);
  EXPECT_EQ(PrincipalSpreads({}), Eigen::Vector3d::Zero());
}

TEST(LeaveOneOutErrors, EqualsBruteForce) {
  // Downdated sums vs a fresh closed form: both exact to round-off on mm-sized
  // errors.
  constexpr double kLeaveOneOutTol = 1e-9;
  for (int trial = 0; trial < 10; ++trial) {
    const PointPairs pairs = NoisyPairs(40, RandomRigid3());
    std::vector<bool> in_subset(pairs.size(), true);
    if (trial % 2 == 1) {
      // Leave some pairs out of the subset: they are predicted by the fit on
      // the whole subset.
      std::bernoulli_distribution out(0.3);
      for (int i = 0; i < pairs.size(); ++i) in_subset[i] = !out(Random());
    }
    for (const bool with_scale : {false, true}) {
      const std::vector<double> actual =
          LeaveOneOutErrors(pairs.source, pairs.target, in_subset, with_scale);
      const std::vector<double> expected =
          BruteForceLeaveOneOut(pairs, in_subset, with_scale);
      ASSERT_EQ(actual.size(), expected.size());
      for (int i = 0; i < pairs.size(); ++i) {
        ASSERT_TRUE(std::isfinite(expected[i]));
        EXPECT_NEAR(actual[i], expected[i], kLeaveOneOutTol)
            << "pair " << i << (in_subset[i] ? " (in subset)" : " (outside)")
            << (with_scale ? " with scale" : "");
      }
    }
  }
}

TEST(LeaveOneOutErrors, OutsideTheSubsetUsesTheFullSubsetFit) {
  const PointPairs pairs = NoisyPairs(30, RandomRigid3());
  std::vector<bool> in_subset(pairs.size(), true);
  for (int i = 0; i < pairs.size(); i += 3) in_subset[i] = false;
  std::vector<Eigen::Vector3d> source, target;
  for (int i = 0; i < pairs.size(); ++i) {
    if (!in_subset[i]) continue;
    source.push_back(pairs.source[i]);
    target.push_back(pairs.target[i]);
  }
  const std::optional<Rigid3> fit =
      SeedTargetFromSource(source, target, false, nullptr, nullptr);
  ASSERT_TRUE(fit.has_value());
  const std::vector<double> errors =
      LeaveOneOutErrors(pairs.source, pairs.target, in_subset, false);
  for (int i = 0; i < pairs.size(); i += 3) {
    EXPECT_NEAR(errors[i],
                (*fit * pairs.source[i] - pairs.target[i]).norm(),
                kNoiseFreeTol);
  }
}

TEST(LeaveOneOutErrors, DegenerateSubsetsAreNaN) {
  const PointPairs pairs = NoisyPairs(10, RandomRigid3());
  // Subset of 3: removing one leaves 2, which fixes no rotation; the others are
  // predicted.
  std::vector<bool> three(pairs.size(), false);
  three[1] = three[4] = three[7] = true;
  const std::vector<double> errors =
      LeaveOneOutErrors(pairs.source, pairs.target, three, false);
  for (int i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(std::isnan(errors[i]), three[i]) << i;
  }
  // Fewer than 3 in the subset: nothing can be predicted.
  std::vector<bool> two(pairs.size(), false);
  two[0] = two[5] = true;
  for (const double error :
       LeaveOneOutErrors(pairs.source, pairs.target, two, false)) {
    EXPECT_TRUE(std::isnan(error));
  }
}

}  // namespace
}  // namespace calib
