#include "core/geometry/rigid3.h"

#include "core/parameter_blocks.h"
#include "tests/testing/random.h"

#include <ceres/manifold.h>
#include <ceres/manifold_test_utils.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;
using calib::testing::RandomRotation;

// Round-off of a handful of double operations on O(1) quantities.
constexpr double kRoundOffTol = 1e-12;
// Rotations and translations of O(1) after a few compositions / an SVD.
constexpr double kNoiseFreeTol = 1e-9;
constexpr double kPi = 3.14159265358979323846;
constexpr int kNumRandomTrials = 200;

Eigen::Vector3d RandomUnitVector() {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random()));
  } while (v.norm() < 1e-6);
  return v.normalized();
}

Eigen::Vector3d RandomVector(double sigma) {
  std::normal_distribution<double> normal(0.0, sigma);
  return Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random()));
}

Rigid3 RandomRigid3() { return Rigid3(RandomRotation(), RandomVector(1.0)); }

// Rotations by angle, translations by norm (COLMAP's Rigid3dNear).
void ExpectRigid3Near(const Rigid3& expected,
                      const Rigid3& actual,
                      double tolerance) {
  EXPECT_LE(RotationAngleBetween(expected.rotation, actual.rotation),
            tolerance);
  EXPECT_LE((expected.translation - actual.translation).norm(), tolerance);
}

TEST(Rigid3, Matrix4RoundTrip) {
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const Rigid3 target_from_source = RandomRigid3();
    const Eigen::Matrix4d matrix = target_from_source.ToMatrix4();
    EXPECT_EQ(matrix.bottomRows<1>(), Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0));
    EXPECT_LE((matrix.topRows<3>() - target_from_source.ToMatrix3x4()).norm(),
              0.0);
    // The matrix acts on points as the transform does.
    const Eigen::Vector3d p_in_source = RandomVector(1.0);
    EXPECT_LE(((matrix * p_in_source.homogeneous()).head<3>() -
               target_from_source * p_in_source)
                  .norm(),
              kRoundOffTol);

    Rigid3 read_back;
    ASSERT_TRUE(Rigid3FromMatrix4(matrix, &read_back));
    ExpectRigid3Near(target_from_source, read_back, kRoundOffTol);
  }
}

TEST(Rigid3, ComposeAndInverseIdentities) {
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const Rigid3 a_from_b = RandomRigid3();
    const Rigid3 b_from_c = RandomRigid3();
    const Rigid3 c_from_d = RandomRigid3();
    const Eigen::Vector3d p_in_c = RandomVector(1.0);

    ExpectRigid3Near(Rigid3(), a_from_b * a_from_b.Inverse(), kRoundOffTol);
    ExpectRigid3Near(Rigid3(), a_from_b.Inverse() * a_from_b, kRoundOffTol);
    ExpectRigid3Near(a_from_b, a_from_b.Inverse().Inverse(), kRoundOffTol);
    ExpectRigid3Near(a_from_b, a_from_b * Rigid3(), kRoundOffTol);
    ExpectRigid3Near((a_from_b * b_from_c) * c_from_d,
                     a_from_b * (b_from_c * c_from_d),
                     kRoundOffTol);
    ExpectRigid3Near((a_from_b * b_from_c).Inverse(),
                     b_from_c.Inverse() * a_from_b.Inverse(),
                     kRoundOffTol);
    EXPECT_LE(((a_from_b * b_from_c) * p_in_c - a_from_b * (b_from_c * p_in_c))
                  .norm(),
              kRoundOffTol);
    EXPECT_LE((a_from_b.Inverse() * (a_from_b * p_in_c) - p_in_c).norm(),
              kRoundOffTol);
    EXPECT_LE(((a_from_b * b_from_c).ToMatrix4() -
               a_from_b.ToMatrix4() * b_from_c.ToMatrix4())
                  .cwiseAbs()
                  .maxCoeff(),
              kRoundOffTol);
  }
}

