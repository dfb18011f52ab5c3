#include "core/synthetic/clouds.h"

#include "tests/testing/random.h"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

const CloudShape kShapes[] = {
    CloudShape::kStructured, CloudShape::kPlane, CloudShape::kCylinder};

// Noise-free points mapped through a transform of ~1 m: round-off only.
constexpr double kNoiseFreeTol = 1e-12;

SyntheticCloudsOptions NoiseFree(CloudShape shape, int num_points) {
  SyntheticCloudsOptions options;
  options.shape = shape;
  options.num_points = num_points;
  options.noise_m = 0.0;
  return options;
}

std::vector<Eigen::Vector3d> Mapped(const Rigid3& t,
                                    const std::vector<Eigen::Vector3d>& p) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(p.size());
  for (const Eigen::Vector3d& q : p) out.push_back(t * q);
  return out;
}

// Brute force: the squared distance from `query` to the nearest of `points`.
double NearestSquaredDistance(const Eigen::Vector3d& query,
                              const std::vector<Eigen::Vector3d>& points) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : points)
    best = std::min(best, (p - query).squaredNorm());
  return best;
}

// Eigenvalues (ascending) of sum [(p x n) / r; n] [(p x n) / r; n]^T / N,
// p centred, r the RMS radius: how well point-to-plane ICP constrains each
// direction of a small motion.
Eigen::Matrix<double, 6, 1> ConstraintEigenvalues(
    const std::vector<Eigen::Vector3d>& points,
    const std::vector<Eigen::Vector3d>& normals) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centroid += p;
  centroid /= points.size();
  double r2 = 0.0;
  for (const Eigen::Vector3d& p : points) r2 += (p - centroid).squaredNorm();
  const double r = std::sqrt(r2 / points.size());
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Matrix<double, 6, 1> j;
    j << (points[i] - centroid).cross(normals[i]) / r, normals[i];
    m += j * j.transpose();
  }
  m /= points.size();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(m)
      .eigenvalues();
}

TEST(MakeSyntheticClouds, PointCountsAndSizes) {
  for (const CloudShape shape : kShapes) {
    SCOPED_TRACE(static_cast<int>(shape));
    constexpr int kN = 3000;
    const SyntheticClouds full =
        MakeSyntheticClouds(NoiseFree(shape, kN), &Random());
    EXPECT_EQ(full.source.size(), kN);
    EXPECT_EQ(full.target.size(), kN);
    SyntheticCloudsOptions options = NoiseFree(shape, kN);
    options.overlap = 0.5;
    const SyntheticClouds cut = MakeSyntheticClouds(options, &Random());
    // Each cloud keeps ~0.75 N: binomial spread sqrt(N 0.75 0.25) ~ 24;
    // 5 of those.
    const double expected = 0.75 * kN;
    const double tol = 5.0 * std::sqrt(kN * 0.75 * 0.25);
    EXPECT_NEAR(cut.source.size(), expected, tol);
    EXPECT_NEAR(cut.target.size(), expected, tol);
    for (const SyntheticClouds* c : {&full, &cut}) {
      EXPECT_EQ(c->source_true_normals.size(), c->source.points.size());
      EXPECT_EQ(c->target_true_normals.size(), c->target.points.size());
      EXPECT_EQ(c->source_is_outlier.size(), c->source.points.size());
      EXPECT_EQ(c->target_is_outlier.size(), c->target.points.size());
      EXPECT_FALSE(c->source.has_normals());
      EXPECT_FALSE(c->target.has_normals());
    }
  }
}

