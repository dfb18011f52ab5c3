// Tests of core/geometry/point_cloud.h and core/geometry/nearest_neighbors.h:
// the k-d tree against brute force, PCA against known axes, the voxel grid on
// constructed cases and normals against analytic surfaces.
#include "core/geometry/point_cloud.h"

#include "core/geometry/nearest_neighbors.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;
using calib::testing::RandomRotation;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Round-off of a few double operations on O(1) quantities.
constexpr double kRoundOffTol = 1e-12;

std::vector<Eigen::Vector3d> UniformCube(int n, double half_side) {
  std::uniform_real_distribution<double> u(-half_side, half_side);
  std::vector<Eigen::Vector3d> points(n);
  for (Eigen::Vector3d& p : points) {
    p = Eigen::Vector3d(u(Random()), u(Random()), u(Random()));
  }
  return points;
}

// The squared distance summed in nanoflann's order, so ties compare exactly.
double SquaredDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double dx = a.x() - b.x();
  const double dy = a.y() - b.y();
  const double dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

// All finite points sorted by (distance, index): the contract's order.
std::vector<std::pair<double, int>> BruteForceOrder(
    const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& query) {
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (!points[i].allFinite()) continue;
    order.emplace_back(SquaredDistance(points[i], query), i);
  }
  std::sort(order.begin(), order.end());
  return order;
}

std::pair<int, double> BruteForceNearest(
    const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& query) {
  std::pair<int, double> best(-1, kInf);
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (!points[i].allFinite()) continue;
    const double d = SquaredDistance(points[i], query);
    if (d < best.second) best = {i, d};  // Strict: the lower index wins ties.
  }
  return best;
}

void ExpectKNearestMatchesBruteForce(const KdTree3& tree,
                                     const Eigen::Vector3d& query,
                                     int k) {
  std::vector<int> indices;
  std::vector<double> distances;
  tree.KNearest(query, k, &indices, &distances);
  const std::vector<std::pair<double, int>> order =
      BruteForceOrder(tree.points(), query);
  const size_t expected = std::min<size_t>(std::max(k, 0), order.size());
  ASSERT_EQ(indices.size(), expected);
  ASSERT_EQ(distances.size(), expected);
  for (size_t j = 0; j < expected; ++j) {
    EXPECT_EQ(indices[j], order[j].second) << "rank " << j << " k " << k;
    EXPECT_EQ(distances[j], order[j].first) << "rank " << j << " k " << k;
  }
}

TEST(KdTree3, NearestAndKNearestMatchBruteForceOnARandomCloud) {
  const std::vector<Eigen::Vector3d> points = UniformCube(2000, 1.0);
  const KdTree3 tree(points);
  ASSERT_EQ(tree.size(), 2000);
  // Queries inside and well outside the cloud (far queries prune little).
  const std::vector<Eigen::Vector3d> queries = UniformCube(300, 3.0);
  for (const Eigen::Vector3d& q : queries) {
    const std::pair<int, double> expected = BruteForceNearest(points, q);
    const std::pair<int, double> got = tree.Nearest(q);
    EXPECT_EQ(got.first, expected.first);
    EXPECT_EQ(got.second, expected.second);
  }
  for (int k : {1, 2, 7, 30}) {
    for (int i = 0; i < 20; ++i) {
      ExpectKNearestMatchesBruteForce(tree, queries[i], k);
    }
  }
  // A point of the tree is its own nearest neighbour at distance 0.
  EXPECT_EQ(tree.Nearest(points[123]), std::make_pair(123, 0.0));
}

