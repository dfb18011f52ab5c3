#include "problems/thermal_rgb/thermal_rgb.h"

#include "core/geometry/planar_board.h"
#include "core/optim/covariance.h"
#include "core/optim/robust_scale.h"
#include "core/optim/staged_solve.h"
#include "core/parameter_blocks.h"
#include "core/report/number_format.h"
#include "core/solvers/pnp.h"
#include "core/solvers/zhang.h"
#include "problems/thermal_rgb/cost_functions.h"

#include <Eigen/Eigenvalues>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace calib::thermal_rgb {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / M_PI;
// Frames need this many corners with a point (PnP needs 4; 6 leaves some
// redundancy for the order decision).
constexpr int kMinCornersPerFrame = 6;
// The automatic loss scale: 3 robust sigmas, at least 0.5 px; outlier
// thresholds at least 0.05 px (as calib_camera's).
// A frame whose PnP pose is further than this from the seed disagrees with
// the others (wrong board, wrong order, moved rig): warned.
constexpr double kFrameDisagreementDeg = 5.0;
constexpr double kFrameDisagreementM = 0.02;
// Boards whose normals all lie within this angle of each other are one
// orientation: the intrinsics are then held (Zhang's closed form refuses 2).
constexpr double kMinNormalSpreadDeg = 5.0;

// A number with `precision` significant digits (%g).
std::string Num(double value, int precision = 3) {
  return FormatSignificant(value, precision);
}

double AngleDeg(const Rigid3& pose) {
  return pose.RotationVector().norm() * kRadToDeg;
}

// One frame during the solve: its used corners and their thermal pixels in
// the RGB order.
struct WorkFrame {
  int input = 0;
  std::vector<int> corners;                   // indices with a point
  std::vector<Eigen::Vector3d> p_in_rgb;      // per used corner (lifted)
  std::vector<Eigen::Vector2d> rgb_px;        // per used corner
  std::vector<Eigen::Vector2d> thermal_px;    // per used corner, order resolved
  std::vector<bool> included;                 // per used corner: not an outlier
  std::vector<std::array<double, 3>> points;  // per used corner: the point
                                              // parameter (depth prior)
};

// The thermal corners as a staged problem over the thermal intrinsics (the
// held ones by a SubsetManifold) and thermal_from_rgb, the lifted RGB points
// fixed: observation k is corner index_[k] = (frame, corner), its residual
// (projected - observed) / sigma. The blocks are the caller's, so the
// depth-prior stage and the covariance that follow see the same values.
class ThermalProblem : public StagedProblem {
 public:
  ThermalProblem(std::vector<WorkFrame>* work,
                 std::vector<double>* params,
                 std::array<double, kPoseBlockSize>* pose,
                 const std::vector<int>& held,
                 int num_free_params)
      : work_(*work),
        params_(*params),
        pose_(*pose),
        held_(held),
        num_free_params_(num_free_params) {
    for (size_t f = 0; f < work_.size(); ++f) {
      for (size_t c = 0; c < work_[f].corners.size(); ++c) {
        index_.push_back({static_cast<int>(f), static_cast<int>(c)});
      }
    }
  }

  int NumObservations() const override {
    return static_cast<int>(index_.size());
  }
  int ResidualSize(int) const override { return 2; }
  int NumFreeParameters() const override { return 6 + num_free_params_; }
  void AddParameterBlocks(ceres::Problem* problem) override {
    AddPartlyHeldBlock(
        problem, params_.data(), static_cast<int>(params_.size()), held_);
    problem->AddParameterBlock(
        pose_.data(), kPoseBlockSize, CreatePoseManifold());
  }
  void AddResidualBlock(int k,
                        ceres::LossFunction* loss,
                        ceres::Problem* problem) override {
    const auto [f, c] = index_[k];
    problem->AddResidualBlock(
        ThermalCornerResidual::Create(
            work_[f].p_in_rgb[c], work_[f].thermal_px[c], 1.0 / sigma_px_),
        loss,
        params_.data(),
        pose_.data());
  }
  double WhitenedNorm(int k) const override {
    return ResidualPx(k).norm() / sigma_px_;
  }
  // The robust (Rayleigh median) sigma, from every corner or the inliers.
  void EstimateSigmas(const std::vector<bool>& use, SigmaSource) override {
    std::vector<double> norms;
    for (int k = 0; k < NumObservations(); ++k) {
      if (!use[k]) continue;
      const Eigen::Vector2d r = ResidualPx(k);
      norms.push_back(r.allFinite() ? r.norm()
                                    : std::numeric_limits<double>::infinity());
    }
    sigma_px_ = std::max(kMinSigmaPx, RobustSigma2d(std::move(norms)));
  }
  double InSigmas(double px) const override { return px / sigma_px_; }
  bool Veto(std::vector<bool>* inliers, std::string* message) override {
    if (std::count(inliers->begin(), inliers->end(), true) >=
        kMinCornersPerFrame) {
      return true;
    }
    *message = "fewer than " + std::to_string(kMinCornersPerFrame) +
               " corners left after outlier rejection";
    return false;
  }
  std::vector<const double*> CovarianceBlocks() const override {
    return {pose_.data()};
  }
  ceres::LinearSolverType LinearSolver() const override {
    return ceres::DENSE_QR;
  }
  std::string StageName(StageKind kind,
                        LossType loss,
                        int,
                        double loss_scale_sigmas) const override {
    return CornerStageName(kind, loss, loss_scale_sigmas * sigma_px_);
  }