TEST(Rigid3, ConstructorNormalizesTheQuaternion) {
  const Rigid3 rigid(Eigen::Quaterniond(2.0, 0.0, 0.0, 2.0),
                     Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_NEAR(rigid.rotation.norm(), 1.0, kRoundOffTol);
  EXPECT_NEAR(rigid.RotationVector().z(), kPi / 2.0, kRoundOffTol);
}

TEST(RotationVector, KnownValues) {
  // 90 degrees about z takes x to y.
  const Eigen::Quaterniond q =
      QuaternionFromRotationVector(Eigen::Vector3d(0.0, 0.0, kPi / 2.0));
  EXPECT_LE((q * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
            kRoundOffTol);
  EXPECT_LE(
      (RotationVectorFromQuaternion(Eigen::Quaterniond::Identity())).norm(),
      0.0);
  // Agrees with Eigen's AngleAxis.
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const Eigen::Vector3d axis = RandomUnitVector();
    const double angle =
        std::uniform_real_distribution<double>(0.0, kPi)(Random());
    const Eigen::Quaterniond expected(Eigen::AngleAxisd(angle, axis));
    EXPECT_LE(RotationAngleBetween(expected,
                                   QuaternionFromRotationVector(angle * axis)),
              kRoundOffTol);
  }
}

TEST(RotationVector, RoundTripOverRandomRotations) {
  std::vector<double> angles = {
      0.0, 1e-300, 1e-20, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 0.1, 1.0};
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    angles.push_back(
        std::uniform_real_distribution<double>(0.0, kPi)(Random()));
  }
  // Near pi (the round trip is unique for angles below pi).
  for (const double gap : {1e-3, 1e-6, 1e-9, 1e-12})
    angles.push_back(kPi - gap);
  for (const double angle : angles) {
    const Eigen::Vector3d rotation_vector = angle * RandomUnitVector();
    const Eigen::Quaterniond q = QuaternionFromRotationVector(rotation_vector);
    EXPECT_NEAR(q.norm(), 1.0, kRoundOffTol);
    const Eigen::Vector3d read_back = RotationVectorFromQuaternion(q);
    // Relative to the angle near 0 (the tiny-angle branches must keep full
    // precision), absolute elsewhere.
    const double tolerance =
        angle < 1.0 ? kRoundOffTol * std::max(angle, 1e-300) : kRoundOffTol;
    EXPECT_LE((read_back - rotation_vector).norm(), tolerance)
        << "angle " << angle;
    // And back to the same rotation.
    EXPECT_LE(RotationAngleBetween(q, QuaternionFromRotationVector(read_back)),
              kRoundOffTol);
  }
}

TEST(RotationVector, AngleExactlyPi) {
  // At pi, v and -v are the same rotation; either is a correct answer.
  const Eigen::Vector3d axis = RandomUnitVector();
  const Eigen::Vector3d read_back = RotationVectorFromQuaternion(
      Eigen::Quaterniond(0.0, axis.x(), axis.y(), axis.z()));
  EXPECT_NEAR(read_back.norm(), kPi, kRoundOffTol);
  EXPECT_NEAR(std::abs(read_back.normalized().dot(axis)), 1.0, kRoundOffTol);
}

TEST(RotationVector, QuaternionSignDoesNotMatter) {
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const Eigen::Quaterniond q = RandomRotation();
    const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
    const Eigen::Vector3d v = RotationVectorFromQuaternion(q);
    EXPECT_LE((RotationVectorFromQuaternion(minus_q) - v).norm(), kRoundOffTol);
    EXPECT_LE(v.norm(), kPi + kRoundOffTol);
  }
  // A tiny rotation stored with w < 0: still a tiny rotation vector, not one of
  // angle 2 pi.
  const Eigen::Quaterniond tiny =
      QuaternionFromRotationVector(Eigen::Vector3d(1e-10, 0.0, 0.0));
  const Eigen::Quaterniond minus_tiny(
      -tiny.w(), -tiny.x(), -tiny.y(), -tiny.z());
  EXPECT_LE((RotationVectorFromQuaternion(minus_tiny) -
             Eigen::Vector3d(1e-10, 0.0, 0.0))
                .norm(),
            1e-10 * kRoundOffTol);
}

TEST(RotationVector, UnnormalizedQuaternion) {
  const Eigen::Vector3d v(0.3, -0.2, 0.1);
  Eigen::Quaterniond q = QuaternionFromRotationVector(v);
  q.coeffs() *= 3.5;
  EXPECT_LE((RotationVectorFromQuaternion(q) - v).norm(), kRoundOffTol);
}