TEST(MakeSyntheticClouds, SizeIsTheDiagonalOfTheShape) {
  EXPECT_NEAR(
      MakeSyntheticClouds(NoiseFree(CloudShape::kPlane, 10), &Random()).size_m,
      std::sqrt(1.0 + 0.8 * 0.8),
      1e-12);
  SyntheticCloudsOptions options = NoiseFree(CloudShape::kCylinder, 10);
  options.scale = 2.0;
  EXPECT_NEAR(MakeSyntheticClouds(options, &Random()).size_m,
              2.0 * std::sqrt(1.0 + 2.0 * 0.4 * 0.4),
              1e-12);
  // Structured: the samples' bounding box fills the shape's (the field's
  // corners, the box's top, the dome's top are all sampled at 20k points to
  // within a few mm).
  options = NoiseFree(CloudShape::kStructured, 20000);
  options.scale = 0.5;
  const SyntheticClouds c = MakeSyntheticClouds(options, &Random());
  Eigen::Vector3d lo = c.target.points[0], hi = lo;
  for (const Eigen::Vector3d& p : c.target.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  EXPECT_LE((hi - lo).norm(), c.size_m + 1e-12);
  EXPECT_GE((hi - lo).norm(), 0.98 * c.size_m);
  EXPECT_NEAR(hi.x() - lo.x(), 0.5 * 1.0, 0.01);
  EXPECT_NEAR(hi.y() - lo.y(), 0.5 * 0.6, 0.01);
}

TEST(MakeSyntheticClouds, TruthMapsSourceOntoTheSurface) {
  for (const double scale : {1.0, 3.0}) {
    SCOPED_TRACE(scale);
    SyntheticCloudsOptions options = NoiseFree(CloudShape::kPlane, 2000);
    options.scale = scale;
    const SyntheticClouds plane = MakeSyntheticClouds(options, &Random());
    for (const Eigen::Vector3d& p :
         Mapped(plane.target_from_source, plane.source.points)) {
      ASSERT_NEAR(p.z(), 0.0, kNoiseFreeTol * scale);
      ASSERT_LE(std::abs(p.x()), 0.5 * scale + kNoiseFreeTol);
      ASSERT_LE(std::abs(p.y()), 0.4 * scale + kNoiseFreeTol);
    }
    options.shape = CloudShape::kCylinder;
    const SyntheticClouds cylinder = MakeSyntheticClouds(options, &Random());
    for (const Eigen::Vector3d& p :
         Mapped(cylinder.target_from_source, cylinder.source.points)) {
      ASSERT_NEAR(p.tail<2>().norm(), 0.2 * scale, kNoiseFreeTol * scale);
      ASSERT_LE(std::abs(p.x()), 0.5 * scale + kNoiseFreeTol);
    }
    for (const Eigen::Vector3d& p : cylinder.target.points)
      ASSERT_NEAR(p.tail<2>().norm(), 0.2 * scale, kNoiseFreeTol * scale);
  }
  // Structured (independent samples): every mapped source point lies among
  // the target's samples of the same surface. 4000 points on ~0.75 m^2: mean
  // spacing ~7 mm; 2 cm leaves exp(-rho pi d^2) ~ 1e-4 of points without a
  // neighbour, while the truth off by 2 deg or 2 cm leaves most.
  SyntheticCloudsOptions options = NoiseFree(CloudShape::kStructured, 4000);
  options.target_from_source =
      Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(
                 2.5, Eigen::Vector3d(-1.0, 0.3, 0.5).normalized())),
             Eigen::Vector3d(1.0, 2.0, -0.5));
  const SyntheticClouds c = MakeSyntheticClouds(options, &Random());
  const std::vector<Eigen::Vector3d> mapped =
      Mapped(c.target_from_source, c.source.points);
  const Rigid3 off(
      QuaternionFromRotationVector(Eigen::Vector3d(0.0, 0.0, 0.035)),
      Eigen::Vector3d(0.0, 0.0, 0.02));
  int near = 0, near_off = 0;
  for (int i = 0; i < 400; ++i) {
    near += NearestSquaredDistance(mapped[i], c.target.points) < 4e-4;
    near_off += NearestSquaredDistance(off * mapped[i], c.target.points) < 4e-4;
  }
  EXPECT_GE(near, 398);
  EXPECT_LE(near_off, 200);
}

