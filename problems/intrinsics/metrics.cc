// The metrics of a calibration (docs/calib_camera.md "Metrics"), declared in
// intrinsics.h: ROS's linearity error, the projection uncertainty of a ray,
// the image maps and the monotonic-lens check.
#include "core/report/number_format.h"
#include "problems/intrinsics/corner_costs.h"
#include "problems/intrinsics/intrinsics.h"

#include <Eigen/Eigenvalues>
#include <ceres/cost_function.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace calib::intrinsics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number with `precision` significant digits (%g).
std::string Num(double value, int precision = 3) {
  return FormatSignificant(value, precision);
}

}  // namespace

// ---- Metrics ----------------------------------------------------------------

double LinearityError(CameraModelType type,
                      const std::vector<double>& params,
                      const PlanarBoard& board,
                      const View& view,
                      const std::vector<bool>& use) {
  const Eigen::Matrix3d k = K(params.data());
  // Board row -> (column, undistorted pixel).
  std::map<int, std::vector<std::pair<int, Eigen::Vector2d>>> rows;
  for (size_t c = 0; c < view.pixels.size(); ++c) {
    if (!use.empty() && !use[c]) continue;
    Eigen::Vector3d ray;
    if (!Unproject(type, params.data(), view.pixels[c], &ray) ||
        !(ray.z() > 0.0)) {
      return kNaN;
    }
    const Eigen::Vector3d pixel = k * (ray / ray.z());
    rows[view.ids[c] / board.cols].push_back(
        {view.ids[c] % board.cols, pixel.head<2>()});
  }
  double sum = 0.0;
  int count = 0;
  for (auto& [row, corners] : rows) {
    if (corners.size() < 3) continue;
    std::sort(corners.begin(), corners.end(), [](const auto& a, const auto& b) {
      return a.first < b.first;
    });
    const Eigen::Vector2d a = corners.front().second;
    const Eigen::Vector2d b = corners.back().second;
    const Eigen::Vector2d direction = (b - a).normalized();
    for (size_t i = 1; i + 1 < corners.size(); ++i) {
      const Eigen::Vector2d d = corners[i].second - a;
      const double distance = direction.x() * d.y() - direction.y() * d.x();
      sum += distance * distance;
      ++count;
    }
  }
  return count ? std::sqrt(sum / count) : kNaN;
}

double ProjectionSigmaPx(CameraModelType type,
                         const std::vector<double>& params,
                         const Eigen::MatrixXd& covariance,
                         const Eigen::Vector3d& ray) {
  const int n = NumParams(type);
  CHECK_EQ(covariance.rows(), n);
  Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor> jacobian(2, n);
  double projected[2];
  const std::unique_ptr<ceres::CostFunction> cost(
      CreateRayProjection(type, ray));
  const double* blocks[1] = {params.data()};
  double* jacobians[1] = {jacobian.data()};
  const bool evaluated = cost->Evaluate(blocks, projected, jacobians);
  if (!evaluated) return kNaN;
  const Eigen::Matrix2d pixel_covariance =
      jacobian * covariance * jacobian.transpose();
  const double largest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(pixel_covariance)
          .eigenvalues()
          .maxCoeff();
  return std::sqrt(std::max(0.0, largest));
}

ImageMaps ComputeImageMaps(CameraModelType type,
                           const std::vector<double>& params,
                           const Eigen::MatrixXd& covariance,
                           const Eigen::Vector2i& image_size,
                           int columns) {
  ImageMaps maps;
  const int cols = std::max(2, columns);
  const int rows =
      std::max(2,
               static_cast<int>(std::lround(cols * double(image_size.y()) /
                                            image_size.x())));
  maps.distortion_px = Eigen::MatrixXd::Constant(rows, cols, kNaN);
  const bool with_sigma = covariance.size() > 0;
  if (with_sigma)
    maps.projection_sigma_px = Eigen::MatrixXd::Constant(rows, cols, kNaN);
  const Eigen::Matrix3d k = K(params.data());
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const Eigen::Vector2d pixel(j * (image_size.x() - 1.0) / (cols - 1),
                                  i * (image_size.y() - 1.0) / (rows - 1));
      Eigen::Vector3d ray;
      if (!Unproject(type, params.data(), pixel, &ray)) {
        ++maps.num_not_invertible;
        continue;
      }
      if (ray.z() > 0.0) {
        const Eigen::Vector3d pinhole = k * (ray / ray.z());
        maps.distortion_px(i, j) = (pinhole.head<2>() - pixel).norm();
      }
      if (!with_sigma) continue;
      maps.projection_sigma_px(i, j) =
          ProjectionSigmaPx(type, params, covariance, ray);
    }
  }
  return maps;
}

bool RadialDistortionMonotonic(CameraModelType type,
                               const std::vector<double>& params,
                               const Eigen::Vector2i& image_size,
                               std::string* message) {
  // The distorted normalized radius the lens must reach: the image corner
  // farthest from the principal point.
  double target = 0.0;
  for (const double u : {0.0, image_size.x() - 1.0}) {
    for (const double v : {0.0, image_size.y() - 1.0}) {
      target = std::max(
          target,
          std::hypot((u - params[2]) / params[0], (v - params[3]) / params[1]));
    }
  }
  // The radial part of the lens (Model::DistortedRadius), tangential terms
  // left out.
  auto mapped = [&](double r) {
    return VisitCameraModel(type, [&](auto model) {
      return decltype(model)::DistortedRadius(params.data(), r);
    });
  };
  // r: the undistorted radius (tan of the field angle; the angle itself for
  // the models that are not perspective), walked outwards until the lens
  // reaches the corner.
  const bool perspective = VisitCameraModel(
      type, [](auto model) { return decltype(model)::kPerspective; });
  const double limit = VisitCameraModel(
      type, [](auto model) { return decltype(model)::kMaxRadius; });
  const int steps = 20000;
  double previous = 0.0;
  for (int s = 1; s <= steps; ++s) {
    const double r = limit * s / steps;
    const double value = mapped(r);
    if (!(value > previous)) {
      if (message) {
        const double angle_deg =
            (perspective ? std::atan(r) : r) * 180.0 / M_PI;
        *message = "radial distortion turns back at " + Num(angle_deg, 3) +
                   " deg off axis (distorted radius " + Num(previous, 3) +
                   "), before the image corner (radius " + Num(target, 3) +
                   "): pixels beyond it have two rays";
      }
      return false;
    }
    if (value >= target) return true;
    previous = value;
  }
  if (message) {
    *message = "radial distortion does not reach the image corner (radius " +
               Num(target, 3) + ")";
  }
  return false;
}

}  // namespace calib::intrinsics
