#include "core/synthetic/clouds.h"

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace calib {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

// The shapes at scale 1 (m). Every shape spans x in [-kHalfLength,
// kHalfLength]: x is the longest axis, the one the overlap cut runs along.
constexpr double kHalfLength = 0.5;
constexpr double kHalfWidth = 0.4;            // the plane: y
constexpr double kStructuredHalfWidth = 0.3;  // the height field: y
constexpr double kCylinderRadius = 0.2;

// Outliers: the bounding box grows on each side by this fraction of its
// diagonal (not of its own extent along that axis, which for the plane is
// only the noise: its outliers would hug the plane).
constexpr double kOutlierMarginFraction = 0.2;

struct SurfaceSample {
  Eigen::Vector3d point;
  Eigen::Vector3d normal;  // unit, out of the solid (up for height fields)
};

// ---- the structured shape --------------------------------------------------
//
// Designed so that point-to-plane ICP sees every direction: the box's walls
// (normals along two horizontal directions 25 deg off the axes) and the
// bumps' flanks pin x, y and the rotation about z; the height field pins z
// and the two tilts; the dome adds all of them a little. Nothing repeats
// under a half turn about any axis: the box, the dome and the large bump sit
// in three different quadrants, the box and the dome stand up (a flip about x
// or y turns them into pits), and the bumps differ in size. The numbers were
// checked with a point-to-plane ICP from the PCA starts of partial clouds
// (clouds.h gives the constraint eigenvalues).

// z += amplitude * exp(-|(x, y) - centre|^2 / (2 sigma^2)).
struct Bump {
  double amplitude, x, y, sigma;
};
constexpr std::array<Bump, 5> kBumps = {{
    {0.090, 0.26, 0.10, 0.080},
    {0.070, -0.34, 0.17, 0.050},
    {0.035, -0.02, 0.20, 0.030},
    {-0.060, 0.40, -0.18, 0.050},  // a dent
    {0.040, -0.42, -0.20, 0.035},
}};

// A ridge along the line through (x, y) at `angle_deg` from x: a Gaussian
// profile across (sigma_across) fading out along it (sigma_along).
struct Ridge {
  double amplitude, x, y, angle_deg, sigma_across, sigma_along;
};
constexpr Ridge kRidge = {0.035, -0.05, 0.10, -35.0, 0.025, 0.15};

// A box standing on the field: footprint centre, half sides along its own
// axes, yaw of those axes from x, top height; its walls start below the
// lowest point of the field.
struct Box {
  double x, y, half_u, half_v, yaw_deg, top_z;
};
constexpr Box kBox = {-0.22, -0.06, 0.08, 0.05, 25.0, 0.15};

// Half a ball sunk into the field: its centre on the field at (x, y).
struct Ball {
  double x, y, radius;
};
constexpr Ball kBall = {0.14, -0.15, 0.09};

class StructuredShape {
 public:
  StructuredShape() {
    const double c = std::cos(kRidge.angle_deg * kDegToRad);
    const double s = std::sin(kRidge.angle_deg * kDegToRad);
    ridge_along_ = Eigen::Vector2d(c, s);
    ridge_across_ = Eigen::Vector2d(-s, c);
    const double cb = std::cos(kBox.yaw_deg * kDegToRad);
    const double sb = std::sin(kBox.yaw_deg * kDegToRad);
    box_u_ = Eigen::Vector3d(cb, sb, 0.0);
    box_v_ = Eigen::Vector3d(-sb, cb, 0.0);
    box_centre_ = Eigen::Vector3d(kBox.x, kBox.y, 0.0);
    ball_centre_ = Eigen::Vector3d(kBall.x, kBall.y, Height(kBall.x, kBall.y));

    // The largest area element sqrt(1 + |grad h|^2) of the field and its
    // height range, on a 2.5 mm grid (the narrowest feature has sigma 25 mm,
    // so the grid misses the maximum by far less than the 10 % margin).
    constexpr int kGrid = 400;
    double max_area_element = 1.0;
    min_height_ = std::numeric_limits<double>::infinity();
    max_height_ = -min_height_;
    for (int i = 0; i <= kGrid; ++i) {
      for (int j = 0; j <= kGrid; ++j) {
        const double x = -kHalfLength + 2.0 * kHalfLength * i / kGrid;
        const double y =
            -kStructuredHalfWidth + 2.0 * kStructuredHalfWidth * j / kGrid;
        max_area_element = std::max(max_area_element, AreaElement(x, y));
        const double h = Height(x, y);
        min_height_ = std::min(min_height_, h);
        max_height_ = std::max(max_height_, h);
      }
    }
    envelope_area_element_ = 1.1 * max_area_element;
    box_bottom_z_ = min_height_ - 0.01;

    // Envelope areas of the primitives: the field's domain times the
    // envelope area element, the box's top and four walls, the whole sphere.
    const double wall_height = kBox.top_z - box_bottom_z_;
    areas_ = {4.0 * kHalfLength * kStructuredHalfWidth * envelope_area_element_,
              4.0 * kBox.half_u * kBox.half_v,
              2.0 * kBox.half_v * wall_height,
              2.0 * kBox.half_v * wall_height,
              2.0 * kBox.half_u * wall_height,
              2.0 * kBox.half_u * wall_height,
              4.0 * kPi * kBall.radius * kBall.radius};
  }

  double Height(double x, double y) const {
    double h = 0.0;
    for (const Bump& b : kBumps) {
      const double dx = x - b.x, dy = y - b.y;
      h += b.amplitude *
           std::exp(-(dx * dx + dy * dy) / (2.0 * b.sigma * b.sigma));
    }
    const Eigen::Vector2d d(x - kRidge.x, y - kRidge.y);
    const double across = ridge_across_.dot(d), along = ridge_along_.dot(d);
    h += kRidge.amplitude *
         std::exp(-across * across /
                      (2.0 * kRidge.sigma_across * kRidge.sigma_across) -
                  along * along /
                      (2.0 * kRidge.sigma_along * kRidge.sigma_along));
    return h;
  }

  Eigen::Vector2d Gradient(double x, double y) const {
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (const Bump& b : kBumps) {
      const double dx = x - b.x, dy = y - b.y;
      const double s2 = b.sigma * b.sigma;
      const double e =
          b.amplitude * std::exp(-(dx * dx + dy * dy) / (2.0 * s2));
      g += -e / s2 * Eigen::Vector2d(dx, dy);
    }
    const Eigen::Vector2d d(x - kRidge.x, y - kRidge.y);
    const double across = ridge_across_.dot(d), along = ridge_along_.dot(d);
    const double sa2 = kRidge.sigma_across * kRidge.sigma_across;
    const double sl2 = kRidge.sigma_along * kRidge.sigma_along;
    const double e =
        kRidge.amplitude *
        std::exp(-across * across / (2.0 * sa2) - along * along / (2.0 * sl2));
    g += -e * (across / sa2 * ridge_across_ + along / sl2 * ridge_along_);
    return g;
  }

  // Draws one point uniformly by area on the envelope of the primitives;
  // returns false when it is hidden (inside another solid) or falls outside
  // the field's area element (rejection), so that the accepted points are
  // uniform by area on the visible surface.
  bool Sample(std::mt19937_64* rng, SurfaceSample* sample) const {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::discrete_distribution<int> primitive(areas_.begin(), areas_.end());
    const int k = primitive(*rng);
    if (k == 0) {
      const double x = kHalfLength * (2.0 * unit(*rng) - 1.0);
      const double y = kStructuredHalfWidth * (2.0 * unit(*rng) - 1.0);
      if (unit(*rng) * envelope_area_element_ > AreaElement(x, y)) return false;
      const Eigen::Vector2d g = Gradient(x, y);
      sample->point = Eigen::Vector3d(x, y, Height(x, y));
      sample->normal = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
      return !InsideBox(sample->point) && !InsideBall(sample->point);
    }
    if (k <= 5) {
      // Box faces: 1 top, 2 and 3 the walls facing +-u, 4 and 5 facing +-v.
      const double a = 2.0 * unit(*rng) - 1.0, b = 2.0 * unit(*rng) - 1.0;
      const double z =
          box_bottom_z_ + (kBox.top_z - box_bottom_z_) * unit(*rng);
      Eigen::Vector3d local, normal;
      if (k == 1) {
        local = kBox.half_u * a * box_u_ + kBox.half_v * b * box_v_;
        local.z() = kBox.top_z;
        normal = Eigen::Vector3d::UnitZ();
      } else if (k <= 3) {
        const double side = k == 2 ? 1.0 : -1.0;
        local = side * kBox.half_u * box_u_ + kBox.half_v * a * box_v_;
        local.z() = z;
        normal = side * box_u_;
      } else {
        const double side = k == 4 ? 1.0 : -1.0;
        local = kBox.half_u * a * box_u_ + side * kBox.half_v * box_v_;
        local.z() = z;
        normal = side * box_v_;
      }
      sample->point = box_centre_ + local;
      sample->normal = normal;
      return !BelowField(sample->point) && !InsideBall(sample->point);
    }
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::Vector3d direction;
    do {
      direction = Eigen::Vector3d(normal(*rng), normal(*rng), normal(*rng));
    } while (direction.norm() < 1e-9);
    direction.normalize();
    sample->point = ball_centre_ + kBall.radius * direction;
    sample->normal = direction;
    return !BelowField(sample->point) && !InsideBox(sample->point);
  }

  Eigen::Vector3d BoxMin() const {
    return Eigen::Vector3d(-kHalfLength, -kStructuredHalfWidth, min_height_);
  }
  Eigen::Vector3d BoxMax() const {
    return Eigen::Vector3d(
        kHalfLength,
        kStructuredHalfWidth,
        std::max({max_height_, kBox.top_z, ball_centre_.z() + kBall.radius}));
  }

 private:
  double AreaElement(double x, double y) const {
    return std::sqrt(1.0 + Gradient(x, y).squaredNorm());
  }
  bool InsideBox(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - box_centre_;
    return std::abs(d.dot(box_u_)) < kBox.half_u &&
           std::abs(d.dot(box_v_)) < kBox.half_v && p.z() < kBox.top_z &&
           p.z() > box_bottom_z_;
  }
  bool InsideBall(const Eigen::Vector3d& p) const {
    return (p - ball_centre_).norm() < kBall.radius;
  }
  bool BelowField(const Eigen::Vector3d& p) const {
    return p.z() < Height(p.x(), p.y());
  }

  Eigen::Vector2d ridge_along_, ridge_across_;
  Eigen::Vector3d box_u_, box_v_, box_centre_, ball_centre_;
  double envelope_area_element_ = 1.0;
  double min_height_ = 0.0, max_height_ = 0.0, box_bottom_z_ = 0.0;
  std::array<double, 7> areas_;
};

// ---- sampling ------------------------------------------------------------

// `n` points uniform by area on the shape at scale 1, in the shape's frame.
std::vector<SurfaceSample> SampleShape(CloudShape shape,
                                       const StructuredShape& structured,
                                       int n,
                                       std::mt19937_64* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SurfaceSample> samples;
  samples.reserve(n);
  while (static_cast<int>(samples.size()) < n) {
    SurfaceSample s;
    switch (shape) {
      case CloudShape::kStructured:
        if (!structured.Sample(rng, &s)) continue;
        break;
      case CloudShape::kPlane:
        s.point = Eigen::Vector3d(kHalfLength * (2.0 * unit(*rng) - 1.0),
                                  kHalfWidth * (2.0 * unit(*rng) - 1.0),
                                  0.0);
        s.normal = Eigen::Vector3d::UnitZ();
        break;
      case CloudShape::kCylinder: {
        const double x = kHalfLength * (2.0 * unit(*rng) - 1.0);
        const double angle = 2.0 * kPi * unit(*rng);
        s.normal = Eigen::Vector3d(0.0, std::cos(angle), std::sin(angle));
        s.point = Eigen::Vector3d(x, 0.0, 0.0) + kCylinderRadius * s.normal;
        break;
      }
    }
    samples.push_back(s);
  }
  return samples;
}

// The shape's bounding box at scale 1.
std::pair<Eigen::Vector3d, Eigen::Vector3d> ShapeBounds(
    CloudShape shape, const StructuredShape& structured) {
  switch (shape) {
    case CloudShape::kStructured:
      return {structured.BoxMin(), structured.BoxMax()};
    case CloudShape::kPlane:
      return {Eigen::Vector3d(-kHalfLength, -kHalfWidth, 0.0),
              Eigen::Vector3d(kHalfLength, kHalfWidth, 0.0)};
    case CloudShape::kCylinder:
      break;
  }
  return {Eigen::Vector3d(-kHalfLength, -kCylinderRadius, -kCylinderRadius),
          Eigen::Vector3d(kHalfLength, kCylinderRadius, kCylinderRadius)};
}

// The x of rank `fraction` among the sorted `xs` (clamped to the ends).
double Quantile(std::vector<double> xs, double fraction) {
  const int n = static_cast<int>(xs.size());
  const int k =
      std::clamp(static_cast<int>(std::lround(fraction * n)) - 1, 0, n - 1);
  std::nth_element(xs.begin(), xs.begin() + k, xs.end());
  return xs[k];
}

void AddNoise(double sigma, std::mt19937_64* rng, PointCloud* cloud) {
  if (!(sigma > 0.0)) return;
  std::normal_distribution<double> noise(0.0, sigma);
  for (Eigen::Vector3d& p : cloud->points)
    p += Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng));
}

