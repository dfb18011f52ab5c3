#include "core/solvers/hand_eye.h"

#include "core/solvers/decompositions.h"

#include <Eigen/Eigenvalues>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace calib {
namespace {

// The decompositions here are dynamic-size (MatrixXd) on purpose: one
// instantiation of JacobiSVD and of SelfAdjointEigenSolver instead of one per
// fixed size (3, 6, 8, 9), which made this file the second slowest of the
// project to compile (35 s); the JacobiSVD one is compiled once for all its
// users (core/solvers/decompositions.h).

// A pair's rotation below this (rad) carries no axis at all: it adds nothing to
// the rotation step. (The user-facing threshold is min_rotation_deg of the pair
// selection; this one only catches data that rotate not at all.)
constexpr double kNoRotationRad = 1e-6;
// Second singular value of M = sum beta alpha^T over the first below which
// the rotation axes of the pairs are all parallel. Exactly parallel axes give
// ~1e-16; two axes 0.01 deg apart give ~2e-4.
constexpr double kParallelAxesRatio = 1e-6;
// Smallest over largest eigenvalue of a translation step's normal matrix
// (squared singular values) below which a direction of the translation is not
// determined.
constexpr double kTranslationRankRatio = 1e-12;
// Shah: relative gap between the largest two singular values of
// sum R_C (x) R_A below which the rotations are not determined (the gap grows
// with the square of the spread of the rotation axes).
constexpr double kShahGapRatio = 1e-10;

constexpr double kDegToRad = M_PI / 180.0;

std::nullopt_t Fail(const std::string& reason, std::string* why) {
  if (why != nullptr) *why = reason;
  return std::nullopt;
}

// Lexicographic key of a station: A translation, A rotation, then C.
std::array<double, 14> StationKey(const Rigid3& a, const Rigid3& c) {
  return {a.translation.x(),
          a.translation.y(),
          a.translation.z(),
          a.rotation.x(),
          a.rotation.y(),
          a.rotation.z(),
          a.rotation.w(),
          c.translation.x(),
          c.translation.y(),
          c.translation.z(),
          c.rotation.x(),
          c.rotation.y(),
          c.rotation.z(),
          c.rotation.w()};
}

// Indices of the stations in the canonical order (depends only on the data;
// identical stations keep their input order, which does not change a result).
std::vector<int> CanonicalOrder(const std::vector<Rigid3>& a,
                                const std::vector<Rigid3>& c) {
  std::vector<std::array<double, 14>> keys(a.size());
  for (size_t k = 0; k < a.size(); ++k) keys[k] = StationKey(a[k], c[k]);
  std::vector<int> order(a.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&keys](int l, int r) {
    return keys[l] < keys[r];
  });
  return order;
}

// A quaternion with w >= 0 (the same rotation).
Eigen::Quaterniond PositiveW(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

// Checks shared by the AX = XB methods: enough rotating pairs, and axes not all
// parallel.
bool CheckPairs(const std::vector<MotionPair>& pairs, std::string* why) {
  if (pairs.size() < 2) {
    Fail("fewer than 2 motion pairs (" + std::to_string(pairs.size()) +
             "); pairs rotating less than min_rotation_deg are skipped",
         why);
    return false;
  }
  int rotating = 0;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const MotionPair& p : pairs) {
    const Eigen::Vector3d alpha = p.a.RotationVector();
    const Eigen::Vector3d beta = p.b.RotationVector();
    if (alpha.norm() > kNoRotationRad && beta.norm() > kNoRotationRad)
      ++rotating;
    m.noalias() += beta * alpha.transpose();
  }
  if (rotating == 0) {
    Fail("no motion pair rotates (all " + std::to_string(pairs.size()) +
             " pairs are pure translations); the rotation is not determined",
         why);
    return false;
  }
  const Eigen::Vector3d s =
      Eigen::JacobiSVD<Eigen::MatrixXd>(Eigen::MatrixXd(m)).singularValues();
  if (rotating < 2 || !(s(1) > kParallelAxesRatio * s(0))) {
    Fail(
        "all motion pairs rotate about one axis; the rotation about it and the "
        "translation along it are not determined",
        why);
    return false;
  }
  return true;
}