  // Observation k's residual (px) at the current values; NaN where the
  // point cannot be projected.
  Eigen::Vector2d ResidualPx(int k) const {
    const auto [f, c] = index_[k];
    double pixel[2];
    if (!ThermalCornerResidual::ProjectThrough(
            params_.data(), pose_.data(), work_[f].p_in_rgb[c].data(), pixel)) {
      return Eigen::Vector2d::Constant(
          std::numeric_limits<double>::quiet_NaN());
    }
    return Eigen::Vector2d(pixel[0], pixel[1]) - work_[f].thermal_px[c];
  }
  std::pair<int, int> index(int k) const { return index_[k]; }
  double sigma_px() const { return sigma_px_; }

 private:
  // Floor of the robust sigma: noise-free corners still whiten finitely.
  static constexpr double kMinSigmaPx = 1e-12;

  std::vector<WorkFrame>& work_;
  std::vector<double>& params_;
  std::array<double, kPoseBlockSize>& pose_;
  const std::vector<int> held_;
  const int num_free_params_;
  std::vector<std::pair<int, int>> index_;
  double sigma_px_ = 1.0;
};

// The largest angle between two frames' board normals (deg; the smallest
// principal direction of each frame's lifted corners).
double BoardNormalSpreadDeg(const std::vector<WorkFrame>& work) {
  double normal_spread_deg = 0.0;
  std::vector<Eigen::Vector3d> normals;
  for (const WorkFrame& w : work) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : w.p_in_rgb) mean += p;
    mean /= static_cast<double>(w.p_in_rgb.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& p : w.p_in_rgb) {
      scatter += (p - mean) * (p - mean).transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
    normals.push_back(eigen.eigenvectors().col(0));
  }
  for (size_t a = 0; a < normals.size(); ++a) {
    for (size_t b = a + 1; b < normals.size(); ++b) {
      const double c = std::min(1.0, std::abs(normals[a].dot(normals[b])));
      normal_spread_deg = std::max(normal_spread_deg, std::acos(c) * kRadToDeg);
    }
  }
  return normal_spread_deg;
}

// Which thermal intrinsics the refinement frees (Result::free_params) and
// why (intrinsics_note, a warning when they are held for lack of views).
void ChooseFreeIntrinsics(int num_posed,
                          double normal_spread_deg,
                          const Options& options,
                          Result* out) {
  Result& result = *out;
  const int n_params = NumParams(kThermalModel);
  const bool one_orientation =
      num_posed < 2 || normal_spread_deg < kMinNormalSpreadDeg;
  std::vector<int> held;
  if (options.fix_intrinsics || one_orientation) {
    result.intrinsics_refined = false;
    const std::string at = options.thermal_guess ? "the guess" : "Zhang's seed";
    result.intrinsics_note =
        options.fix_intrinsics
            ? "thermal intrinsics held at " + at + " (--fix_intrinsics)"
        : num_posed < 2
            ? "thermal intrinsics held at " + at +
                  ": one frame (a planar board in one view) cannot determine "
                  "them together with the pose"
            : "thermal intrinsics held at " + at + ": the boards of the " +
                  std::to_string(num_posed) + " frames are within " +
                  Num(normal_spread_deg, 2) +
                  " deg of parallel (the same view recorded again?), which "
                  "cannot determine them; tilt the board differently";
    if (!options.fix_intrinsics && num_posed >= 2) {
      result.warnings.push_back(result.intrinsics_note);
    }
    for (int i = 0; i < n_params; ++i) held.push_back(i);
  } else {
    result.intrinsics_refined = true;
    for (const std::string& name : options.fixed) {
      held.push_back(*ParamIndex(kThermalModel, name));
    }
    std::sort(held.begin(), held.end());
    held.erase(std::unique(held.begin(), held.end()), held.end());
    result.intrinsics_note = "thermal intrinsics refined from " +
                             std::to_string(num_posed) +
                             " frames (board normals up to " +
                             Num(normal_spread_deg, 3) + " deg apart)";
    if (!held.empty()) {
      std::string names;
      for (int i : held) {
        names += (names.empty() ? "" : ", ") + ParamNames(kThermalModel)[i];
      }
      result.intrinsics_note += "; held at the seed: " + names;
    }
    if (static_cast<int>(held.size()) == n_params) {
      result.intrinsics_refined = false;
    }
  }
  for (int i = 0; i < n_params; ++i) {
    if (std::find(held.begin(), held.end(), i) == held.end()) {
      result.free_params.push_back(i);
    }
  }
}

// Thermal residuals (predicted - observed, px) of every used corner of every
// work frame at `params`, `pose`; from the point parameters (depth prior) or
// the lifted points. NaN where a point cannot be projected.
std::vector<std::vector<Eigen::Vector2d>> ThermalResiduals(
    const std::vector<WorkFrame>& work,
    const std::vector<double>& params,
    const std::array<double, kPoseBlockSize>& pose,
    bool use_points) {
  std::vector<std::vector<Eigen::Vector2d>> out(work.size());
  for (size_t f = 0; f < work.size(); ++f) {
    const WorkFrame& w = work[f];
    for (size_t c = 0; c < w.corners.size(); ++c) {
      const double* p = use_points ? w.points[c].data() : w.p_in_rgb[c].data();
      double pixel[2];
      Eigen::Vector2d r = Eigen::Vector2d::Constant(kNaN);
      if (ThermalCornerResidual::ProjectThrough(
              params.data(), pose.data(), p, pixel)) {
        r = Eigen::Vector2d(pixel[0], pixel[1]) - w.thermal_px[c];
      }
      out[f].push_back(r);
    }
  }
  return out;
}