TEST(Rigid3FromMatrix4, RejectsNonFinite) {
  const Rigid3 untouched = RandomRigid3();
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    for (const auto& [row, col] :
         std::vector<std::array<int, 2>>{{0, 0}, {1, 3}, {3, 2}}) {
      Eigen::Matrix4d matrix = RandomRigid3().ToMatrix4();
      matrix(row, col) = bad;
      Rigid3 rigid = untouched;
      EXPECT_FALSE(Rigid3FromMatrix4(matrix, &rigid))
          << row << "," << col << " = " << bad;
      ExpectRigid3Near(untouched, rigid, 0.0);
    }
  }
}

TEST(Rigid3FromMatrix4, RejectsBadBottomRow) {
  const Eigen::Matrix4d good = RandomRigid3().ToMatrix4();
  for (int col = 0; col < 4; ++col) {
    Eigen::Matrix4d matrix = good;
    matrix(3, col) += 0.01;
    Rigid3 rigid;
    EXPECT_FALSE(Rigid3FromMatrix4(matrix, &rigid)) << "column " << col;
  }
  Eigen::Matrix4d scaled = 2.0 * good;
  Rigid3 rigid;
  EXPECT_FALSE(Rigid3FromMatrix4(scaled, &rigid));
}

TEST(Rigid3FromMatrix4, RejectsNonRotations) {
  const Rigid3 untouched = RandomRigid3();
  const Eigen::Matrix3d r = RandomRotation().toRotationMatrix();
  std::vector<Eigen::Matrix3d> bad_blocks;
  bad_blocks.push_back(1.01 * r);                 // scaled
  bad_blocks.push_back(Eigen::Matrix3d::Zero());  // singular
  bad_blocks.push_back(
      r * Eigen::Vector3d(1.0, 1.0, 1e-3).asDiagonal());  // squashed
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = 1e-3;
  bad_blocks.push_back(r * shear);  // sheared
  // Reflections: orthogonal, det -1.
  bad_blocks.push_back(r * Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal());
  bad_blocks.push_back(-r);
  for (size_t k = 0; k < bad_blocks.size(); ++k) {
    Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
    matrix.topLeftCorner<3, 3>() = bad_blocks[k];
    matrix.topRightCorner<3, 1>() = Eigen::Vector3d(0.1, 0.2, 0.3);
    Rigid3 rigid = untouched;
    EXPECT_FALSE(Rigid3FromMatrix4(matrix, &rigid)) << "case " << k << "\n"
                                                    << bad_blocks[k];
    ExpectRigid3Near(untouched, rigid, 0.0);
  }
}

TEST(Rigid3FromMatrix4, AcceptsRotationPrintedWithEightDecimals) {
  // A rotation printed with 8 decimals is off SO(3) by up to ~1e-8 per entry.
  constexpr double kPrintedTol = 1e-7;
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const Rigid3 target_from_source = RandomRigid3();
    const Eigen::Matrix4d rounded =
        (target_from_source.ToMatrix4() * 1e8).array().round().matrix() * 1e-8;
    Rigid3 read_back;
    ASSERT_TRUE(Rigid3FromMatrix4(rounded, &read_back)) << rounded;
    ExpectRigid3Near(target_from_source, read_back, kPrintedTol);
    // The result is an exact rotation, not the rounded block.
    const Eigen::Matrix3d r = read_back.rotation.toRotationMatrix();
    EXPECT_LE(
        (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
        kRoundOffTol);
  }
  // The lab's example, as printed.
  Eigen::Matrix4d lab;
  lab << 0.00609639, 0.00918406, 0.99993924, 0.46044048,  //
      -0.04944292, 0.99873755, -0.00887158, -0.13002717,  //
      -0.99875835, -0.04938583, 0.00654278, 0.61125747,   //
      0.0, 0.0, 0.0, 1.0;
  Rigid3 read_back;
  ASSERT_TRUE(Rigid3FromMatrix4(lab, &read_back));
  EXPECT_LE((read_back.ToMatrix4() - lab).cwiseAbs().maxCoeff(), kPrintedTol);
}

