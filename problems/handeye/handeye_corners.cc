#include "problems/handeye/handeye_corners.h"

#include "core/optim/covariance.h"
#include "core/optim/robust_scale.h"
#include "core/parameter_blocks.h"
#include "problems/handeye/cost_functions.h"
#include "problems/handeye/handeye.h"

#include <ceres/problem.h>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

namespace calib::handeye {
namespace {

constexpr double kMinSigmaPx = 1e-9;
constexpr double kAutoLossScaleSigmas = 3.0;

// One corner's whitened reprojection error through the chain:
//   r = (project(camera_from_target(X, Y, A) * p_in_target) - pixel) / sigma.
template <typename Model>
struct ChainCornerResidual {
  ChainCornerResidual(HandEyeSetup setup,
                      const Rigid3& base_from_gripper,
                      const Eigen::Vector3d& p_in_target,
                      const Eigen::Vector2d& pixel,
                      const std::vector<double>& params,
                      double sigma_px)
      : setup_(setup),
        a_(base_from_gripper),
        p_(p_in_target),
        pixel_(pixel),
        inv_sigma_(1.0 / sigma_px) {
    std::copy(params.begin(), params.end(), params_.begin());
  }

  template <typename T>
  bool operator()(const T* const x, const T* const y, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_x(x + kPoseQx);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_x(x + kPoseTx);
    const Eigen::Map<const Eigen::Quaternion<T>> q_y(y + kPoseQx);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_y(y + kPoseTx);
    Eigen::Quaternion<T> q;
    Eigen::Matrix<T, 3, 1> t;
    PredictCameraPose<T>(setup_,
                         a_.rotation.cast<T>(),
                         a_.translation.cast<T>(),
                         Eigen::Quaternion<T>(q_x),
                         Eigen::Matrix<T, 3, 1>(t_x),
                         Eigen::Quaternion<T>(q_y),
                         Eigen::Matrix<T, 3, 1>(t_y),
                         &q,
                         &t);
    const Eigen::Matrix<T, 3, 1> p_in_camera = q * p_.cast<T>() + t;
    std::array<T, Model::kNumParams> params;
    for (int k = 0; k < Model::kNumParams; ++k) params[k] = T(params_[k]);
    T pixel[2];
    if (!Model::Project(params.data(), p_in_camera.data(), pixel)) return false;
    residuals[0] = (pixel[0] - T(pixel_.x())) * T(inv_sigma_);
    residuals[1] = (pixel[1] - T(pixel_.y())) * T(inv_sigma_);
    return true;
  }