// The RMS per axis of every residual (+infinity when one is not finite, as a
// seed that cannot project a corner is no seed).
double RmsPx(const std::vector<std::vector<Eigen::Vector2d>>& residuals) {
  double ss = 0.0;
  int count = 0;
  for (const auto& frame : residuals) {
    for (const Eigen::Vector2d& r : frame) {
      const double norm =
          r.allFinite() ? r.norm() : std::numeric_limits<double>::infinity();
      ss += norm * norm;
      ++count;
    }
  }
  return std::sqrt(ss / (2.0 * count));
}

// The per-corner and per-frame results of the refinement (residuals at
// r_final, flags, RMS values, a warning per frame with more outliers than
// inliers) and the refined values into *result.
void FillFrameResults(const std::vector<WorkFrame>& work,
                      const std::vector<std::vector<Eigen::Vector2d>>& r_final,
                      const std::vector<std::vector<bool>>& flagged,
                      const std::vector<double>& params,
                      const std::array<double, kPoseBlockSize>& pose,
                      Result* out_result) {
  Result& result = *out_result;
  double ss_all = 0.0, ss_in = 0.0;
  int n_all = 0, n_in = 0;
  for (size_t f = 0; f < work.size(); ++f) {
    const WorkFrame& w = work[f];
    FrameResult& out = result.frames[w.input];
    double ss_frame = 0.0;
    int n_frame = 0;
    for (size_t c = 0; c < w.corners.size(); ++c) {
      const Eigen::Vector2d& res = r_final[f][c];
      out.residuals_px[w.corners[c]] = res;
      out.outlier[w.corners[c]] = flagged[f][c];
      if (!res.allFinite()) continue;
      ss_all += res.squaredNorm();
      ++n_all;
      if (!flagged[f][c]) {
        ss_in += res.squaredNorm();
        ++n_in;
        ss_frame += res.squaredNorm();
        ++n_frame;
      } else {
        ++out.num_outliers;
        ++result.num_outliers;
      }
    }
    out.rms_px = n_frame ? std::sqrt(ss_frame / (2.0 * n_frame)) : kNaN;
    result.num_used += static_cast<int>(w.corners.size());
    if (out.num_outliers * 2 > static_cast<int>(w.corners.size())) {
      result.warnings.push_back(
          out.name + ": " + std::to_string(out.num_outliers) + " of " +
          std::to_string(w.corners.size()) +
          " corners are outliers (another board, or a misdetection?)");
    }
  }
  result.rms_px = n_all ? std::sqrt(ss_all / (2.0 * n_all)) : kNaN;
  result.inlier_rms_px = n_in ? std::sqrt(ss_in / (2.0 * n_in)) : kNaN;
  result.params = params;
  result.thermal_from_rgb =
      Rigid3(Eigen::Quaterniond(
                 pose[kPoseQw], pose[kPoseQx], pose[kPoseQy], pose[kPoseQz]),
             Eigen::Vector3d(pose[kPoseTx], pose[kPoseTy], pose[kPoseTz]));
}

// A warning for each work frame whose own PnP (its inliers, the refined
// intrinsics) is far from the joint thermal_from_rgb.
void WarnFramesFarFromJoint(const std::vector<FrameObservations>& frames,
                            const std::vector<WorkFrame>& work,
                            Result* out_result) {
  Result& result = *out_result;
  for (const WorkFrame& w : work) {
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector2d> pixels;
    for (size_t c = 0; c < w.corners.size(); ++c) {
      if (!w.included[c]) continue;
      points.push_back(w.p_in_rgb[c]);
      pixels.push_back(w.thermal_px[c]);
    }
    const auto own = SolvePnP(
        CameraSpec{kThermalModel, result.params, {}}, points, pixels, nullptr);
    if (!own) continue;
    const double angle =
        RotationAngleBetween(own->rotation, result.thermal_from_rgb.rotation) *
        kRadToDeg;
    const double shift =
        (own->translation - result.thermal_from_rgb.translation).norm();
    if (angle > kFrameDisagreementDeg || shift > kFrameDisagreementM) {
      result.warnings.push_back(frames[w.input].name +
                                ": its own PnP pose (at the refined "
                                "intrinsics) is " +
                                Num(angle) + " deg, " + Num(shift * 1e3) +
                                " mm from the joint thermal_from_rgb");
    }
  }
}

// 0, 1, ..., n - 1.
std::vector<int> AllIndices(int n) {
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  return all;
}