// Replaces round(fraction * N) points, chosen at random, by points uniform in
// the cloud's bounding box grown by kOutlierMarginFraction of its diagonal on
// each side; their true normals become zero.
void AddOutliers(double fraction,
                 std::mt19937_64* rng,
                 PointCloud* cloud,
                 std::vector<Eigen::Vector3d>* true_normals,
                 std::vector<bool>* is_outlier) {
  const int n = cloud->size();
  is_outlier->assign(n, false);
  const int num_outliers =
      std::clamp(static_cast<int>(std::lround(fraction * n)), 0, n);
  if (num_outliers == 0) return;
  Eigen::Vector3d lo = cloud->points[0], hi = cloud->points[0];
  for (const Eigen::Vector3d& p : cloud->points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // A cloud of one point (or all on one spot) still gets a box to draw from.
  const double margin =
      std::max(kOutlierMarginFraction * (hi - lo).norm(), 1e-3);
  lo.array() -= margin;
  hi.array() += margin;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), *rng);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < num_outliers; ++k) {
    const int i = order[k];
    (*is_outlier)[i] = true;
    for (int d = 0; d < 3; ++d)
      cloud->points[i][d] = lo[d] + (hi[d] - lo[d]) * unit(*rng);
    (*true_normals)[i] = Eigen::Vector3d::Zero();
  }
}

}  // namespace