// t_X of (R_A - I) t_X = R_X t_B - t_A by least squares over the pairs.
std::optional<Eigen::Vector3d> SolveTranslation(
    const std::vector<MotionPair>& pairs,
    const Eigen::Matrix3d& r_x,
    std::string* why) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const MotionPair& p : pairs) {
    const Eigen::Matrix3d c =
        p.a.rotation.toRotationMatrix() - Eigen::Matrix3d::Identity();
    const Eigen::Vector3d d = r_x * p.b.translation - p.a.translation;
    normal.noalias() += c.transpose() * c;
    rhs.noalias() += c.transpose() * d;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{
      Eigen::MatrixXd(normal)};
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  if (!(ev(0) > kTranslationRankRatio * ev(2)))
    return Fail(
        "all motion pairs rotate about one axis; the translation along "
        "it is not determined",
        why);
  // Solve in the eigenbasis (the matrix is symmetric positive definite here).
  const Eigen::Matrix3d& v = eig.eigenvectors();
  return Eigen::Vector3d(v * ((v.transpose() * rhs).cwiseQuotient(ev)));
}

std::optional<Rigid3> WithTranslation(const std::vector<MotionPair>& pairs,
                                      const Eigen::Matrix3d& r_x,
                                      std::string* why) {
  const std::optional<Eigen::Vector3d> t = SolveTranslation(pairs, r_x, why);
  if (!t) return std::nullopt;
  return Rigid3(Eigen::Quaterniond(r_x), *t);
}

std::optional<Rigid3> SolveParkMartin(const std::vector<MotionPair>& pairs,
                                      std::string* why) {
  // alpha = R_X beta for every pair; R_X maximises sum alpha^T R_X beta =
  // tr(R_X M), M = sum beta alpha^T: R_X = V diag(1, 1, det) U^T with
  // M = U S V^T. This equals (M^T M)^-1/2 M^T when M has full rank and also
  // serves rank 2 (two axes).
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const MotionPair& p : pairs)
    m.noalias() += p.b.RotationVector() * p.a.RotationVector().transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(
      Eigen::MatrixXd(m), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0)
    d(2, 2) = -1.0;
  const Eigen::Matrix3d r_x = svd.matrixV() * d * svd.matrixU().transpose();
  return WithTranslation(pairs, r_x, why);
}

std::optional<Rigid3> SolveTsaiLenz(const std::vector<MotionPair>& pairs,
                                    std::string* why) {
  // p = 2 sin(theta / 2) axis = 2 vec(q) with q.w >= 0;
  // skew(p_A + p_B) p' = p_B - p_A with p' = tan(theta_X / 2) axis_X.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const MotionPair& p : pairs) {
    const Eigen::Vector3d p_a = 2.0 * PositiveW(p.a.rotation).vec();
    const Eigen::Vector3d p_b = 2.0 * PositiveW(p.b.rotation).vec();
    const Eigen::Matrix3d s = SkewSymmetric(p_a + p_b);
    normal.noalias() += s.transpose() * s;
    rhs.noalias() += s.transpose() * (p_b - p_a);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{
      Eigen::MatrixXd(normal)};
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (!(ev(0) > kTranslationRankRatio * ev(2)))
    return Fail(
        "all motion pairs rotate about one axis; the rotation about it "
        "is not determined",
        why);
  const Eigen::Matrix3d& v = eig.eigenvectors();
  const Eigen::Vector3d p_prime = v * ((v.transpose() * rhs).cwiseQuotient(ev));
  // p_X = 2 p' / sqrt(1 + |p'|^2);
  // R_X = (1 - |p_X|^2 / 2) I + (p_X p_X^T + sqrt(4 - |p_X|^2) [p_X]x) / 2.
  const Eigen::Vector3d p_x =
      2.0 * p_prime / std::sqrt(1.0 + p_prime.squaredNorm());
  const double n2 = p_x.squaredNorm();
  const Eigen::Matrix3d r_x =
      (1.0 - 0.5 * n2) * Eigen::Matrix3d::Identity() +
      0.5 * (p_x * p_x.transpose() +
             std::sqrt(std::max(0.0, 4.0 - n2)) * SkewSymmetric(p_x));
  return WithTranslation(pairs, r_x, why);
}