// A shuffled integer grid: queries at cell centres, on edges and on grid
// points are equidistant (exactly, in binary) from 8, 2 and 6 points, and the
// shuffle puts the lower index anywhere in the tree's traversal.
TEST(KdTree3, TiesGoToTheLowerIndex) {
  std::vector<Eigen::Vector3d> points;
  for (int x = 0; x < 8; ++x) {
    for (int y = 0; y < 8; ++y) {
      for (int z = 0; z < 8; ++z) points.emplace_back(x, y, z);
    }
  }
  std::shuffle(points.begin(), points.end(), Random());
  // Duplicates: distance 0 to several points.
  points.push_back(points[10]);
  points.push_back(points[3]);
  const KdTree3 tree(points, /*leaf_size=*/1);
  std::uniform_int_distribution<int> cell(0, 6);
  std::vector<Eigen::Vector3d> queries = {points[3], points[10]};
  for (int i = 0; i < 80; ++i) {
    const Eigen::Vector3d corner(
        cell(Random()), cell(Random()), cell(Random()));
    queries.push_back(corner + Eigen::Vector3d(0.5, 0.5, 0.5));
    queries.push_back(corner + Eigen::Vector3d(0.5, 0.0, 0.0));
    queries.push_back(corner + Eigen::Vector3d(0.5, 0.5, 0.0));
  }
  for (const Eigen::Vector3d& q : queries) {
    const std::vector<std::pair<double, int>> order =
        BruteForceOrder(points, q);
    ASSERT_EQ(order[0].first, order[1].first) << "the query must be a tie";
    const std::pair<int, double> got = tree.Nearest(q);
    EXPECT_EQ(got.first, order[0].second) << q.transpose();
    EXPECT_EQ(got.second, order[0].first);
    ExpectKNearestMatchesBruteForce(tree, q, 1);
    ExpectKNearestMatchesBruteForce(tree, q, 5);
    ExpectKNearestMatchesBruteForce(tree, q, 12);
  }
  std::vector<int> indices;
  std::vector<double> distances;
  tree.NearestAll(queries, 1, &indices, &distances);
  for (size_t i = 0; i < queries.size(); ++i) {
    EXPECT_EQ(indices[i], BruteForceOrder(points, queries[i])[0].second);
  }
}

TEST(KdTree3, NearestAllIsTheSameForAnyThreadCount) {
  // Enough queries for three chunks (NearestAll gives each thread >= 2048).
  const std::vector<Eigen::Vector3d> points = UniformCube(1500, 1.0);
  std::vector<Eigen::Vector3d> queries = UniformCube(7000, 1.5);
  queries[17] = Eigen::Vector3d(kNaN, 0.0, 0.0);
  const KdTree3 tree(points);
  std::vector<int> indices_1, indices_2, indices_3, indices_auto;
  std::vector<double> distances_1, distances_2, distances_3, distances_auto;
  tree.NearestAll(queries, 1, &indices_1, &distances_1);
  tree.NearestAll(queries, 2, &indices_2, &distances_2);
  tree.NearestAll(queries, 3, &indices_3, &distances_3);
  tree.NearestAll(queries, 0, &indices_auto, &distances_auto);
  ASSERT_EQ(indices_1.size(), queries.size());
  ASSERT_EQ(distances_1.size(), queries.size());
  EXPECT_EQ(indices_1, indices_2);
  EXPECT_EQ(indices_1, indices_3);
  EXPECT_EQ(indices_1, indices_auto);
  EXPECT_EQ(distances_1, distances_2);
  EXPECT_EQ(distances_1, distances_3);
  EXPECT_EQ(distances_1, distances_auto);
  EXPECT_EQ(indices_1[17], -1);
  EXPECT_EQ(distances_1[17], kInf);
  for (size_t i = 0; i < queries.size(); i += 7) {
    if (i == 17) continue;
    const std::pair<int, double> expected =
        BruteForceNearest(points, queries[i]);
    EXPECT_EQ(indices_1[i], expected.first);
    EXPECT_EQ(distances_1[i], expected.second);
  }
}

TEST(KdTree3, EmptyTreeFindsNothing) {
  const KdTree3 tree({});
  EXPECT_EQ(tree.size(), 0);
  EXPECT_EQ(tree.Nearest(Eigen::Vector3d::Zero()), std::make_pair(-1, kInf));
  std::vector<int> indices = {4, 5};
  std::vector<double> distances = {1.0};
  tree.KNearest(Eigen::Vector3d::Zero(), 3, &indices, &distances);
  EXPECT_TRUE(indices.empty());
  EXPECT_TRUE(distances.empty());
  tree.NearestAll(UniformCube(5, 1.0), 2, &indices, &distances);
  EXPECT_EQ(indices, std::vector<int>(5, -1));
  EXPECT_EQ(distances, std::vector<double>(5, kInf));
}

