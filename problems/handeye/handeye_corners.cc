#include "problems/handeye/handeye_corners.h"

#include "core/optim/covariance.h"
#include "core/optim/robust_scale.h"
#include "core/optim/staged_solve.h"
#include "core/parameter_blocks.h"
#include "problems/handeye/cost_functions.h"
#include "problems/handeye/handeye.h"
#include "problems/handeye/xy_problem.h"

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
    Eigen::Quaternion<T> q;
    Eigen::Matrix<T, 3, 1> t;
    PredictCameraPoseFromBlocks(setup_, a_, x, y, &q, &t);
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

// X and Y on the corners as a staged problem: observation k is corner
// index_[k] = (station, corner), one whitened 2-D block through the chain.
class CornerProblem : public XyProblem {
 public:
  CornerProblem(HandEyeSetup setup,
                const Rigid3& x0,
                const Rigid3& y0,
                const std::vector<Rigid3>& a,
                const std::vector<StationCorners>& corners,
                const CameraSpec& camera)
      : XyProblem(x0, y0),
        setup_(setup),
        a_(a),
        corners_(corners),
        camera_(camera) {
    for (size_t i = 0; i < a.size(); ++i) {
      for (size_t j = 0; j < corners[i].pixels.size(); ++j) {
        index_.push_back({static_cast<int>(i), static_cast<int>(j)});
      }
    }
  }

  int NumObservations() const override {
    return static_cast<int>(index_.size());
  }
  int ResidualSize(int) const override { return 2; }
  void AddResidualBlock(int k,
                        ceres::LossFunction* loss,
                        ceres::Problem* problem) override {
    const auto [i, j] = index_[k];
    problem->AddResidualBlock(CreateChainCorner(setup_,
                                                camera_,
                                                a_[i],
                                                corners_[i].p_in_target[j],
                                                corners_[i].pixels[j],
                                                sigma_px_),
                              loss,
                              x(),
                              y());
  }
  double WhitenedNorm(int k) const override { return ErrorPx(k) / sigma_px_; }
  // Robust: the Rayleigh median sigma. Inliers: the RMS per axis with m - 12
  // degrees of freedom.
  void EstimateSigmas(const std::vector<bool>& use,
                      SigmaSource source) override {
    std::vector<double> norms;
    double ss = 0.0;
    for (int k = 0; k < NumObservations(); ++k) {
      if (!use[k]) continue;
      norms.push_back(ErrorPx(k));
      ss += norms.back() * norms.back();
    }
    const int m = 2 * static_cast<int>(norms.size());
    if (source == SigmaSource::kRobust) {
      sigma_px_ = std::max(kMinSigmaPx, RobustSigma2d(std::move(norms)));
    } else if (m > 12) {
      sigma_px_ = std::max(kMinSigmaPx, std::sqrt(ss / (m - 12)));
    }
  }
  double InSigmas(double px) const override { return px / sigma_px_; }
  bool Veto(std::vector<bool>* inliers, std::string* message) override {
    if (2 * std::count(inliers->begin(), inliers->end(), true) > 12) {
      return true;
    }
    *message = "too few inlier corners for the chain refinement";
    return false;
  }
  std::string StageName(StageKind kind,
                        LossType loss,
                        int index,
                        double) const override {
    return kind == StageKind::kRobust
               ? "corners: robust " + LossTypeName(loss) + " " +
                     std::to_string(index)
           : kind == StageKind::kLeastSquaresAll
               ? "corners: least squares"
               : "corners: least squares on the inliers";
  }

  double sigma_px() const { return sigma_px_; }
  // (station, corner) of observation k.
  std::pair<int, int> index(int k) const { return index_[k]; }

 private:
  double ErrorPx(int k) const {
    const auto [i, j] = index_[k];
    const Rigid3 predicted =
        PredictCameraFromTarget(setup_, X(), Y(), {a_[i]})[0];
    Eigen::Vector2d pixel;
    if (!Project(camera_.type,
                 camera_.params.data(),
                 predicted * corners_[i].p_in_target[j],
                 &pixel)) {
      return std::numeric_limits<double>::infinity();
    }
    return (pixel - corners_[i].pixels[j]).norm();
  }

  const HandEyeSetup setup_;
  const std::vector<Rigid3>& a_;
  const std::vector<StationCorners>& corners_;
  const CameraSpec& camera_;
  std::vector<std::pair<int, int>> index_;
  double sigma_px_ = 1.0;
};

double AngleBetween(const Rigid3& p, const Rigid3& q) {
  return RotationAngleBetween(p.rotation, q.rotation);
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
  CornerProblem problem(setup, start.x, start.y, a, corners, camera);
  std::vector<bool> use_corner(problem.NumObservations());
  int num_used = 0;
  for (int k = 0; k < problem.NumObservations(); ++k) {
    use_corner[k] = use_station[problem.index(k).first];
    num_used += use_corner[k];
  }
  if (2 * num_used < 14) {
    out.message = "too few corners for the chain refinement";
    return out;
  }
  // Robust stages with the corner sigma re-estimated, outlier corners, least
  // squares on the inliers with the sigma from their RMS, covariance scaled
  // by the residual variance (core/optim/staged_solve.h).
  StagedSolveOptions staged;
  staged.loss = options.loss;
  staged.loss_scale = options.loss_scale_px;
  staged.outlier_sigma = options.outlier_sigma;
  staged.flag_passes = 1;
  staged.solve = options.solve;
  const StagedSolveResult solved = SolveStaged(staged, &problem, use_corner);
  out.solver_runs = solved.runs;
  if (!solved.ok) {
    out.message =
        solved.message.rfind("the refinement failed", 0) == 0
            ? "the corner refinement failed: " + solved.summary.BriefReport()
            : solved.message;
    return out;
  }
  if (solved.covariance.ok) {
    out.refined.covariance = TwoPoseCovariance(solved.covariance.tangent);
  } else {
    out.refined.covariance_message = solved.covariance.message;
  }
  std::vector<std::vector<bool>> use(n);
  for (size_t i = 0; i < n; ++i) use[i].assign(corners[i].pixels.size(), false);
  for (int k = 0; k < problem.NumObservations(); ++k) {
    const auto [i, j] = problem.index(k);
    use[i][j] = use_corner[k] && !solved.is_outlier[k];
  }
  const Rigid3 x = problem.X(), y = problem.Y();
  const double sigma = problem.sigma_px();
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
    return Median(d);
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