TEST(NearestRotation, OfANoisyRotation) {
  // Noise of 1e-3 per entry moves the nearest rotation by about that much.
  constexpr double kNoiseSigma = 1e-3;
  constexpr double kAngleBound = 10.0 * kNoiseSigma;
  std::normal_distribution<double> normal(0.0, kNoiseSigma);
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const Eigen::Matrix3d r = RandomRotation().toRotationMatrix();
    Eigen::Matrix3d noisy = r;
    for (int k = 0; k < 9; ++k) noisy(k) += normal(Random());
    const Eigen::Matrix3d nearest = NearestRotation(noisy);
    EXPECT_LE((nearest.transpose() * nearest - Eigen::Matrix3d::Identity())
                  .cwiseAbs()
                  .maxCoeff(),
              kRoundOffTol);
    EXPECT_NEAR(nearest.determinant(), 1.0, kRoundOffTol);
    EXPECT_LE(RotationAngleBetween(Eigen::Quaterniond(r),
                                   Eigen::Quaterniond(nearest)),
              kAngleBound);
    // Nearest in the Frobenius norm: at least as close as the true rotation,
    // and as close as any nearby rotation.
    EXPECT_LE((noisy - nearest).norm(), (noisy - r).norm() + kRoundOffTol);
    const Eigen::Matrix3d nudged =
        QuaternionFromRotationVector(1e-4 * RandomUnitVector())
            .toRotationMatrix() *
        nearest;
    EXPECT_LE((noisy - nearest).norm(), (noisy - nudged).norm());
  }
  // A rotation is its own nearest rotation; a reflection gives a proper
  // rotation.
  const Eigen::Matrix3d r = RandomRotation().toRotationMatrix();
  EXPECT_LE((NearestRotation(r) - r).cwiseAbs().maxCoeff(), kRoundOffTol);
  EXPECT_NEAR(NearestRotation(-r).determinant(), 1.0, kRoundOffTol);
}

TEST(SkewSymmetric, IsTheCrossProduct) {
  const Eigen::Vector3d v = RandomVector(1.0);
  const Eigen::Vector3d w = RandomVector(1.0);
  EXPECT_LE((SkewSymmetric(v) * w - v.cross(w)).norm(), kRoundOffTol);
  EXPECT_LE((SkewSymmetric(v) + SkewSymmetric(v).transpose()).norm(), 0.0);
}

// d RotationVector(exp(delta) exp(phi)) / d delta at delta = 0, by central
// differences.
Eigen::Matrix3d NumericLeftJacobianInverse(const Eigen::Vector3d& phi) {
  constexpr double kStep = 1e-6;
  const Eigen::Quaterniond exp_phi = QuaternionFromRotationVector(phi);
  Eigen::Matrix3d jacobian;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d delta = kStep * Eigen::Vector3d::Unit(k);
    const Eigen::Vector3d plus = RotationVectorFromQuaternion(
        QuaternionFromRotationVector(delta) * exp_phi);
    const Eigen::Vector3d minus = RotationVectorFromQuaternion(
        QuaternionFromRotationVector(-delta) * exp_phi);
    jacobian.col(k) = (plus - minus) / (2.0 * kStep);
  }
  return jacobian;
}

TEST(SO3LeftJacobianInverse, MatchesNumericJacobian) {
  // Central differences with step 1e-6: truncation ~1e-12 times the third
  // derivative, round-off ~1e-16 / 1e-6 = 1e-10; the third derivative grows
  // like 1/(pi - theta)^2, so stay below 3.
  constexpr double kNumericTol = 1e-8;
  std::vector<double> angles = {
      0.0, 1e-12, 1e-10, 1e-8, 1e-6, 1e-5, 9.9e-5, 1e-4, 1.01e-4, 1e-3};
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    angles.push_back(
        std::uniform_real_distribution<double>(0.0, 3.0)(Random()));
  }
  for (const double angle : angles) {
    const Eigen::Vector3d phi = angle * RandomUnitVector();
    const Eigen::Matrix3d expected = NumericLeftJacobianInverse(phi);
    const Eigen::Matrix3d actual = SO3LeftJacobianInverse(phi);
    EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), kNumericTol)
        << "angle " << angle << "\nanalytic\n"
        << actual << "\nnumeric\n"
        << expected;
    // The check tells left from right: J_r^-1 = (J_l^-1)^T differs by [phi]x.
    if (angle > 1e-3) {
      EXPECT_GT((actual.transpose() - expected).cwiseAbs().maxCoeff(),
                0.1 * angle);
    }
  }
}