// The dual quaternion (q, q') of a rigid transform, scalar first:
// q' = 1/2 (0, t) q.
void DualQuaternion(const Rigid3& t,
                    const Eigen::Quaterniond& q,
                    Eigen::Vector4d* real,
                    Eigen::Vector4d* dual) {
  const Eigen::Quaterniond tq(
      0.0, t.translation.x(), t.translation.y(), t.translation.z());
  const Eigen::Quaterniond d = tq * q;
  *real << q.w(), q.x(), q.y(), q.z();
  *dual << 0.5 * d.w(), 0.5 * d.x(), 0.5 * d.y(), 0.5 * d.z();
}

std::optional<Rigid3> SolveDaniilidis(const std::vector<MotionPair>& pairs,
                                      std::string* why) {
  // Daniilidis 1999, eq. (31): per pair the 6x8 block
  //   [a - b    [a + b]x    0        0       ]
  //   [a' - b'  [a' + b']x  a - b    [a + b]x]  [q; q'] = 0,
  // accumulated as the 8x8 normal matrix T^T T (its eigenvectors are the
  // right singular vectors of the stack T).
  Eigen::Matrix<double, 8, 8> normal = Eigen::Matrix<double, 8, 8>::Zero();
  for (const MotionPair& p : pairs) {
    Eigen::Vector4d qa, qa_d, qb, qb_d;
    DualQuaternion(p.a, PositiveW(p.a.rotation), &qa, &qa_d);
    DualQuaternion(p.b, PositiveW(p.b.rotation), &qb, &qb_d);
    const Eigen::Vector3d a = qa.tail<3>(), b = qb.tail<3>();
    const Eigen::Vector3d ad = qa_d.tail<3>(), bd = qb_d.tail<3>();
    Eigen::Matrix<double, 6, 8> s = Eigen::Matrix<double, 6, 8>::Zero();
    s.block<3, 1>(0, 0) = a - b;
    s.block<3, 3>(0, 1) = SkewSymmetric(a + b);
    s.block<3, 1>(3, 0) = ad - bd;
    s.block<3, 3>(3, 1) = SkewSymmetric(ad + bd);
    s.block<3, 1>(3, 4) = a - b;
    s.block<3, 3>(3, 5) = SkewSymmetric(a + b);
    normal.noalias() += s.transpose() * s;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{
      Eigen::MatrixXd(normal)};
  const Eigen::VectorXd ev = eig.eigenvalues();  // ascending
  if (!(ev(2) > kTranslationRankRatio * ev(7)))
    return Fail(
        "all motion pairs rotate about one axis; the null space of the "
        "dual-quaternion constraints is more than 2-dimensional",
        why);
  const Eigen::Vector4d u1 = eig.eigenvectors().col(1).head<4>();
  const Eigen::Vector4d v1 = eig.eigenvectors().col(1).tail<4>();
  const Eigen::Vector4d u2 = eig.eigenvectors().col(0).head<4>();
  const Eigen::Vector4d v2 = eig.eigenvectors().col(0).tail<4>();
  // (l1 u1 + l2 u2) . (l1 v1 + l2 v2) = 0 (eq. 34) and |l1 u1 + l2 u2| = 1
  // (eq. 35).
  const double qa = u1.dot(v1);
  const double qb = u1.dot(v2) + u2.dot(v1);
  const double qc = u2.dot(v2);
  // The two roots as directions (l1, l2): of qa s^2 + qb s + qc = 0 in
  // s = l1 / l2 when |qa| >= |qc|, else of qc r^2 + qb r + qa = 0 in
  // r = l2 / l1, so that the leading coefficient is never the small one; the
  // stable pair of root formulas avoids cancellation.
  const double disc = std::sqrt(std::max(0.0, qb * qb - 4.0 * qa * qc));
  const double root_num = -qb - std::copysign(disc, qb);
  std::array<Eigen::Vector2d, 2> directions;
  if (qa == 0.0 && qc == 0.0) {
    // qb l1 l2 = 0: one of the two vectors alone.
    directions = {Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 1.0)};
  } else if (std::abs(qa) >= std::abs(qc)) {
    const double s1 = root_num / (2.0 * qa);
    directions = {Eigen::Vector2d(s1, 1.0),
                  root_num != 0.0 ? Eigen::Vector2d(2.0 * qc / root_num, 1.0)
                                  : Eigen::Vector2d(1.0, 0.0)};
  } else {
    const double r1 = root_num / (2.0 * qc);
    directions = {Eigen::Vector2d(1.0, r1),
                  root_num != 0.0 ? Eigen::Vector2d(1.0, 2.0 * qa / root_num)
                                  : Eigen::Vector2d(0.0, 1.0)};
  }
  // Of the two, the one whose unit combination has the larger real part: the
  // other lies (noise-free: exactly) along the pure-dual direction (0, q) of
  // the null space, which no scaling makes a unit real part (Daniilidis picks
  // the larger |s u1 + u2|^2, which is not invariant to the choice of
  // parameter and failed on 1 of 200 noisy data sets).
  double best = -1.0;
  double l1 = 0.0, l2 = 0.0;
  for (const Eigen::Vector2d& dir : directions) {
    const Eigen::Vector2d d = dir.normalized();
    const double real2 = (d(0) * u1 + d(1) * u2).squaredNorm();
    if (real2 > best) {
      best = real2;
      l1 = d(0) / std::sqrt(real2);
      l2 = d(1) / std::sqrt(real2);
    }
  }
  if (!(best > 0.0))
    return Fail("the dual-quaternion null space holds no rotation", why);
  const Eigen::Vector4d q = l1 * u1 + l2 * u2;
  const Eigen::Vector4d qd = l1 * v1 + l2 * v2;
  const Eigen::Quaterniond real(q(0), q(1), q(2), q(3));
  const Eigen::Quaterniond dual(qd(0), qd(1), qd(2), qd(3));
  // t = 2 q' q^*.
  const Eigen::Quaterniond t = dual * real.conjugate();
  return Rigid3(real, 2.0 * t.vec());
}

}  // namespace