// A least-squares problem over the thermal intrinsics (`held` entries held),
// thermal_from_rgb and, with free_points, each used corner's 3-D point: the
// thermal residual of every included corner (weighted by thermal_weight with
// the points free, whose RGB and depth priors are added), into *problem.
void BuildLeastSquaresStage(std::vector<WorkFrame>* work,
                            const Options& options,
                            const std::vector<int>& held,
                            double thermal_weight,
                            bool free_points,
                            std::vector<double>* params,
                            std::array<double, kPoseBlockSize>* pose,
                            ceres::Problem* problem) {
  AddPartlyHeldBlock(
      problem, params->data(), static_cast<int>(params->size()), held);
  problem->AddParameterBlock(
      pose->data(), kPoseBlockSize, CreatePoseManifold());
  for (WorkFrame& w : *work) {
    for (size_t c = 0; c < w.corners.size(); ++c) {
      if (!w.included[c]) continue;
      if (!free_points) {
        problem->AddResidualBlock(
            ThermalCornerResidual::Create(w.p_in_rgb[c], w.thermal_px[c], 1.0),
            nullptr,
            params->data(),
            pose->data());
        continue;
      }
      problem->AddResidualBlock(
          ThermalPointResidual::Create(w.thermal_px[c], thermal_weight),
          nullptr,
          params->data(),
          pose->data(),
          w.points[c].data());
      ceres::CostFunction* prior =
          VisitCameraModel(options.rgb.type, [&](auto model) {
            using Model = decltype(model);
            return RgbDepthPrior<Model>::Create(options.rgb.params,
                                                w.rgb_px[c],
                                                w.p_in_rgb[c].z(),
                                                options.rgb_sigma_px,
                                                options.depth_sigma_m);
          });
      problem->AddResidualBlock(prior, nullptr, w.points[c].data());
    }
  }
}

// The covariances of the refined result (with the depth prior: that of known
// sigmas; else scaled by the thermal residual variance) and of the seed pose
// (the same residuals at the seed, intrinsics held) into *result.
void FillCovariances(std::vector<WorkFrame>* work,
                     const Options& options,
                     const std::vector<int>& held,
                     double thermal_weight,
                     int num_inliers,
                     double sigma_thermal_px,
                     std::vector<double>* params,
                     std::array<double, kPoseBlockSize>* pose,
                     Result* out_result) {
  Result& result = *out_result;
  const bool depth_prior = options.depth_sigma_m > 0.0;
  // 3. Covariance of the final fit, scaled by its residual variance.
  {
    ceres::Problem::Options problem_options;
    problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    BuildLeastSquaresStage(work,
                           options,
                           held,
                           thermal_weight,
                           depth_prior,
                           params,
                           pose,
                           &problem);
    const int n_free = 6 + static_cast<int>(result.free_params.size()) +
                       (depth_prior ? 3 * num_inliers : 0);
    const int m = (depth_prior ? 5 : 2) * num_inliers;
    // Known sigmas with the depth prior (scale 1); else the residual
    // variance of the thermal residuals.
    const auto variance =
        depth_prior ? (m > n_free ? std::optional<double>(1.0) : std::nullopt)
                    : ResidualVariance(LossFreeCost(&problem), m, n_free);
    result.sigma_px = depth_prior ? sigma_thermal_px
                      : variance  ? std::sqrt(*variance)
                                  : kNaN;
    if (!variance) {
      result.covariance_message = "not computed: no redundancy (" +
                                  std::to_string(m) + " residuals, " +
                                  std::to_string(n_free) + " parameters)";
    } else {
      std::vector<const double*> blocks = {pose->data()};
      if (!result.free_params.empty()) blocks.push_back(params->data());
      const CovarianceResult cov =
          ComputeTangentCovariance(&problem, blocks, *variance);
      if (!cov.ok) {
        result.covariance_message = "not computed: " + cov.message;
      } else {
        const Eigen::MatrixXd full = PoseCovarianceFromTangent(cov.tangent);
        result.pose_covariance = full.topLeftCorner<6, 6>();
        if (!result.free_params.empty()) {
          const int k = static_cast<int>(result.free_params.size());
          result.intrinsics_covariance = full.block(6, 6, k, k);
        }
        result.has_covariance = true;
      }
    }
  }
  // The seed's covariance: the same residuals at the seed, intrinsics held.
  {
    std::vector<double> seed_params = result.seed_params;
    std::array<double, kPoseBlockSize> seed_pose =
        PoseBlockFromRigid3(result.seed_thermal_from_rgb);
    ceres::Problem::Options problem_options;
    problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    BuildLeastSquaresStage(work,
                           options,
                           AllIndices(static_cast<int>(seed_params.size())),
                           1.0,
                           /*free_points=*/false,
                           &seed_params,
                           &seed_pose,
                           &problem);
    const auto variance =
        ResidualVariance(LossFreeCost(&problem), 2 * num_inliers, 6);
    if (variance) {
      const CovarianceResult cov =
          ComputeTangentCovariance(&problem, {seed_pose.data()}, *variance);
      if (cov.ok) {
        result.seed_pose_covariance =
            PoseCovarianceFromTangent(cov.tangent).topLeftCorner<6, 6>();
        result.has_seed_covariance = true;
      }
    }
  }
}