 private:
  const HandEyeSetup setup_;
  const Rigid3 a_;
  const Eigen::Vector3d p_;
  const Eigen::Vector2d pixel_;
  std::array<double, Model::kNumParams> params_{};
  const double inv_sigma_;
};

ceres::CostFunction* CreateChainCorner(HandEyeSetup setup,
                                       const CameraSpec& camera,
                                       const Rigid3& a,
                                       const Eigen::Vector3d& p,
                                       const Eigen::Vector2d& pixel,
                                       double sigma_px) {
  return VisitCameraModel(camera.type, [&](auto model) -> ceres::CostFunction* {
    using Model = decltype(model);
    using Residual = ChainCornerResidual<Model>;
    return new ceres::
        AutoDiffCostFunction<Residual, 2, kPoseBlockSize, kPoseBlockSize>(
            new Residual(setup, a, p, pixel, camera.params, sigma_px));
  });
}

// Reprojection error (px, 2-D) of every corner of every station.
std::vector<std::vector<Eigen::Vector2d>> CornerErrors(
    HandEyeSetup setup,
    const Rigid3& x,
    const Rigid3& y,
    const std::vector<Rigid3>& a,
    const std::vector<StationCorners>& corners,
    const CameraSpec& camera) {
  const std::vector<Rigid3> predicted = PredictCameraFromTarget(setup, x, y, a);
  std::vector<std::vector<Eigen::Vector2d>> errors(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < corners[i].pixels.size(); ++j) {
      Eigen::Vector2d pixel;
      if (!Project(camera.type,
                   camera.params.data(),
                   predicted[i] * corners[i].p_in_target[j],
                   &pixel)) {
        pixel.setConstant(std::numeric_limits<double>::infinity());
      }
      errors[i].push_back(pixel - corners[i].pixels[j]);
    }
  }
  return errors;
}

struct CornerProblem {
  std::array<double, kPoseBlockSize> x;
  std::array<double, kPoseBlockSize> y;
  ceres::Problem problem;
  int num_residuals = 0;
  CornerProblem(HandEyeSetup setup,
                const Rigid3& x0,
                const Rigid3& y0,
                const std::vector<Rigid3>& a,
                const std::vector<StationCorners>& corners,
                const CameraSpec& camera,
                const std::vector<std::vector<bool>>& use,
                double sigma_px,
                LossType loss,
                double loss_scale)
      : x(PoseBlockFromRigid3(x0)), y(PoseBlockFromRigid3(y0)) {
    problem.AddParameterBlock(x.data(), kPoseBlockSize, CreatePoseManifold());
    problem.AddParameterBlock(y.data(), kPoseBlockSize, CreatePoseManifold());
    for (size_t i = 0; i < a.size(); ++i) {
      for (size_t j = 0; j < corners[i].pixels.size(); ++j) {
        if (!use[i][j]) continue;
        problem.AddResidualBlock(CreateChainCorner(setup,
                                                   camera,
                                                   a[i],
                                                   corners[i].p_in_target[j],
                                                   corners[i].pixels[j],
                                                   sigma_px),
                                 CreateLoss(loss, loss_scale),
                                 x.data(),
                                 y.data());
        num_residuals += 2;
      }
    }
  }
  Rigid3 X() const { return Rigid3FromPoseBlock(x.data()); }
  Rigid3 Y() const { return Rigid3FromPoseBlock(y.data()); }
};

double AngleBetween(const Rigid3& p, const Rigid3& q) {
  return RotationAngleBetween(p.rotation, q.rotation);
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  auto middle = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

}  // namespace

CornerRefinement RefineWithCorners(HandEyeSetup setup,
                                   const std::vector<Rigid3>& a,
                                   const std::vector<Rigid3>& b,
                                   const std::vector<StationCorners>& corners,
                                   const CameraSpec& camera,
                                   const Estimate& start,
                                   const std::vector<bool>& use_station,
                                   const CornerOptions& options) {
  CHECK_EQ(a.size(), corners.size());
  CHECK_EQ(a.size(), use_station.size());
  CHECK_EQ(a.size(), b.size());
  const auto begin = std::chrono::steady_clock::now();
  CornerRefinement out;
  const size_t n = a.size();
  std::vector<std::vector<bool>> use(n);
  for (size_t i = 0; i < n; ++i)
    use[i].assign(corners[i].pixels.size(), use_station[i]);

  auto sigma_of = [&](const Rigid3& x, const Rigid3& y) {
    const auto errors = CornerErrors(setup, x, y, a, corners, camera);
    std::vector<double> norms;
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < errors[i].size(); ++j)
        if (use[i][j]) norms.push_back(errors[i][j].norm());
    return std::max(kMinSigmaPx, RobustSigma2d(norms));
  };
  Rigid3 x = start.x, y = start.y;
  SolveOptions solve = options.solve;
  solve.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 12 unknowns
  double sigma = sigma_of(x, y);
  double loss_scale = kAutoLossScaleSigmas;
  const int stages = options.loss == LossType::kNone ? 0 : 2;
  for (int stage = 0; stage < stages; ++stage) {
    loss_scale = options.loss_scale_px > 0.0 ? options.loss_scale_px / sigma
                                             : kAutoLossScaleSigmas;
    CornerProblem cp(
        setup, x, y, a, corners, camera, use, sigma, options.loss, loss_scale);
    if (cp.num_residuals < 14) {
      out.message = "too few corners for the chain refinement";
      return out;
    }
    ceres::Solver::Summary summary;
    if (!Solve(solve, &cp.problem, &summary)) {
      out.message = "the corner refinement failed: " + summary.BriefReport();
      return out;
    }
    out.solver_runs.push_back(
        SolverRunFromSummary("corners: robust " + LossTypeName(options.loss) +
                                 " " + std::to_string(stage + 1),
                             summary));
    x = cp.X();
    y = cp.Y();
    sigma = sigma_of(x, y);
  }
  // Outlier corners, then least squares on the inliers (sigma from their RMS).
  {
    const auto errors = CornerErrors(setup, x, y, a, corners, camera);
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < errors[i].size(); ++j)
        if (use[i][j] &&
            !(errors[i][j].norm() <= options.outlier_sigma * sigma))
          use[i][j] = false;
  }
  for (int pass = 0; pass < 2; ++pass) {
    const auto errors = CornerErrors(setup, x, y, a, corners, camera);
    double ss = 0.0;
    int m = 0;
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < errors[i].size(); ++j)
        if (use[i][j]) {
          ss += errors[i][j].squaredNorm();
          m += 2;
        }
    if (m <= 12) {
      out.message = "too few inlier corners for the chain refinement";
      return out;
    }
    sigma = std::max(kMinSigmaPx, std::sqrt(ss / (m - 12)));
    CornerProblem cp(
        setup, x, y, a, corners, camera, use, sigma, LossType::kNone, 1.0);
    ceres::Solver::Summary summary;
    if (!Solve(solve, &cp.problem, &summary)) {
      out.message = "the corner refinement failed: " + summary.BriefReport();
      return out;
    }
    x = cp.X();
    y = cp.Y();
    if (pass == 1) {
      out.solver_runs.push_back(SolverRunFromSummary(
          "corners: least squares on the inliers", summary));
      const std::optional<double> variance =
          ResidualVariance(LossFreeCost(&cp.problem), cp.num_residuals, 12);
      const CovarianceResult cov =
          variance ? ComputeTangentCovariance(
                         &cp.problem, {cp.x.data(), cp.y.data()}, *variance)
                   : CovarianceResult{};
      if (cov.ok) {
        Eigen::VectorXd d(12);
        d << 2, 2, 2, 1, 1, 1, 2, 2, 2, 1, 1, 1;
        out.refined.covariance = d.asDiagonal() * cov.tangent * d.asDiagonal();
      } else {
        out.refined.covariance_message =
            variance ? cov.message : "no residual degrees of freedom";
      }
    }
  }
  out.sigma_px = sigma;
  out.refined.name = "refined (corners)";
  out.refined.ok = true;
  out.refined.x = x;
  out.refined.y = y;
  FillStationErrors(setup, a, b, &out.refined);
  const auto errors = CornerErrors(setup, x, y, a, corners, camera);
  out.station_rms_px.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.station_outlier_corners.assign(n, 0);
  double ss = 0.0;
  int m = 0;
  for (size_t i = 0; i < n; ++i) {
    double si = 0.0;
    int mi = 0;
    for (size_t j = 0; j < errors[i].size(); ++j) {
      ++out.num_corners;
      if (!use_station[i]) continue;
      if (!use[i][j]) {
        ++out.station_outlier_corners[i];
        ++out.num_outlier_corners;
        continue;
      }
      si += errors[i][j].squaredNorm();
      mi += 2;
    }
    if (mi > 0) out.station_rms_px[i] = std::sqrt(si / mi);
    ss += si;
    m += mi;
  }
  out.rms_px = m > 0 ? std::sqrt(ss / m) : 0.0;
  out.refined.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin)
          .count();
  out.ok = true;
  return out;
}