std::optional<HandEyeSetup> HandEyeSetupFromName(const std::string& name) {
  if (name == "eye_in_hand") return HandEyeSetup::kEyeInHand;
  if (name == "eye_to_hand") return HandEyeSetup::kEyeToHand;
  return std::nullopt;
}

std::string HandEyeSetupName(HandEyeSetup setup) {
  switch (setup) {
    case HandEyeSetup::kEyeInHand:
      return "eye_in_hand";
    case HandEyeSetup::kEyeToHand:
      return "eye_to_hand";
  }
  LOG(FATAL) << "unknown HandEyeSetup " << static_cast<int>(setup);
  return "";
}

Rigid3 StationC(HandEyeSetup setup, const Rigid3& camera_from_target) {
  return setup == HandEyeSetup::kEyeInHand ? camera_from_target.Inverse()
                                           : camera_from_target;
}

std::vector<MotionPair> SelectMotionPairs(const std::vector<Rigid3>& a,
                                          const std::vector<Rigid3>& c,
                                          const MotionPairOptions& options,
                                          int* num_skipped) {
  CHECK_EQ(a.size(), c.size()) << "SelectMotionPairs: A and C differ in size";
  if (num_skipped != nullptr) *num_skipped = 0;
  const int m = static_cast<int>(a.size());
  const std::vector<int> order = CanonicalOrder(a, c);
  // Pairs as canonical positions (p < q).
  std::vector<std::pair<int, int>> positions;
  if (m <= options.max_stations_all_pairs) {
    positions.reserve(static_cast<size_t>(m) * (m - 1) / 2);
    for (int p = 0; p < m; ++p)
      for (int q = p + 1; q < m; ++q) positions.emplace_back(p, q);
  } else {
    // Strides 1..(m-1)/2 (so that no unordered pair repeats), spread evenly;
    // each stride pairs every station once.
    const int max_stride = (m - 1) / 2;
    const int k = std::clamp(options.pairs_per_station, 1, max_stride);
    std::vector<int> strides;
    for (int s = 0; s < k; ++s) {
      const int stride =
          k == 1
              ? 1
              : 1 + static_cast<int>(std::lround(static_cast<double>(s) *
                                                 (max_stride - 1) / (k - 1)));
      if (strides.empty() || stride != strides.back())
        strides.push_back(stride);
    }
    positions.reserve(static_cast<size_t>(m) * strides.size());
    for (const int stride : strides)
      for (int p = 0; p < m; ++p) {
        const int q = (p + stride) % m;
        positions.emplace_back(std::min(p, q), std::max(p, q));
      }
    std::sort(positions.begin(), positions.end());
  }
  const double min_rad = options.min_rotation_deg * kDegToRad;
  std::vector<MotionPair> pairs;
  pairs.reserve(positions.size());
  for (const auto& [p, q] : positions) {
    MotionPair pair;
    pair.i = order[p];
    pair.j = order[q];
    pair.a = a[pair.j].Inverse() * a[pair.i];
    pair.b = c[pair.j].Inverse() * c[pair.i];
    if (pair.a.RotationVector().norm() < min_rad ||
        pair.b.RotationVector().norm() < min_rad) {
      if (num_skipped != nullptr) ++*num_skipped;
      continue;
    }
    pairs.push_back(pair);
  }
  return pairs;
}