TEST(MakeSyntheticClouds, OverlapIsTheSharedFractionOfTheArea) {
  for (const CloudShape shape : kShapes) {
    for (const double overlap : {0.3, 0.7}) {
      SCOPED_TRACE(static_cast<int>(shape));
      SCOPED_TRACE(overlap);
      SyntheticCloudsOptions options = NoiseFree(shape, 6000);
      options.overlap = overlap;
      const SyntheticClouds c = MakeSyntheticClouds(options, &Random());
      const std::vector<Eigen::Vector3d> source_in_target =
          Mapped(c.target_from_source, c.source.points);
      // The target points within d = 2.5 cm of a source point: the shared
      // part (points there miss a neighbour with probability exp(-rho pi
      // d^2) < 1e-4 at the cylinder's ~5000 points per m^2, the sparsest),
      // plus a strip less than d wide beyond the cut (2.5 cm / 0.65 m ~ 4 %
      // of the target, more where the box or the dome stand near the cut:
      // 1.5 to 5 % measured over seeds). Below, the spread of the fraction
      // (~0.01).
      int shared = 0;
      for (const Eigen::Vector3d& p : c.target.points)
        shared += NearestSquaredDistance(p, source_in_target) < 0.025 * 0.025;
      const double expected = 2.0 * overlap / (1.0 + overlap);
      const double measured = static_cast<double>(shared) / c.target.size();
      EXPECT_GT(measured, expected - 0.02);
      EXPECT_LT(measured, expected + 0.07);
      // The cut coordinates: the fraction of the target beyond the source's
      // first x, and the other way round (spread ~0.006 from the sampling and
      // the cut's quantile).
      double source_min_x = std::numeric_limits<double>::infinity();
      double target_max_x = -source_min_x;
      for (const Eigen::Vector3d& p : source_in_target)
        source_min_x = std::min(source_min_x, p.x());
      for (const Eigen::Vector3d& p : c.target.points)
        target_max_x = std::max(target_max_x, p.x());
      int target_shared = 0, source_shared = 0;
      for (const Eigen::Vector3d& p : c.target.points)
        target_shared += p.x() >= source_min_x;
      for (const Eigen::Vector3d& p : source_in_target)
        source_shared += p.x() <= target_max_x;
      EXPECT_NEAR(static_cast<double>(target_shared) / c.target.size(),
                  expected,
                  0.025);
      EXPECT_NEAR(static_cast<double>(source_shared) / c.source.size(),
                  expected,
                  0.025);
      // The target is the low-x end of the shape (x from -0.5 m), the source
      // the high-x end (to 0.5 m).
      double target_min_x = 1.0, source_max_x = -1.0;
      for (const Eigen::Vector3d& p : c.target.points)
        target_min_x = std::min(target_min_x, p.x());
      for (const Eigen::Vector3d& p : source_in_target)
        source_max_x = std::max(source_max_x, p.x());
      EXPECT_LT(target_min_x, -0.49);
      EXPECT_GT(source_max_x, 0.49);
      EXPECT_LT(source_min_x, target_max_x);
    }
  }
}

TEST(MakeSyntheticClouds, NoiseSigmaIsRecovered) {
  constexpr double kSigma = 0.002;
  constexpr int kN = 5000;
  SyntheticCloudsOptions options = NoiseFree(CloudShape::kPlane, kN);
  options.noise_m = kSigma;
  const SyntheticClouds plane = MakeSyntheticClouds(options, &Random());
  // The distance to the plane z = 0 is one coordinate's noise; the standard
  // error of an RMS of N samples is sigma / sqrt(2 N) = 1 %: allow 5 %.
  double target_sum = 0.0, source_sum = 0.0;
  for (const Eigen::Vector3d& p : plane.target.points)
    target_sum += p.z() * p.z();
  for (const Eigen::Vector3d& p :
       Mapped(plane.target_from_source, plane.source.points)) {
    source_sum += p.z() * p.z();
  }
  EXPECT_NEAR(std::sqrt(target_sum / kN), kSigma, 0.05 * kSigma);
  EXPECT_NEAR(std::sqrt(source_sum / kN), kSigma, 0.05 * kSigma);

  // Paired: target[i] - truth * source[i] has 2 sigma^2 per coordinate.
  options.shape = CloudShape::kStructured;
  options.paired = true;
  const SyntheticClouds c = MakeSyntheticClouds(options, &Random());
  double sum = 0.0;
  for (int i = 0; i < c.target.size(); ++i) {
    sum += (c.target.points[i] - c.target_from_source * c.source.points[i])
               .squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sum / (3.0 * kN)),
              std::sqrt(2.0) * kSigma,
              0.05 * std::sqrt(2.0) * kSigma);
}