// The frames Seed() used (FrameResult::used), as work frames: the corners
// with a lifted point, the thermal corners in the order Seed() chose.
std::vector<WorkFrame> WorkFramesOf(
    const std::vector<FrameObservations>& frames,
    const Result& seeded,
    const Options& options) {
  const int n_corners = options.board.NumCorners();
  std::vector<WorkFrame> work;
  for (size_t f = 0; f < frames.size(); ++f) {
    const FrameObservations& frame = frames[f];
    const FrameResult& seen = seeded.frames[f];
    if (!seen.used) continue;
    CHECK_EQ(static_cast<int>(frame.thermal_px.size()), n_corners);
    WorkFrame w;
    w.input = static_cast<int>(f);
    for (int i = 0; i < n_corners; ++i) {
      if (!frame.p_in_rgb[i] || !frame.p_in_rgb[i]->allFinite()) continue;
      w.corners.push_back(i);
      w.p_in_rgb.push_back(*frame.p_in_rgb[i]);
      w.rgb_px.push_back(frame.rgb_px[i]);
      w.thermal_px.push_back(
          frame.thermal_px[seen.reversed ? n_corners - 1 - i : i]);
    }
    w.included.assign(w.corners.size(), true);
    work.push_back(std::move(w));
  }
  return work;
}

}  // namespace

bool Options::Check(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (board.cols < 2 || board.rows < 2 || !(board.square_m > 0.0)) {
    return fail("the board needs cols, rows >= 2 and a positive square size");
  }
  if (thermal_image_size.x() < 2 || thermal_image_size.y() < 2) {
    return fail("the thermal image size is not set");
  }
  if (thermal_guess) {
    if (static_cast<int>(thermal_guess->size()) != NumParams(kThermalModel)) {
      return fail("the thermal guess needs 9 radtan5 parameters");
    }
    for (double v : *thermal_guess) {
      if (!std::isfinite(v)) return fail("the thermal guess is not finite");
    }
    if (!((*thermal_guess)[0] > 0.0 && (*thermal_guess)[1] > 0.0)) {
      return fail("the thermal guess needs fx, fy > 0");
    }
  }
  for (const std::string& name : fixed) {
    if (!ParamIndex(kThermalModel, name)) {
      return fail("unknown thermal parameter '" + name +
                  "' (radtan5 has fx, "
                  "fy, cx, cy, k1, k2, p1, p2, k3)");
    }
  }
  if (!(loss_scale_px >= 0.0 && std::isfinite(loss_scale_px))) {
    return fail("loss_scale_px must be >= 0");
  }
  if (!(outlier_sigma >= 0.0 && std::isfinite(outlier_sigma))) {
    return fail("outlier_sigma must be >= 0");
  }
  if (!(depth_sigma_m >= 0.0 && std::isfinite(depth_sigma_m))) {
    return fail("depth_sigma_m must be >= 0");
  }
  if (depth_sigma_m > 0.0) {
    if (!(rgb_sigma_px > 0.0 && std::isfinite(rgb_sigma_px))) {
      return fail("rgb_sigma_px must be > 0");
    }
    if (static_cast<int>(rgb.params.size()) != NumParams(rgb.type)) {
      return fail("the RGB camera is needed to model depth noise");
    }
  }
  return solve.Check(error);
}

Rigid3 RobustMeanPose(const std::vector<Rigid3>& poses) {
  CHECK(!poses.empty());
  auto distance = [](const Rigid3& a, const Rigid3& b) {
    return RotationAngleBetween(a.rotation, b.rotation) * kRadToDeg / 1.0 +
           (a.translation - b.translation).norm() / 0.010;
  };
  // The medoid.
  size_t best = 0;
  double best_sum = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poses.size(); ++i) {
    double sum = 0.0;
    for (const Rigid3& other : poses) sum += distance(poses[i], other);
    if (sum < best_sum) {
      best_sum = sum;
      best = i;
    }
  }
  Rigid3 mean = poses[best];
  for (int iteration = 0; iteration < 20; ++iteration) {
    Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
    Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
    double w_sum = 0.0;
    for (const Rigid3& pose : poses) {
      const double w = 1.0 / std::max(distance(mean, pose), 1e-3);
      Eigen::Vector4d q = pose.rotation.coeffs();
      if (q.dot(mean.rotation.coeffs()) < 0.0) q = -q;
      q_sum += w * q;
      t_sum += w * pose.translation;
      w_sum += w;
    }
    Eigen::Quaterniond q;
    q.coeffs() = q_sum.normalized();
    const Rigid3 next(q, t_sum / w_sum);
    const double step = distance(mean, next);
    mean = next;
    if (step < 1e-9) break;
  }
  return mean;
}