std::string AxxbMethodName(AxxbMethod method) {
  switch (method) {
    case AxxbMethod::kParkMartin:
      return "park";
    case AxxbMethod::kTsaiLenz:
      return "tsai";
    case AxxbMethod::kDaniilidis:
      return "daniilidis";
  }
  LOG(FATAL) << "unknown AxxbMethod " << static_cast<int>(method);
  return "";
}

std::optional<Rigid3> SolveAxxb(AxxbMethod method,
                                const std::vector<MotionPair>& pairs,
                                std::string* why) {
  if (!CheckPairs(pairs, why)) return std::nullopt;
  switch (method) {
    case AxxbMethod::kParkMartin:
      return SolveParkMartin(pairs, why);
    case AxxbMethod::kTsaiLenz:
      return SolveTsaiLenz(pairs, why);
    case AxxbMethod::kDaniilidis:
      return SolveDaniilidis(pairs, why);
  }
  return Fail("unknown AxxbMethod " + std::to_string(static_cast<int>(method)),
              why);
}

Rigid3 SolveYGivenX(const std::vector<Rigid3>& a,
                    const std::vector<Rigid3>& c,
                    const Rigid3& x) {
  CHECK_EQ(a.size(), c.size()) << "SolveYGivenX: A and C differ in size";
  CHECK(!a.empty()) << "SolveYGivenX: no stations";
  const Eigen::Matrix3d r_x = x.rotation.toRotationMatrix();
  Eigen::Matrix3d sum_r = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero();
  for (const int k : CanonicalOrder(a, c)) {
    sum_r.noalias() += a[k].rotation.toRotationMatrix() * r_x *
                       c[k].rotation.toRotationMatrix().transpose();
    sum_t += (a[k] * x * c[k].Inverse()).translation;
  }
  return Rigid3(Eigen::Quaterniond(NearestRotation(sum_r)),
                sum_t / static_cast<double>(a.size()));
}