TEST(MakeSyntheticClouds, OutliersAreCountedFlaggedAndOffTheSurface) {
  constexpr double kSigma = 0.001;
  SyntheticCloudsOptions options = NoiseFree(CloudShape::kPlane, 4000);
  options.noise_m = kSigma;
  options.outlier_fraction = 0.1;
  options.overlap = 0.8;
  const SyntheticClouds c = MakeSyntheticClouds(options, &Random());
  struct Side {
    const PointCloud* cloud;
    const std::vector<bool>* flags;
    const std::vector<Eigen::Vector3d>* normals;
    Rigid3 target_from_cloud;
  };
  const Side sides[] = {
      {&c.source,
       &c.source_is_outlier,
       &c.source_true_normals,
       c.target_from_source},
      {&c.target, &c.target_is_outlier, &c.target_true_normals, Rigid3()}};
  for (const Side& side : sides) {
    const int n = side.cloud->size();
    const int num_outliers =
        std::count(side.flags->begin(), side.flags->end(), true);
    EXPECT_EQ(num_outliers, std::lround(0.1 * n));
    // The inliers' bounding box in the cloud's own frame (the cloud's before
    // the outliers, less the replaced points: up to ~3 cm smaller where a
    // replaced point was the extreme one near a corner of the turned
    // rectangle) and the margin, 20 % of its diagonal.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (int i = 0; i < n; ++i) {
      if ((*side.flags)[i]) continue;
      lo = lo.cwiseMin(side.cloud->points[i]);
      hi = hi.cwiseMax(side.cloud->points[i]);
    }
    const double margin = 0.2 * (hi - lo).norm();
    Eigen::Vector3d outlier_lo = Eigen::Vector3d::Constant(1e9),
                    outlier_hi = -outlier_lo;
    int far = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& p = side.cloud->points[i];
      const Eigen::Vector3d p_in_target = side.target_from_cloud * p;
      if ((*side.flags)[i]) {
        EXPECT_EQ((*side.normals)[i], Eigen::Vector3d::Zero());
        far += std::abs(p_in_target.z()) > 6.0 * kSigma;
        EXPECT_TRUE(((p - lo).array() > -margin - 0.04).all() &&
                    ((hi - p).array() > -margin - 0.04).all())
            << p.transpose() << " box " << lo.transpose() << " to "
            << hi.transpose() << " margin " << margin;
        outlier_lo = outlier_lo.cwiseMin(p);
        outlier_hi = outlier_hi.cwiseMax(p);
      } else {
        EXPECT_NEAR((*side.normals)[i].norm(), 1.0, 1e-12);
        // Inliers stay within 6 sigma of the plane.
        EXPECT_LT(std::abs(p_in_target.z()), 6.0 * kSigma);
      }
    }
    // Uniform in a box >= 0.5 m thick: under 3 % within 6 mm of the plane.
    EXPECT_GE(far, 0.9 * num_outliers);
    // They fill the enlarged box: some beyond the inliers' box on every
    // side, by over half the margin.
    EXPECT_TRUE(((lo - outlier_lo).array() > 0.5 * margin).all())
        << (lo - outlier_lo).transpose() << " margin " << margin;
    EXPECT_TRUE(((outlier_hi - hi).array() > 0.5 * margin).all())
        << (outlier_hi - hi).transpose() << " margin " << margin;
  }
}