Rigid3 DefaultCloudTransform() {
  return Rigid3(
      Eigen::Quaterniond(Eigen::AngleAxisd(
          20.0 * kDegToRad, Eigen::Vector3d(1.0, 2.0, 3.0).normalized())),
      Eigen::Vector3d(0.08, -0.05, 0.06));
}

SyntheticClouds MakeSyntheticClouds(const SyntheticCloudsOptions& options,
                                    std::mt19937_64* rng) {
  CHECK(rng != nullptr);
  CHECK_GE(options.num_points, 1);
  CHECK(options.overlap > 0.0 && options.overlap <= 1.0) << options.overlap;
  CHECK(!options.paired || options.overlap == 1.0)
      << "paired clouds need overlap 1";
  CHECK(options.noise_m >= 0.0 && std::isfinite(options.noise_m))
      << options.noise_m;
  CHECK(options.outlier_fraction >= 0.0 && options.outlier_fraction < 1.0)
      << options.outlier_fraction;
  CHECK(options.scale > 0.0 && std::isfinite(options.scale)) << options.scale;

  // Built once (a 400 x 400 grid of the field): never destroyed, as the
  // style guide allows for function-local statics.
  static const StructuredShape& structured = *new StructuredShape();
  const int n = options.num_points;
  std::vector<SurfaceSample> target_samples =
      SampleShape(options.shape, structured, n, rng);
  std::vector<SurfaceSample> source_samples =
      options.paired ? target_samples
                     : SampleShape(options.shape, structured, n, rng);

  // The cut: the target keeps x up to the (1 + overlap) / 2 quantile of the
  // shape's area along x, the source x from the (1 - overlap) / 2 quantile.
  // Quantiles of the samples of both clouds (estimates of the area's, as the
  // samples are uniform by area), so that `overlap` is a fraction of the
  // area also for the structured shape, whose area is not uniform along x.
  if (options.overlap < 1.0) {
    std::vector<double> xs;
    xs.reserve(2 * n);
    for (const SurfaceSample& s : target_samples) xs.push_back(s.point.x());
    for (const SurfaceSample& s : source_samples) xs.push_back(s.point.x());
    const double target_max_x = Quantile(xs, 0.5 * (1.0 + options.overlap));
    const double source_min_x = Quantile(xs, 0.5 * (1.0 - options.overlap));
    target_samples.erase(std::remove_if(target_samples.begin(),
                                        target_samples.end(),
                                        [&](const SurfaceSample& s) {
                                          return s.point.x() > target_max_x;
                                        }),
                         target_samples.end());
    source_samples.erase(std::remove_if(source_samples.begin(),
                                        source_samples.end(),
                                        [&](const SurfaceSample& s) {
                                          return s.point.x() < source_min_x;
                                        }),
                         source_samples.end());
  }

  SyntheticClouds clouds;
  clouds.target_from_source = options.target_from_source;
  const Rigid3 source_from_target = options.target_from_source.Inverse();
  for (const SurfaceSample& s : target_samples) {
    clouds.target.points.push_back(options.scale * s.point);
    clouds.target_true_normals.push_back(s.normal);
  }
  for (const SurfaceSample& s : source_samples) {
    clouds.source.points.push_back(source_from_target *
                                   (options.scale * s.point));
    clouds.source_true_normals.push_back(source_from_target.rotation *
                                         s.normal);
  }
  const auto [lo, hi] = ShapeBounds(options.shape, structured);
  clouds.size_m = options.scale * (hi - lo).norm();

  AddNoise(options.noise_m, rng, &clouds.target);
  AddNoise(options.noise_m, rng, &clouds.source);
  AddOutliers(options.outlier_fraction,
              rng,
              &clouds.target,
              &clouds.target_true_normals,
              &clouds.target_is_outlier);
  AddOutliers(options.outlier_fraction,
              rng,
              &clouds.source,
              &clouds.source_true_normals,
              &clouds.source_is_outlier);
  return clouds;
}

}  // namespace calib