std::vector<int> ChooseConsistentCandidates(
    const std::vector<Rigid3>& a,
    const std::vector<std::vector<Rigid3>>& candidates) {
  CHECK_EQ(a.size(), candidates.size());
  const size_t n = a.size();
  std::vector<int> chosen(n, 0);
  auto cost = [&](size_t i, int k, bool only_before) {
    std::vector<double> d;
    for (size_t j = 0; j < n; ++j) {
      if (j == i || (only_before && j > i) || candidates[j].empty()) continue;
      d.push_back(
          std::abs(AngleBetween(a[i], a[j]) -
                   AngleBetween(candidates[i][k], candidates[j][chosen[j]])));
    }
    return MedianOf(d);
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 1; i < n; ++i) {
      if (candidates[i].size() < 2) continue;
      int best = 0;
      double best_cost = std::numeric_limits<double>::infinity();
      for (int k = 0; k < static_cast<int>(candidates[i].size()); ++k) {
        const double c = cost(i, k, pass == 0);
        if (c < best_cost) {
          best_cost = c;
          best = k;
        }
      }
      chosen[i] = best;
    }
  }
  // The gauge: the board frame most stations' detections give (with a
  // chessboard's detector order, corner 0 nearest the image's top left).
  int flipped = 0, two = 0;
  for (size_t i = 0; i < n; ++i) {
    if (candidates[i].size() != 2) continue;
    ++two;
    flipped += chosen[i] == 1;
  }
  if (2 * flipped > two) {
    for (size_t i = 0; i < n; ++i)
      if (candidates[i].size() == 2) chosen[i] = 1 - chosen[i];
  }
  return chosen;
}

}  // namespace calib::handeye