Result Seed(const std::vector<FrameObservations>& frames,
            const Options& options) {
  Result result;
  std::string error;
  if (!options.Check(&error)) {
    result.message = error;
    return result;
  }
  const int n_corners = options.board.NumCorners();

  // Frames with enough corners with a point.
  std::vector<WorkFrame> work;
  result.frames.resize(frames.size());
  for (size_t f = 0; f < frames.size(); ++f) {
    const FrameObservations& frame = frames[f];
    FrameResult& out = result.frames[f];
    out.name = frame.name;
    out.num_corners = static_cast<int>(frame.rgb_px.size());
    out.residuals_px.assign(frame.rgb_px.size(),
                            Eigen::Vector2d::Constant(kNaN));
    out.outlier.assign(frame.rgb_px.size(), false);
    if (static_cast<int>(frame.rgb_px.size()) != n_corners ||
        frame.p_in_rgb.size() != frame.rgb_px.size() ||
        frame.thermal_px.size() != frame.rgb_px.size()) {
      result.warnings.push_back(
          frame.name + ": skipped: " + std::to_string(frame.rgb_px.size()) +
          " RGB corners, " + std::to_string(frame.p_in_rgb.size()) +
          " points, " + std::to_string(frame.thermal_px.size()) +
          " thermal corners; the board has " + std::to_string(n_corners));
      continue;
    }
    WorkFrame w;
    w.input = static_cast<int>(f);
    for (int i = 0; i < n_corners; ++i) {
      if (frame.p_in_rgb[i] && frame.p_in_rgb[i]->allFinite()) {
        w.corners.push_back(i);
      } else {
        ++out.num_without_depth;
      }
    }
    if (static_cast<int>(w.corners.size()) < kMinCornersPerFrame) {
      result.warnings.push_back(
          frame.name + ": skipped: only " + std::to_string(w.corners.size()) +
          " of " + std::to_string(n_corners) +
          " corners have depth (at least " +
          std::to_string(kMinCornersPerFrame) + " needed)");
      continue;
    }
    for (int i : w.corners) {
      w.p_in_rgb.push_back(*frame.p_in_rgb[i]);
      w.rgb_px.push_back(frame.rgb_px[i]);
    }
    work.push_back(std::move(w));
  }
  if (work.empty()) {
    result.message = "no frame has at least " +
                     std::to_string(kMinCornersPerFrame) +
                     " corners with depth and matching thermal corners";
    return result;
  }
  const int num_frames = static_cast<int>(work.size());

  // 1a. Seed intrinsics: the guess, or Zhang on the thermal views (the board
  // frame's labelling does not matter to Zhang, so the order need not be
  // known yet).
  if (options.thermal_guess) {
    result.seed_params = *options.thermal_guess;
    result.seed_method = "thermal intrinsics: the given guess; ";
  } else {
    if (num_frames < 3) {
      result.message =
          "without a thermal intrinsics guess at least 3 usable frames are "
          "needed (Zhang's closed form), " +
          std::to_string(num_frames) + " given: pass --thermal_intrinsics";
      return result;
    }
    const std::vector<Eigen::Vector2d> board_points =
        BoardCornerPoints(options.board);
    std::vector<std::vector<Eigen::Vector2d>> p_on_board, pixels;
    for (const WorkFrame& w : work) {
      const FrameObservations& frame = frames[w.input];
      std::vector<Eigen::Vector2d> px;
      for (int i = 0; i < n_corners; ++i) px.push_back(frame.thermal_px[i]);
      p_on_board.push_back(board_points);
      pixels.push_back(px);
    }
    std::string why;
    const auto seed =
        SeedIntrinsics(p_on_board, pixels, options.thermal_image_size, &why);
    if (!seed) {
      result.message =
          "Zhang's closed form failed on the thermal views: " + why;
      return result;
    }
    const Eigen::Matrix3d& k = seed->camera_matrix;
    result.seed_params = {k(0, 0), k(1, 1), k(0, 2), k(1, 2), 0, 0, 0, 0, 0};
    for (int i = 0; i < std::min<int>(2, seed->distortion.size()); ++i) {
      result.seed_params[4 + i] = seed->distortion[i];
    }
    result.seed_method = "thermal intrinsics: Zhang's closed form on " +
                         std::to_string(num_frames) + " thermal views (RMS " +
                         Num(seed->rms_error_px) + " px); ";
  }

  // 1b. Corner order and per-frame PnP. A frame whose PnP fails is skipped.
  const CameraSpec thermal_camera{kThermalModel, result.seed_params, {}};
  std::vector<Rigid3> frame_poses;
  std::vector<WorkFrame> posed;
  for (WorkFrame& w : work) {
    const FrameObservations& frame = frames[w.input];
    FrameResult& out = result.frames[w.input];
    std::vector<std::optional<Eigen::Vector3d>> points(n_corners);
    for (size_t k = 0; k < w.corners.size(); ++k)
      points[w.corners[k]] = w.p_in_rgb[k];
    const std::vector<std::optional<Eigen::Vector2d>> pixels(
        frame.thermal_px.begin(), frame.thermal_px.end());
    const CornerOrdersPnP orders =
        SolvePnPBothCornerOrders(thermal_camera, points, pixels);
    const auto& pose_a = orders.as_detected.camera_from_points;
    const auto& pose_r = orders.reversed.camera_from_points;
    out.angle_as_detected_deg = orders.as_detected.angle_deg;
    out.angle_reversed_deg = orders.reversed.angle_deg;
    out.pnp_rms_as_detected_px = orders.as_detected.rms_px;
    out.pnp_rms_reversed_px = orders.reversed.rms_px;
    bool use_reversed = false;
    switch (options.order) {
      case CornerOrder::kAsDetected:
        use_reversed = false;
        break;
      case CornerOrder::kReversed:
        use_reversed = true;
        break;
      case CornerOrder::kAuto:
        use_reversed = !pose_a || (pose_r && out.angle_reversed_deg <
                                                 out.angle_as_detected_deg);
        break;
    }
    const auto& pose = use_reversed ? pose_r : pose_a;
    if (!pose) {
      result.warnings.push_back(frame.name +
                                ": skipped: PnP of the thermal corners failed");
      continue;
    }
    out.reversed = use_reversed;
    out.pnp_thermal_from_rgb = *pose;
    result.num_reversed_frames += use_reversed;
    if (options.order == CornerOrder::kAuto && AngleDeg(*pose) >= 90.0) {
      result.warnings.push_back(
          frame.name +
          ": neither corner order gives a rotation under 90 deg (" +
          Num(out.angle_as_detected_deg) + " as detected, " +
          Num(out.angle_reversed_deg) +
          " reversed): are the cameras really looking the same way?");
    }
    w.thermal_px =
        use_reversed ? orders.reversed.pixels : orders.as_detected.pixels;
    w.included.assign(w.corners.size(), true);
    out.used = true;
    frame_poses.push_back(*pose);
    posed.push_back(std::move(w));
  }
  work = std::move(posed);
  if (work.empty()) {
    result.message = "PnP of the thermal corners failed in every frame";
    return result;
  }
  const int num_posed = static_cast<int>(work.size());
  // calib's detectors number the corners geometrically, so the frames should
  // agree on the order; a mixed choice means a frame is not what it seems.
  if (result.num_reversed_frames > 0 &&
      result.num_reversed_frames < num_posed) {
    result.warnings.push_back(
        "the corner order differs between frames (" +
        std::to_string(result.num_reversed_frames) + " of " +
        std::to_string(num_posed) +
        " reversed): check the detections pictures of those frames");
  }

  // 1c. Seed pose: the robust mean of the frames' poses.
  result.seed_thermal_from_rgb = RobustMeanPose(frame_poses);
  result.seed_method +=
      "thermal_from_rgb: " +
      std::string(num_posed == 1
                      ? "PnP of the frame"
                      : "robust mean of the " + std::to_string(num_posed) +
                            " frames' PnP poses") +
      " (SQPnP + LM)";
  // Which intrinsics are refined: not with one frame, nor when all boards
  // are (nearly) parallel, e.g. one static scene recorded several times: a
  // planar board in one orientation cannot determine them with the pose.
  ChooseFreeIntrinsics(num_posed, BoardNormalSpreadDeg(work), options, &result);
  result.ok = true;
  return result;
}