std::optional<std::pair<Rigid3, Rigid3>> SolveAxybShah(
    const std::vector<Rigid3>& a,
    const std::vector<Rigid3>& c,
    std::string* why) {
  CHECK_EQ(a.size(), c.size()) << "SolveAxybShah: A and C differ in size";
  if (a.size() < 3)
    return Fail("fewer than 3 stations (" + std::to_string(a.size()) + ")",
                why);
  const std::vector<int> order = CanonicalOrder(a, c);
  // R_A R_X = R_Y R_C, i.e. [I (x) R_A, -(R_C^T (x) I)] [vec R_X; vec R_Y] = 0
  // (column-major vec). Each block row is orthogonal up to the sign, so the
  // smallest eigenvector of the 18x18 normal matrix [M I, -K^T; -K, M I] is
  // (v, u) / sqrt(2) with (u, v) the largest singular pair of
  // K = sum R_C (x) R_A (vec R_Y = (R_C (x) R_A) vec R_X): that 9x9 SVD is
  // what is computed (Shah 2013 sec. III).
  Eigen::Matrix<double, 9, 9> k = Eigen::Matrix<double, 9, 9>::Zero();
  for (const int i : order) {
    const Eigen::Matrix3d r_a = a[i].rotation.toRotationMatrix();
    const Eigen::Matrix3d r_c = c[i].rotation.toRotationMatrix();
    for (int col = 0; col < 3; ++col)
      for (int row = 0; row < 3; ++row)
        k.block<3, 3>(3 * row, 3 * col) += r_c(row, col) * r_a;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(
      Eigen::MatrixXd(k), Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  if (!(s(0) - s(1) > kShahGapRatio * s(0)))
    return Fail(
        "the stations' relative rotations are all about one axis (or "
        "there are none); the rotations of X and Y are not determined",
        why);
  Eigen::VectorXd vx = svd.matrixV().col(0);
  Eigen::VectorXd vy = svd.matrixU().col(0);
  Eigen::Matrix3d mx = Eigen::Map<const Eigen::Matrix3d>(vx.data());
  Eigen::Matrix3d my = Eigen::Map<const Eigen::Matrix3d>(vy.data());
  if (mx.determinant() < 0.0) {
    mx = -mx;
    my = -my;
  }
  const double det_x = mx.determinant(), det_y = my.determinant();
  if (!(det_x > 0.0) || !(det_y > 0.0))
    return Fail("the rotation null vector is not a pair of rotations (det X " +
                    std::to_string(det_x) + ", det Y " + std::to_string(det_y) +
                    ")",
                why);
  const Eigen::Matrix3d r_x = NearestRotation(mx / std::cbrt(det_x));
  const Eigen::Matrix3d r_y = NearestRotation(my / std::cbrt(det_y));
  // [R_A, -I] [t_X; t_Y] = R_Y t_C - t_A.
  Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  for (const int i : order) {
    Eigen::Matrix<double, 3, 6> row;
    row.leftCols<3>() = a[i].rotation.toRotationMatrix();
    row.rightCols<3>() = -Eigen::Matrix3d::Identity();
    const Eigen::Vector3d d = r_y * c[i].translation - a[i].translation;
    normal.noalias() += row.transpose() * row;
    rhs.noalias() += row.transpose() * d;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{
      Eigen::MatrixXd(normal)};
  const Eigen::VectorXd ev = eig.eigenvalues();
  if (!(ev(0) > kTranslationRankRatio * ev(5)))
    return Fail(
        "the stations' relative rotations are all about one axis; the "
        "translations along it are not determined",
        why);
  const Eigen::MatrixXd& v = eig.eigenvectors();
  const Eigen::VectorXd t = v * ((v.transpose() * rhs).cwiseQuotient(ev));
  return std::make_pair(Rigid3(Eigen::Quaterniond(r_x), t.head<3>()),
                        Rigid3(Eigen::Quaterniond(r_y), t.tail<3>()));
}

}  // namespace calib