TEST(MakeSyntheticClouds, PairedCloudsCorrespond) {
  SyntheticCloudsOptions options = NoiseFree(CloudShape::kStructured, 2000);
  options.paired = true;
  const SyntheticClouds c = MakeSyntheticClouds(options, &Random());
  ASSERT_EQ(c.source.size(), c.target.size());
  for (int i = 0; i < c.target.size(); ++i) {
    ASSERT_LT(
        (c.target_from_source * c.source.points[i] - c.target.points[i]).norm(),
        kNoiseFreeTol);
    ASSERT_LT((c.target_from_source.rotation * c.source_true_normals[i] -
               c.target_true_normals[i])
                  .norm(),
              kNoiseFreeTol);
  }
  // Outliers break their own pair only: the others still correspond.
  options.outlier_fraction = 0.2;
  const SyntheticClouds o = MakeSyntheticClouds(options, &Random());
  int both_inliers = 0;
  for (int i = 0; i < o.target.size(); ++i) {
    if (o.source_is_outlier[i] || o.target_is_outlier[i]) continue;
    ++both_inliers;
    ASSERT_LT(
        (o.target_from_source * o.source.points[i] - o.target.points[i]).norm(),
        kNoiseFreeTol);
  }
  // Independent choices: ~0.8^2 of the pairs keep both.
  EXPECT_NEAR(both_inliers, 0.64 * 2000, 100);
}

TEST(MakeSyntheticClouds, TrueNormalsOfPlaneAndCylinder) {
  const SyntheticClouds plane =
      MakeSyntheticClouds(NoiseFree(CloudShape::kPlane, 500), &Random());
  const Eigen::Vector3d z_in_source =
      plane.target_from_source.rotation.conjugate() * Eigen::Vector3d::UnitZ();
  for (int i = 0; i < plane.target.size(); ++i) {
    EXPECT_LT((plane.target_true_normals[i] - Eigen::Vector3d::UnitZ()).norm(),
              kNoiseFreeTol);
  }
  for (int i = 0; i < plane.source.size(); ++i) {
    EXPECT_LT((plane.source_true_normals[i] - z_in_source).norm(),
              kNoiseFreeTol);
  }
  const SyntheticClouds cylinder =
      MakeSyntheticClouds(NoiseFree(CloudShape::kCylinder, 500), &Random());
  const std::vector<Eigen::Vector3d> source_in_target =
      Mapped(cylinder.target_from_source, cylinder.source.points);
  for (int i = 0; i < cylinder.source.size(); ++i) {
    const Eigen::Vector3d& p = source_in_target[i];
    const Eigen::Vector3d radial = Eigen::Vector3d(0.0, p.y(), p.z()) / 0.2;
    const Eigen::Vector3d n =
        cylinder.target_from_source.rotation * cylinder.source_true_normals[i];
    EXPECT_NEAR(cylinder.source_true_normals[i].norm(), 1.0, kNoiseFreeTol);
    EXPECT_LT((n - radial).norm(), 1e-9);  // outward, perpendicular to x
  }
}