Result Refine(const std::vector<FrameObservations>& frames,
              const Result& seeded,
              const Options& options) {
  CHECK(seeded.ok);
  CHECK_EQ(seeded.frames.size(), frames.size());
  Result result = seeded;
  result.ok = false;
  const bool depth_prior = options.depth_sigma_m > 0.0;
  const int n_params = NumParams(kThermalModel);
  CHECK_EQ(static_cast<int>(seeded.seed_params.size()), n_params);
  std::vector<int> held;
  for (int i = 0; i < n_params; ++i) {
    if (std::find(seeded.free_params.begin(), seeded.free_params.end(), i) ==
        seeded.free_params.end()) {
      held.push_back(i);
    }
  }
  std::vector<WorkFrame> work = WorkFramesOf(frames, seeded, options);

  // 2. Refinement.
  std::vector<double> params = result.seed_params;
  std::array<double, kPoseBlockSize> pose =
      PoseBlockFromRigid3(result.seed_thermal_from_rgb);
  for (WorkFrame& w : work) {
    w.points.clear();
    for (const Eigen::Vector3d& p : w.p_in_rgb) {
      w.points.push_back({p.x(), p.y(), p.z()});
    }
  }
  double thermal_weight = 1.0;
  auto build = [&](ceres::Problem* problem,
                   std::vector<double>* at_params,
                   std::array<double, kPoseBlockSize>* at_pose,
                   bool free_points,
                   bool hold_intrinsics) {
    BuildLeastSquaresStage(&work,
                           options,
                           hold_intrinsics ? AllIndices(n_params) : held,
                           thermal_weight,
                           free_points,
                           at_params,
                           at_pose,
                           problem);
  };
  auto solve_stage = [&](const std::string& name, bool free_points) -> bool {
    ceres::Problem::Options problem_options;
    problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    build(&problem, &params, &pose, free_points, false);
    SolveOptions solve = options.solve;
    solve.linear_solver_type =
        free_points ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
    ceres::Solver::Summary summary;
    const bool usable = Solve(solve, &problem, &summary);
    result.solver_runs.push_back(SolverRunFromSummary(name, summary));
    if (!usable) {
      result.message = "refinement failed (" + name + "): " + summary.message;
    }
    return usable;
  };

  result.seed_rms_px = RmsPx(ThermalResiduals(work, params, pose, false));

  // The staged solve (core/optim/staged_solve.h): with a robust loss two
  // robust stages (the loss scale re-estimated from the first's residuals),
  // outliers by the k-sigma rule, least squares on the inliers re-checked
  // while the flags change (at most 3 fits); with kNone least squares on
  // every corner, whose flags are reported but kept in the fit.
  ThermalProblem staged_problem(
      &work, &params, &pose, held, static_cast<int>(result.free_params.size()));
  StagedSolveOptions staged;
  staged.loss = options.loss;
  staged.loss_scale = options.loss_scale_px;
  staged.min_auto_loss_scale = kMinAutoLossScalePx;
  staged.outlier_sigma = options.outlier_sigma;
  staged.min_outlier_threshold = kMinOutlierThresholdPx;
  staged.flag_passes = 1;
  staged.covariance = false;  // below, with or without the depth prior
  staged.solve = options.solve;
  const StagedSolveResult solved = SolveStaged(staged, &staged_problem);
  result.solver_runs.insert(
      result.solver_runs.end(), solved.runs.begin(), solved.runs.end());
  if (!solved.ok) {
    result.message = solved.message;
    return result;
  }
  if (options.loss != LossType::kNone) {
    result.loss_scale_px = solved.loss_scale_sigmas * staged_problem.sigma_px();
  }
  result.outlier_threshold_px =
      options.outlier_sigma > 0.0
          ? solved.threshold_sigmas * staged_problem.sigma_px()
          : kMinOutlierThresholdPx;
  // `included`: in the final fit (every corner without a loss); the flags.
  std::vector<std::vector<bool>> flagged(work.size());
  for (size_t f = 0; f < work.size(); ++f) {
    flagged[f].assign(work[f].corners.size(), false);
  }
  for (int k = 0; k < staged_problem.NumObservations(); ++k) {
    const auto [f, c] = staged_problem.index(k);
    flagged[f][c] = solved.is_outlier[k];
    work[f].included[c] =
        options.loss == LossType::kNone || !solved.is_outlier[k];
  }
  int num_inliers = 0;
  for (const WorkFrame& w : work) {
    num_inliers += static_cast<int>(
        std::count(w.included.begin(), w.included.end(), true));
  }

  // With depth noise modelled: least squares with the points free. The RGB
  // and depth sigmas are given; the thermal one is estimated so that the
  // whitened cost matches its degrees of freedom: sigma_t^2 = SS_thermal /
  // (m - n - chi2_priors), m - n = 2 inliers - 6 - free intrinsics (each point
  // adds 3 residuals and 3 parameters), re-solved until it settles (3 rounds).
  // Its covariance is then that of known sigmas (scale 1).
  double sigma_thermal_px = 0.0;
  if (depth_prior) {
    const int dof =
        2 * num_inliers - 6 - static_cast<int>(result.free_params.size());
    auto thermal_ss = [&](bool use_points) {
      const auto r = ThermalResiduals(work, params, pose, use_points);
      double ss = 0.0;
      for (size_t f = 0; f < work.size(); ++f) {
        for (size_t c = 0; c < r[f].size(); ++c) {
          if (work[f].included[c]) ss += r[f][c].squaredNorm();
        }
      }
      return ss;
    };
    sigma_thermal_px = dof > 0 ? std::sqrt(thermal_ss(false) / dof) : 1.0;
    for (int round = 0; round < 3; ++round) {
      thermal_weight = 1.0 / std::max(sigma_thermal_px, 1e-3);
      if (!solve_stage("least squares, inliers, points free (depth sigma " +
                           Num(options.depth_sigma_m * 1e3) +
                           " mm, thermal sigma " + Num(sigma_thermal_px) +
                           " px)",
                       true)) {
        return result;
      }
      double prior_chi2 = 0.0;
      for (WorkFrame& w : work) {
        for (size_t c = 0; c < w.corners.size(); ++c) {
          if (!w.included[c]) continue;
          const Eigen::Vector3d p(
              w.points[c][0], w.points[c][1], w.points[c][2]);
          Eigen::Vector2d pixel;
          if (Project(options.rgb.type, options.rgb.params.data(), p, &pixel)) {
            prior_chi2 += (pixel - w.rgb_px[c]).squaredNorm() /
                          (options.rgb_sigma_px * options.rgb_sigma_px);
          }
          prior_chi2 +=
              std::pow((p.z() - w.p_in_rgb[c].z()) / options.depth_sigma_m, 2);
        }
      }
      const double left = std::max(dof - prior_chi2, 0.25 * dof);
      const double next =
          dof > 0 ? std::sqrt(thermal_ss(true) / left) : sigma_thermal_px;
      const bool settled =
          std::abs(next - sigma_thermal_px) < 0.01 * sigma_thermal_px;
      sigma_thermal_px = next;
      if (settled) break;
    }
  }

  // Results per corner and frame.
  FillFrameResults(work,
                   ThermalResiduals(work, params, pose, depth_prior),
                   flagged,
                   params,
                   pose,
                   &result);

  // Each frame's own PnP at the refined intrinsics against the joint pose: a
  // frame far from it disagrees with the others (another board, a moved rig).
  if (work.size() > 1) WarnFramesFarFromJoint(frames, work, &result);

  // 3. Covariance of the final fit, scaled by its residual variance, and of
  // the seed.
  FillCovariances(&work,
                  options,
                  held,
                  thermal_weight,
                  num_inliers,
                  sigma_thermal_px,
                  &params,
                  &pose,
                  &result);

  if (AngleDeg(result.thermal_from_rgb) >= 90.0) {
    result.warnings.push_back("thermal_from_rgb rotates by " +
                              Num(AngleDeg(result.thermal_from_rgb)) +
                              " deg: the corner order is probably wrong");
  }
  result.ok = true;
  return result;
}

Result Calibrate(const std::vector<FrameObservations>& frames,
                 const Options& options) {
  const Result seeded = Seed(frames, options);
  if (!seeded.ok) return seeded;
  return Refine(frames, seeded, options);
}

}  // namespace calib::thermal_rgb