TEST(SO3LeftJacobianInverse, KnownProperties) {
  EXPECT_LE((SO3LeftJacobianInverse(Eigen::Vector3d::Zero()) -
             Eigen::Matrix3d::Identity())
                .norm(),
            0.0);
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const double angle =
        std::uniform_real_distribution<double>(0.0, 3.0)(Random());
    const Eigen::Vector3d phi = angle * RandomUnitVector();
    const Eigen::Matrix3d j_inv = SO3LeftJacobianInverse(phi);
    // phi is its own axis: J^-1 phi = phi.
    EXPECT_LE((j_inv * phi - phi).norm(), kRoundOffTol);
  }
  // The small-angle series and the closed form meet at the 1e-4 switch.
  const Eigen::Vector3d axis = RandomUnitVector();
  EXPECT_LE((SO3LeftJacobianInverse((1e-4 - 1e-12) * axis) -
             SO3LeftJacobianInverse((1e-4 + 1e-12) * axis))
                .cwiseAbs()
                .maxCoeff(),
            kRoundOffTol);
}

TEST(RotationAngleBetween, KnownValues) {
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  EXPECT_EQ(RotationAngleBetween(identity, identity), 0.0);
  for (const double angle : {1e-10, 0.1, kPi / 2.0, 3.0, kPi}) {
    const Eigen::Vector3d axis = RandomUnitVector();
    const Eigen::Quaterniond a = RandomRotation();
    const Eigen::Quaterniond b = a * QuaternionFromRotationVector(angle * axis);
    EXPECT_NEAR(RotationAngleBetween(a, b), angle, kRoundOffTol) << angle;
    EXPECT_NEAR(RotationAngleBetween(b, a), angle, kRoundOffTol) << angle;
    // The sign of a quaternion is not a rotation.
    const Eigen::Quaterniond minus_b(-b.w(), -b.x(), -b.y(), -b.z());
    EXPECT_NEAR(RotationAngleBetween(a, minus_b), angle, kRoundOffTol) << angle;
  }
  // 90 degrees about x vs 90 degrees about y: 120 degrees apart.
  const Eigen::Quaterniond about_x(
      Eigen::AngleAxisd(kPi / 2.0, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond about_y(
      Eigen::AngleAxisd(kPi / 2.0, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(
      RotationAngleBetween(about_x, about_y), 2.0 * kPi / 3.0, kRoundOffTol);
  // Angle between is at most pi.
  EXPECT_NEAR(RotationAngleBetween(identity,
                                   QuaternionFromRotationVector(
                                       Eigen::Vector3d(0.0, 0.0, 1.5 * kPi))),
              0.5 * kPi,
              kRoundOffTol);
}

TEST(PoseBlock, Rigid3RoundTrip) {
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const Rigid3 target_from_source = RandomRigid3();
    const std::array<double, kPoseBlockSize> block =
        PoseBlockFromRigid3(target_from_source);
    // Layout [qx, qy, qz, qw, tx, ty, tz] (the quaternion is re-normalized on
    // the way).
    EXPECT_NEAR(block[kPoseQx], target_from_source.rotation.x(), kRoundOffTol);
    EXPECT_NEAR(block[kPoseQy], target_from_source.rotation.y(), kRoundOffTol);
    EXPECT_NEAR(block[kPoseQz], target_from_source.rotation.z(), kRoundOffTol);
    EXPECT_NEAR(block[kPoseQw], target_from_source.rotation.w(), kRoundOffTol);
    EXPECT_EQ(block[kPoseTx], target_from_source.translation.x());
    EXPECT_EQ(block[kPoseTy], target_from_source.translation.y());
    EXPECT_EQ(block[kPoseTz], target_from_source.translation.z());
    ExpectRigid3Near(
        target_from_source, Rigid3FromPoseBlock(block.data()), kRoundOffTol);
  }
  // An unnormalized quaternion is written normalized.
  Rigid3 unnormalized;
  unnormalized.rotation = Eigen::Quaterniond(0.0, 0.0, 0.0, 3.0);
  const std::array<double, kPoseBlockSize> block =
      PoseBlockFromRigid3(unnormalized);
  EXPECT_NEAR(block[kPoseQz], 1.0, kRoundOffTol);
}

// Ceres' generic manifold checks (manifold_test_utils.h): Plus(x, 0) = x,
// Minus(x, x) = 0, Minus(Plus(x, d), x) = d, Plus(x, Minus(y, x)) = y, and the
// Jacobians against numeric ones. Through the ceres::Manifold interface (the
// overrides called are the same) so that the ten matchers are instantiated once
// rather than once per manifold type: they made this the slowest test to
// compile.
void ExpectManifoldInvariants(const ceres::Manifold& manifold,
                              const ceres::Vector& x,
                              const ceres::Vector& delta,
                              const ceres::Vector& y) {
  // The macro names ceres' matchers and Vector unqualified.
  using ceres::HasCorrectMinusJacobianAt;
  using ceres::HasCorrectPlusJacobianAt;
  using ceres::HasCorrectRightMultiplyByPlusJacobianAt;
  using ceres::MinusPlusIsIdentityAt;
  using ceres::MinusPlusJacobianIsIdentityAt;
  using ceres::PlusMinusIsIdentityAt;
  using ceres::Vector;
  using ceres::XMinusXIsZeroAt;
  using ceres::XPlusZeroIsXAt;
  // Ceres' own manifold tests use 1e-9 (Ridders' numeric Jacobians are good to
  // ~1e-12).
  constexpr double kManifoldTol = 1e-9;
  EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kManifoldTol);
}

ceres::Vector QuaternionCoeffs(const Eigen::Quaterniond& q) {
  return q.coeffs();
}  // x y z w

// A tangent vector of norm below pi / 2: Minus(Plus(x, delta), x) = delta needs
// |delta| < pi.
ceres::Vector RandomTangent(int size) {
  ceres::Vector delta(size);
  std::normal_distribution<double> normal(0.0, 0.5);
  for (int k = 0; k < size; ++k) delta(k) = normal(Random());
  if (delta.head<3>().norm() > 1.5)
    delta.head<3>() *= 1.5 / delta.head<3>().norm();
  return delta;
}

TEST(PoseManifold, EigenQuaternionManifoldInvariantsHold) {
  const ceres::EigenQuaternionManifold manifold;
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    ExpectManifoldInvariants(manifold,
                             QuaternionCoeffs(RandomRotation()),
                             RandomTangent(3),
                             QuaternionCoeffs(RandomRotation()));
  }
}

TEST(PoseManifold, PoseManifoldInvariantsHold) {
  std::unique_ptr<ceres::Manifold> manifold(CreatePoseManifold());
  ASSERT_EQ(manifold->AmbientSize(), kPoseBlockSize);
  ASSERT_EQ(manifold->TangentSize(), kPoseTangentSize);
  const PoseManifold pose_manifold;
  for (int trial = 0; trial < kNumRandomTrials; ++trial) {
    const std::array<double, kPoseBlockSize> x =
        PoseBlockFromRigid3(RandomRigid3());
    const std::array<double, kPoseBlockSize> y =
        PoseBlockFromRigid3(RandomRigid3());
    ExpectManifoldInvariants(
        pose_manifold,
        Eigen::Map<const ceres::Vector>(x.data(), kPoseBlockSize),
        RandomTangent(kPoseTangentSize),
        Eigen::Map<const ceres::Vector>(y.data(), kPoseBlockSize));
  }
}

// parameter_blocks.h documents the tangent: delta_q is half the rotation vector
// of a rotation applied on the left (target frame), delta_t adds to the
// translation.
TEST(PoseManifold, TangentIsHalfTheLeftRotationVector) {
  const PoseManifold manifold;
  const Rigid3 target_from_source = RandomRigid3();
  const std::array<double, kPoseBlockSize> x =
      PoseBlockFromRigid3(target_from_source);
  const Eigen::Vector3d rotation_vector(0.02, -0.01, 0.03);
  const Eigen::Vector3d delta_t(0.1, 0.2, -0.3);
  Eigen::Matrix<double, kPoseTangentSize, 1> delta;
  delta << 0.5 * rotation_vector, delta_t;
  std::array<double, kPoseBlockSize> x_plus_delta;
  ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), x_plus_delta.data()));
  const Rigid3 moved = Rigid3FromPoseBlock(x_plus_delta.data());
  EXPECT_LE(RotationAngleBetween(QuaternionFromRotationVector(rotation_vector) *
                                     target_from_source.rotation,
                                 moved.rotation),
            kRoundOffTol);
  EXPECT_LE(
      (moved.translation - (target_from_source.translation + delta_t)).norm(),
      kRoundOffTol);
}

}  // namespace
}  // namespace calib