TEST(MakeSyntheticClouds, TrueNormalsOfTheStructuredShape) {
  const SyntheticClouds c =
      MakeSyntheticClouds(NoiseFree(CloudShape::kStructured, 20000), &Random());
  const std::vector<Eigen::Vector3d>& points = c.target.points;
  const std::vector<Eigen::Vector3d>& normals = c.target_true_normals;
  int walls = 0;
  for (const Eigen::Vector3d& n : normals) {
    ASSERT_NEAR(n.norm(), 1.0, 1e-12);
    // Out of the solid: the field's and the dome's point up (the dome only
    // shows above the field), the box's walls sideways.
    EXPECT_GT(n.z(), -0.1);
    walls += n.z() == 0.0;  // exactly: the walls are vertical
  }
  // The box's walls: ~0.1 m^2 of ~0.75 m^2.
  EXPECT_GT(walls, 0.08 * points.size());
  // The walls face out of the box: away from their centroid, horizontally.
  Eigen::Vector3d wall_centroid = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    if (normals[i].z() == 0.0) wall_centroid += points[i];
  }
  wall_centroid /= walls;
  for (size_t i = 0; i < points.size(); ++i) {
    if (normals[i].z() != 0.0) continue;
    Eigen::Vector3d out = points[i] - wall_centroid;
    out.z() = 0.0;
    EXPECT_GT(normals[i].dot(out), 0.0) << points[i].transpose();
  }
  // The true normal agrees with the PCA normal of its 12 nearest neighbours
  // (a patch of radius ~1.2 cm, flat to ~2 deg on the bumps) except near the
  // box's edges and the dome's rim: over all points (~5 % near an edge) and
  // over the walls' points alone (~25 % of the walls' area is within 1.2 cm
  // of an edge; 72 to 80 % agree over seeds).
  int checked = 0, agree = 0, wall_checked = 0, wall_agree = 0;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d& p = points[i];
    std::vector<std::pair<double, int>> d;
    d.reserve(points.size());
    for (int j = 0; j < static_cast<int>(points.size()); ++j)
      d.emplace_back((points[j] - p).squaredNorm(), j);
    std::partial_sort(d.begin(), d.begin() + 12, d.end());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int k = 0; k < 12; ++k) mean += points[d[k].second];
    mean /= 12.0;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 12; ++k) {
      const Eigen::Vector3d q = points[d[k].second] - mean;
      cov += q * q.transpose();
    }
    const Eigen::Vector3d pca_normal =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(
            0);
    const bool ok = std::abs(pca_normal.dot(normals[i])) > std::cos(0.25);
    ++checked;
    agree += ok;
    if (normals[i].z() == 0.0) {
      ++wall_checked;
      wall_agree += ok;
    }
  }
  EXPECT_GT(agree, 0.9 * checked);
  EXPECT_GT(wall_checked, 20);
  EXPECT_GT(wall_agree, 0.6 * wall_checked);
}

TEST(MakeSyntheticClouds, PointToPlaneConstraints) {
  // Structured: all six directions (the header's 0.07 to 0.77); the plane
  // leaves three free (in-plane translation, rotation about z), the cylinder
  // two (along and about its axis).
  for (const CloudShape shape : kShapes) {
    SCOPED_TRACE(static_cast<int>(shape));
    const SyntheticClouds c =
        MakeSyntheticClouds(NoiseFree(shape, 20000), &Random());
    const Eigen::Matrix<double, 6, 1> e =
        ConstraintEigenvalues(c.target.points, c.target_true_normals);
    const int free = shape == CloudShape::kStructured ? 0
                     : shape == CloudShape::kPlane    ? 3
                                                      : 2;
    for (int i = 0; i < free; ++i) EXPECT_LT(e[i], 1e-12);
    EXPECT_GT(e[free], shape == CloudShape::kStructured ? 0.05 : 0.1);
  }
}

TEST(MakeSyntheticClouds, SameSeedSameClouds) {
  SyntheticCloudsOptions options;
  options.num_points = 1000;
  options.overlap = 0.6;
  options.outlier_fraction = 0.1;
  std::mt19937_64 a(5), b(5), other(6);
  const SyntheticClouds ca = MakeSyntheticClouds(options, &a);
  const SyntheticClouds cb = MakeSyntheticClouds(options, &b);
  const SyntheticClouds co = MakeSyntheticClouds(options, &other);
  EXPECT_EQ(ca.source.points, cb.source.points);
  EXPECT_EQ(ca.target.points, cb.target.points);
  EXPECT_EQ(ca.source_true_normals, cb.source_true_normals);
  EXPECT_EQ(ca.target_is_outlier, cb.target_is_outlier);
  EXPECT_EQ(ca.source_is_outlier, cb.source_is_outlier);
  EXPECT_NE(ca.target.points, co.target.points);
}

TEST(MakeSyntheticCloudsDeathTest, PairedNeedsFullOverlap) {
  SyntheticCloudsOptions options;
  options.num_points = 10;
  options.paired = true;
  options.overlap = 0.5;
  EXPECT_DEATH(MakeSyntheticClouds(options, &Random()), "overlap 1");
}

}  // namespace
}  // namespace calib