TEST(KdTree3, KLargerThanTheTreeGivesAllPointsSorted) {
  const std::vector<Eigen::Vector3d> points = UniformCube(6, 1.0);
  const KdTree3 tree(points);
  const Eigen::Vector3d query(0.1, -0.2, 0.3);
  ExpectKNearestMatchesBruteForce(tree, query, 50);
  ExpectKNearestMatchesBruteForce(tree, query, 6);
  std::vector<int> indices = {1};
  std::vector<double> distances = {1.0};
  tree.KNearest(query, 0, &indices, &distances);
  EXPECT_TRUE(indices.empty());
  tree.KNearest(query, -3, &indices, &distances);
  EXPECT_TRUE(distances.empty());
}

TEST(KdTree3, NonFinitePointsAreNeverReturnedAndNonFiniteQueriesFindNothing) {
  std::vector<Eigen::Vector3d> points = UniformCube(400, 1.0);
  points[0] = Eigen::Vector3d(kNaN, 0.0, 0.0);
  points[50] = Eigen::Vector3d(0.0, kInf, 0.0);
  points[51] = Eigen::Vector3d(0.0, 0.0, -kInf);
  const KdTree3 tree(points);
  EXPECT_EQ(tree.size(), 400);
  ASSERT_EQ(tree.points().size(), points.size());
  EXPECT_TRUE(std::isnan(tree.points()[0].x()));
  for (const Eigen::Vector3d& q : UniformCube(100, 1.2)) {
    const std::pair<int, double> expected = BruteForceNearest(points, q);
    EXPECT_EQ(tree.Nearest(q), expected);
    ExpectKNearestMatchesBruteForce(tree, q, 9);
  }
  ExpectKNearestMatchesBruteForce(tree, Eigen::Vector3d::Zero(), 500);
  EXPECT_EQ(tree.Nearest(Eigen::Vector3d(kNaN, 0.0, 0.0)),
            std::make_pair(-1, kInf));
  EXPECT_EQ(tree.Nearest(Eigen::Vector3d(0.0, kInf, 0.0)),
            std::make_pair(-1, kInf));
  std::vector<int> indices = {1};
  std::vector<double> distances = {1.0};
  tree.KNearest(Eigen::Vector3d(kInf, 0.0, 0.0), 3, &indices, &distances);
  EXPECT_TRUE(indices.empty());

  const KdTree3 all_nan({Eigen::Vector3d(kNaN, kNaN, kNaN)});
  EXPECT_EQ(all_nan.Nearest(Eigen::Vector3d::Zero()), std::make_pair(-1, kInf));
}

TEST(KdTree3, MovedTreeAnswersAndMovedFromTreeIsEmpty) {
  const std::vector<Eigen::Vector3d> points = UniformCube(100, 1.0);
  KdTree3 tree(points);
  KdTree3 moved(std::move(tree));
  const Eigen::Vector3d q(0.2, 0.1, -0.3);
  EXPECT_EQ(moved.Nearest(q), BruteForceNearest(points, q));
  EXPECT_EQ(tree.size(), 0);  // NOLINT(bugprone-use-after-move): the contract.
  EXPECT_EQ(tree.Nearest(q), std::make_pair(-1, kInf));
  KdTree3 assigned(UniformCube(3, 1.0));
  assigned = std::move(moved);
  EXPECT_EQ(assigned.Nearest(q), BruteForceNearest(points, q));
  EXPECT_EQ(assigned.points(), points);
}

TEST(ResolveThreadCount, PositiveIsKeptOtherwiseHardwareAtLeastOne) {
  EXPECT_EQ(ResolveThreadCount(3), 3);
  EXPECT_EQ(ResolveThreadCount(1), 1);
  EXPECT_GE(ResolveThreadCount(0), 1);
  EXPECT_EQ(ResolveThreadCount(-2), ResolveThreadCount(0));
}

TEST(PrincipalAxes, RecoversTheAxesOfAnAnisotropicGaussian) {
  constexpr int kN = 4000;
  const Eigen::Vector3d sigma(3.0, 1.0, 0.2);
  const Eigen::Matrix3d rotation = RandomRotation().toRotationMatrix();
  const Eigen::Vector3d centre(0.5, -2.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector3d> points(kN);
  for (Eigen::Vector3d& p : points) {
    const Eigen::Vector3d local(sigma.x() * normal(Random()),
                                sigma.y() * normal(Random()),
                                sigma.z() * normal(Random()));
    p = centre + rotation * local;
  }
  const PrincipalAxes pca = ComputePrincipalAxes(points);

  // Five standard errors of each estimate for N samples: the mean sigma /
  // sqrt(N); a variance sqrt(2 / N) relative; the axis pair (i, j) rotates by
  // sigma_i sigma_j / ((sigma_i^2 - sigma_j^2) sqrt(N)) rad.
  constexpr double kSigmas = 5.0;
  const double sqrt_n = std::sqrt(static_cast<double>(kN));
  EXPECT_LT((pca.centroid - centre).norm(), kSigmas * sigma.norm() / sqrt_n);
  for (int i = 0; i < 3; ++i) {
    const double truth = sigma[i] * sigma[i];
    EXPECT_NEAR(pca.variances[i], truth, kSigmas * std::sqrt(2.0 / kN) * truth)
        << "axis " << i;
  }
  const auto pair_tol = [&](int i, int j) {
    return kSigmas * sigma[i] * sigma[j] /
           ((sigma[i] * sigma[i] - sigma[j] * sigma[j]) * sqrt_n);
  };
  const double axis_tol[3] = {pair_tol(0, 1) + pair_tol(0, 2),
                              pair_tol(0, 1) + pair_tol(1, 2),
                              pair_tol(0, 2) + pair_tol(1, 2)};
  for (int i = 0; i < 3; ++i) {
    // Axes have no sign: compare |cos|.
    const double cos_angle =
        std::min(1.0, std::abs(pca.axes.col(i).dot(rotation.col(i))));
    EXPECT_LT(std::acos(cos_angle), axis_tol[i]) << "axis " << i;
  }
  // An orthonormal, right-handed frame, with the documented sign rule.
  EXPECT_LT((pca.axes.transpose() * pca.axes - Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff(),
            kRoundOffTol);
  EXPECT_NEAR(pca.axes.determinant(), 1.0, kRoundOffTol);
  for (int i = 0; i < 2; ++i) {
    Eigen::Index largest = 0;
    pca.axes.col(i).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(pca.axes(largest, i), 0.0);
  }
  EXPECT_GE(pca.variances[0], pca.variances[1]);
  EXPECT_GE(pca.variances[1], pca.variances[2]);
}

// A one-pass covariance (E[pp^T] - c c^T) at 1e6 m from the origin loses about
// 1e12 * 1e-16 = 1e-4 m^2; two passes keep the centred cloud's values to the
// rounding of the coordinates (ulp(1e6) ~ 1e-10 m).
TEST(PrincipalAxes, FarFromTheOriginKeepsItsPrecision) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector3d> centred(1000);
  for (Eigen::Vector3d& p : centred) {
    p = Eigen::Vector3d(
        normal(Random()), 0.3 * normal(Random()), 0.01 * normal(Random()));
  }
  const Eigen::Vector3d offset(1e6, -2e6, 5e5);
  std::vector<Eigen::Vector3d> far = centred;
  for (Eigen::Vector3d& p : far) p += offset;
  const PrincipalAxes near_pca = ComputePrincipalAxes(centred);
  const PrincipalAxes far_pca = ComputePrincipalAxes(far);
  constexpr double kCoordinateRoundingTol = 1e-8;
  EXPECT_LT((far_pca.variances - near_pca.variances).cwiseAbs().maxCoeff(),
            kCoordinateRoundingTol);
  // An axis turns by about the covariance error over the eigenvalue gap.
  EXPECT_LT(
      (far_pca.axes - near_pca.axes).cwiseAbs().maxCoeff(),
      kCoordinateRoundingTol / (near_pca.variances[1] - near_pca.variances[2]));
  EXPECT_LT((far_pca.centroid - offset - near_pca.centroid).norm(),
            kCoordinateRoundingTol);
}

TEST(PrincipalAxes, EmptyAndDegenerateInputs) {
  const PrincipalAxes empty = ComputePrincipalAxes({});
  EXPECT_EQ(empty.centroid, Eigen::Vector3d::Zero());
  EXPECT_EQ(empty.axes, Eigen::Matrix3d::Identity());
  EXPECT_EQ(empty.variances, Eigen::Vector3d::Zero());

  const PrincipalAxes single = ComputePrincipalAxes({Eigen::Vector3d(1, 2, 3)});
  EXPECT_EQ(single.centroid, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(single.variances, Eigen::Vector3d::Zero());
  EXPECT_NEAR(single.axes.determinant(), 1.0, kRoundOffTol);

  // Points on a line: one non-zero variance along the line; N normalisation.
  const PrincipalAxes line = ComputePrincipalAxes(
      {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 0, 0)});
  EXPECT_NEAR(line.variances[0], 1.0, kRoundOffTol);
  EXPECT_NEAR(line.variances[1], 0.0, kRoundOffTol);
  EXPECT_NEAR(line.axes(0, 0), 1.0, kRoundOffTol);
  EXPECT_NEAR(line.axes.determinant(), 1.0, kRoundOffTol);

  const PrincipalAxes nan = ComputePrincipalAxes(
      {Eigen::Vector3d(kNaN, 0, 0), Eigen::Vector3d(1, 0, 0)});
  EXPECT_EQ(nan.axes, Eigen::Matrix3d::Identity());
  EXPECT_EQ(nan.variances, Eigen::Vector3d::Zero());
}

TEST(BoundingBoxDiagonal, KnownBoxes) {
  EXPECT_EQ(BoundingBoxDiagonal({}), 0.0);
  EXPECT_EQ(BoundingBoxDiagonal({Eigen::Vector3d(5, 5, 5)}), 0.0);
  EXPECT_NEAR(BoundingBoxDiagonal({Eigen::Vector3d(0, 0, 0),
                                   Eigen::Vector3d(0.5, 1, 1),
                                   Eigen::Vector3d(1, 2, 2)}),
              3.0,
              kRoundOffTol);
  EXPECT_NEAR(BoundingBoxDiagonal({Eigen::Vector3d(-1, 0, 0),
                                   Eigen::Vector3d(1, 0, 0),
                                   Eigen::Vector3d(0, -3, 0)}),
              std::sqrt(13.0),
              kRoundOffTol);
}

TEST(VoxelDownsample, MeansNormalsAndFirstOccurrenceOrder) {
  PointCloud cloud;
  cloud.path = "cloud.ply";
  // Voxels of 1 m: (0,0,0) three times, (-1,0,0), (1,0,0), and (2,0,0) with
  // cancelling normals.
  cloud.points = {{0.1, 0.1, 0.1},
                  {-0.1, 0.2, 0.3},
                  {0.5, 0.5, 0.5},
                  {1.5, 0.2, 0.2},
                  {0.9, 0.9, 0.9},
                  {2.5, 0.5, 0.5},
                  {2.6, 0.5, 0.5}};
  cloud.normals = {{1, 0, 0},
                   {0, 0, 1},
                   {0, 1, 0},
                   {0, 1, 0},
                   {0, 0, 1},
                   {0, 0, 1},
                   {0, 0, -1}};
  const PointCloud out = VoxelDownsample(cloud, 1.0);
  EXPECT_EQ(out.path, "cloud.ply");
  ASSERT_EQ(out.size(), 4);
  ASSERT_TRUE(out.has_normals());
  EXPECT_LT((out.points[0] - Eigen::Vector3d(0.5, 0.5, 0.5)).norm(),
            kRoundOffTol);
  EXPECT_LT((out.points[1] - Eigen::Vector3d(-0.1, 0.2, 0.3)).norm(),
            kRoundOffTol);
  EXPECT_LT((out.points[2] - Eigen::Vector3d(1.5, 0.2, 0.2)).norm(),
            kRoundOffTol);
  EXPECT_LT((out.points[3] - Eigen::Vector3d(2.55, 0.5, 0.5)).norm(),
            kRoundOffTol);
  EXPECT_LT((out.normals[0] - Eigen::Vector3d(1, 1, 1).normalized()).norm(),
            kRoundOffTol);
  EXPECT_EQ(out.normals[1], Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(out.normals[2], Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(out.normals[3], Eigen::Vector3d(0, 0, 1));  // The first one's.

  // Without normals: none out.
  cloud.normals.clear();
  const PointCloud bare = VoxelDownsample(cloud, 1.0);
  EXPECT_EQ(bare.size(), 4);
  EXPECT_TRUE(bare.normals.empty());
}

TEST(VoxelDownsample, CountsAndMeansMatchAGroupingByFloorOnARandomCloud) {
  PointCloud cloud;
  cloud.points = UniformCube(3000, 1.0);
  constexpr double kVoxel = 0.25;
  // Ordered map from the voxel to (first occurrence, sum, count).
  std::map<std::tuple<long, long, long>, std::tuple<int, Eigen::Vector3d, int>>
      voxels;
  for (int i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    const auto key = std::make_tuple(std::lround(std::floor(p.x() / kVoxel)),
                                     std::lround(std::floor(p.y() / kVoxel)),
                                     std::lround(std::floor(p.z() / kVoxel)));
    auto it = voxels.find(key);
    if (it == voxels.end()) {
      it = voxels
               .emplace(key,
                        std::make_tuple(i, Eigen::Vector3d::Zero().eval(), 0))
               .first;
    }
    std::get<1>(it->second) += p;
    ++std::get<2>(it->second);
  }
  std::vector<std::pair<int, Eigen::Vector3d>> expected;  // (first, mean)
  int total = 0;
  for (const auto& [key, value] : voxels) {
    expected.emplace_back(std::get<0>(value),
                          std::get<1>(value) / std::get<2>(value));
    total += std::get<2>(value);
  }
  ASSERT_EQ(total, cloud.size());
  std::sort(expected.begin(), expected.end(), [](const auto& a, const auto& b) {
    return a.first < b.first;
  });
  const PointCloud out = VoxelDownsample(cloud, kVoxel);
  ASSERT_EQ(out.size(), static_cast<int>(expected.size()));
  for (int v = 0; v < out.size(); ++v) {
    EXPECT_LT((out.points[v] - expected[v].second).norm(), kRoundOffTol)
        << "voxel " << v;
  }
}

TEST(VoxelDownsample, SignedZerosHugeCoordinatesAndBadInput) {
  PointCloud cloud;
  cloud.points = {{-0.0, 0.5, 0.5},
                  {0.0, 0.5, 0.5},
                  {1e300, 0.0, 0.0},
                  {1e300, 0.0, 0.0},
                  {std::nextafter(1e300, kInf), 0.0, 0.0},
                  {kNaN, 0.0, 0.0},
                  {-1e300, 1e300, -1e300}};
  const PointCloud out = VoxelDownsample(cloud, 1e-3);
  // -0 and +0 share a voxel; at 1e303 voxel units adjacent doubles are
  // different voxels, equal doubles the same; the NaN point is dropped.
  ASSERT_EQ(out.size(), 4);
  EXPECT_EQ(out.points[0], Eigen::Vector3d(0.0, 0.5, 0.5));
  EXPECT_EQ(out.points[1], Eigen::Vector3d(1e300, 0.0, 0.0));
  EXPECT_EQ(out.points[2].x(), std::nextafter(1e300, kInf));
  EXPECT_EQ(out.points[3], Eigen::Vector3d(-1e300, 1e300, -1e300));

  // p / size overflowing to inf: one voxel at infinity, mean still finite.
  PointCloud overflow;
  overflow.points = {{1e300, 0.0, 0.0}, {3e300, 0.0, 0.0}};
  const PointCloud merged = VoxelDownsample(overflow, 1e-10);
  ASSERT_EQ(merged.size(), 1);
  EXPECT_NEAR(merged.points[0].x(), 2e300, 1e285);

  for (double bad : {0.0, -1.0, kNaN, kInf}) {
    const PointCloud same = VoxelDownsample(cloud, bad);
    EXPECT_EQ(same.size(), cloud.size()) << bad;
  }
}

// Angles between a unit estimate and the truth (rad); `oriented` false
// compares lines (|cos|).
double AngleBetween(const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b,
                    bool oriented) {
  double c = a.normalized().dot(b.normalized());
  if (!oriented) c = std::abs(c);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// The mean, 99th percentile and maximum of `angles`.
struct AngleStats {
  double mean = 0.0, p99 = 0.0, max = 0.0;
};
AngleStats Summarise(std::vector<double> angles) {
  AngleStats stats;
  stats.mean = std::accumulate(angles.begin(), angles.end(), 0.0) /
               static_cast<double>(angles.size());
  std::sort(angles.begin(), angles.end());
  stats.p99 = angles[angles.size() * 99 / 100];
  stats.max = angles.back();
  return stats;
}

// Bounds on normal errors, in units of the model's per-axis tilt sigma. The
// angle of a 2-D Gaussian tilt is Rayleigh: mean 1.25, 99th percentile 3.0.
// The model ignores the spread of the k-NN radius (the tilt goes as 1/r) and
// the one-sided neighbourhoods at edges: over 8 seeds the measured mean was
// 1.3-1.55, the 99th percentile 3.4-4.4 and the maximum 5.1-7.6 (sphere).
// A flipped normal (pi) or a wrong eigenvector (pi / 2) is far beyond the
// maximum bound (0.28 rad on the sphere, 0.07 on the plane).
constexpr double kMeanAngleBound = 2.5;
constexpr double kP99AngleBound = 6.0;
constexpr double kMaxAngleBound = 15.0;

// Per-axis standard deviation of a PCA plane's normal from k neighbours with
// noise sigma along the normal, spread over a disc of radius r (coordinate
// variance r^2 / 4): sigma / (sqrt(k) r / 2).
double NormalTiltSigma(double noise, int k, double radius) {
  return noise / (std::sqrt(static_cast<double>(k)) * radius / 2.0);
}

TEST(EstimateNormals, NoisyPlane) {
  constexpr int kN = 3000;
  constexpr int kK = 20;
  constexpr double kNoise = 1e-3;
  const Eigen::Matrix3d rotation = RandomRotation().toRotationMatrix();
  const Eigen::Vector3d offset(2.0, -1.0, 3.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, kNoise);
  std::vector<Eigen::Vector3d> points(kN);
  for (Eigen::Vector3d& p : points) {
    p = offset +
        rotation * Eigen::Vector3d(u(Random()), u(Random()), normal(Random()));
  }
  const KdTree3 tree(points);
  const std::vector<Eigen::Vector3d> normals =
      EstimateNormals(points, tree, kK, 2);
  ASSERT_EQ(normals.size(), points.size());
  // k neighbours of a 4 m^2 square with N points cover a disc of radius
  // sqrt(k / (pi N / 4)); edge points see half-discs (about as wide).
  const double radius = std::sqrt(kK / (3.14159265358979 * kN / 4.0));
  const double tilt = NormalTiltSigma(kNoise, kK, radius);
  std::vector<double> angles;
  for (const Eigen::Vector3d& n : normals) {
    ASSERT_NEAR(n.norm(), 1.0, kRoundOffTol);
    // The plane holds the centroid, so the sign follows the noise.
    angles.push_back(AngleBetween(n, rotation.col(2), false));
  }
  const AngleStats stats = Summarise(angles);
  EXPECT_LT(stats.mean, kMeanAngleBound * tilt);
  EXPECT_LT(stats.p99, kP99AngleBound * tilt);
  EXPECT_LT(stats.max, kMaxAngleBound * tilt);
}

TEST(EstimateNormals, NoiseFreePlaneIsExact) {
  std::vector<Eigen::Vector3d> points = UniformCube(500, 1.0);
  for (Eigen::Vector3d& p : points) p.z() = 0.25;
  const KdTree3 tree(points);
  for (const Eigen::Vector3d& n : EstimateNormals(points, tree, 8, 1)) {
    EXPECT_NEAR(std::abs(n.z()), 1.0, kRoundOffTol);
  }
}

TEST(EstimateNormals, NoisySphereOutwardAndThreadIndependent) {
  constexpr int kN = 3000;
  constexpr int kK = 20;
  constexpr double kNoise = 1e-3;
  const Eigen::Vector3d centre(0.3, -0.2, 0.1);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector3d> directions(kN), points(kN);
  for (int i = 0; i < kN; ++i) {
    Eigen::Vector3d d;
    do {
      d = Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random()));
    } while (d.norm() < 1e-6);
    directions[i] = d.normalized();
    points[i] = centre + (1.0 + kNoise * normal(Random())) * directions[i];
  }
  const KdTree3 tree(points);
  const std::vector<Eigen::Vector3d> normals =
      EstimateNormals(points, tree, kK, 1);
  // On a unit sphere the fitted plane's normal is radial at the neighbours'
  // centroid, which sits about r / (2 sqrt(k)) from the point: that angle
  // adds to the noise tilt.
  const double radius = std::sqrt(kK / (3.14159265358979 * kN));
  const double tilt =
      std::hypot(NormalTiltSigma(kNoise, kK, radius),
                 radius / (2.0 * std::sqrt(static_cast<double>(kK))));
  std::vector<double> angles;
  for (int i = 0; i < kN; ++i) {
    ASSERT_NEAR(normals[i].norm(), 1.0, kRoundOffTol);
    // Oriented: an inward normal is ~pi off.
    angles.push_back(AngleBetween(normals[i], directions[i], true));
  }
  const AngleStats stats = Summarise(angles);
  EXPECT_LT(stats.mean, kMeanAngleBound * tilt);
  EXPECT_LT(stats.p99, kP99AngleBound * tilt);
  EXPECT_LT(stats.max, kMaxAngleBound * tilt);
  EXPECT_EQ(EstimateNormals(points, tree, kK, 2), normals);
  EXPECT_EQ(EstimateNormals(points, tree, kK, 3), normals);
}

TEST(EstimateNormals, CollinearCoincidentAndTooFewNeighboursGiveZero) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i)
    line.push_back(Eigen::Vector3d(1, 2, -1) * (0.1 * i) +
                   Eigen::Vector3d(3, 0, 1));
  const KdTree3 line_tree(line);
  for (const Eigen::Vector3d& n : EstimateNormals(line, line_tree, 6, 1)) {
    EXPECT_EQ(n, Eigen::Vector3d::Zero());
  }
  const std::vector<Eigen::Vector3d> same(10, Eigen::Vector3d(1, 1, 1));
  const KdTree3 same_tree(same);
  for (const Eigen::Vector3d& n : EstimateNormals(same, same_tree, 4, 1)) {
    EXPECT_EQ(n, Eigen::Vector3d::Zero());
  }
  const std::vector<Eigen::Vector3d> two = {Eigen::Vector3d(0, 0, 0),
                                            Eigen::Vector3d(1, 0, 0)};
  const KdTree3 two_tree(two);
  EXPECT_EQ(EstimateNormals(two, two_tree, 5, 1),
            std::vector<Eigen::Vector3d>(2, Eigen::Vector3d::Zero()));
  // A non-finite point has no neighbours; k below 3 is raised to 3.
  const std::vector<Eigen::Vector3d> triangle = {Eigen::Vector3d(0, 0, 1),
                                                 Eigen::Vector3d(1, 0, 1),
                                                 Eigen::Vector3d(0, 1, 1)};
  const KdTree3 triangle_tree(triangle);
  const std::vector<Eigen::Vector3d> queries = {Eigen::Vector3d(0.2, 0.2, 1.0),
                                                Eigen::Vector3d(kNaN, 0, 0)};
  const std::vector<Eigen::Vector3d> normals =
      EstimateNormals(queries, triangle_tree, 1, 1);
  // The point is the centroid (side 0): the largest component positive.
  EXPECT_NEAR(normals[0].z(), 1.0, kRoundOffTol);
  EXPECT_EQ(normals[1], Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace calib
