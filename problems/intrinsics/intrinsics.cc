#include "problems/intrinsics/intrinsics.h"

#include "core/optim/covariance.h"
#include "core/optim/robust_scale.h"
#include "core/optim/staged_solve.h"
#include "core/parameter_blocks.h"
#include "core/report/number_format.h"
#include "core/solvers/homography.h"
#include "core/solvers/zhang.h"
#include "problems/intrinsics/corner_costs.h"
#include "problems/intrinsics/view_checks.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

namespace calib::intrinsics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number with `precision` significant digits (%g).
std::string Num(double value, int precision = 3) {
  return FormatSignificant(value, precision);
}

double RobustSigma(std::vector<double> norms) {
  return RobustSigma2d(std::move(norms));
}

// A view that passed the input checks, with its board points.
struct UsableView {
  int input_index = 0;
  std::vector<Eigen::Vector2d> p_on_board;
};

// Evaluates corner (view v, corner k) at params / pose: residual (px, before
// the weight) and, when asked, the Jacobians of the weighted residual w.r.t.
// all the intrinsics (2 x NumParams) and the pose tangent (2 x 6).
bool EvaluateCornerAny(
    CameraModelType type,
    const Eigen::Vector2d& p_on_board,
    const Eigen::Vector2d& observed,
    double weight,
    const double* params,
    const double* pose,
    Eigen::Vector2d* residual,
    Eigen::Matrix<double, 2, Eigen::Dynamic>* jacobian_params,
    Eigen::Matrix<double, 2, 6>* jacobian_pose) {
  const std::unique_ptr<ceres::CostFunction> cost(
      CreateCornerCost(type, p_on_board, observed, weight));
  const double* blocks[2] = {params, pose};
  double r[2];
  Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor> j_params(
      2, NumParams(type));
  Eigen::Matrix<double, 2, kPoseBlockSize, Eigen::RowMajor> j_pose;
  double* jacobians[2] = {j_params.data(), j_pose.data()};
  if (!cost->Evaluate(blocks, r, jacobian_params ? jacobians : nullptr)) {
    return false;
  }
  if (residual) *residual = Eigen::Vector2d(r[0], r[1]) / weight;
  if (jacobian_params) {
    *jacobian_params = j_params;
    Eigen::Matrix<double, kPoseBlockSize, 6, Eigen::RowMajor> plus;
    PoseManifold().PlusJacobian(pose, plus.data());
    *jacobian_pose = j_pose * plus;
  }
  return true;
}

// The covariance of the intrinsics and of every pose from the Gauss-Newton
// normal matrix H = J^T J of the included corners, by the Schur complement
// of the pose blocks (H is block-arrow shaped: each corner touches the
// intrinsics and one pose):
//   S = H_kk - sum_v H_kv H_vv^-1 H_vk,     C_kk = sigma^2 S^-1,
//   C_vv = sigma^2 (H_vv^-1 + H_vv^-1 H_vk S^-1 H_kv H_vv^-1),
// with k the free intrinsics. Linear in the number of views.
struct SchurCovariance {
  bool ok = false;
  std::string message;
  Eigen::MatrixXd intrinsics;  // all parameters, zero rows for fixed ones
  std::vector<Eigen::Matrix<double, 6, 6>> poses;  // tangent (half angle)
};

SchurCovariance ComputeSchurCovariance(
    CameraModelType type,
    const std::vector<double>& params,
    const std::vector<bool>& fixed,
    const std::vector<View>& views,
    const std::vector<UsableView>& usable,
    const std::vector<std::array<double, kPoseBlockSize>>& poses,
    const std::vector<std::vector<bool>>& included,
    double sigma2) {
  SchurCovariance out;
  const int n = static_cast<int>(params.size());
  std::vector<int> free_index;
  for (int i = 0; i < n; ++i) {
    if (!fixed[i]) free_index.push_back(i);
  }
  const int k = static_cast<int>(free_index.size());
  Eigen::MatrixXd h_kk = Eigen::MatrixXd::Zero(k, k);
  Eigen::MatrixXd schur = Eigen::MatrixXd::Zero(k, k);
  std::vector<Eigen::Matrix<double, 6, 6>> h_vv_inverse(usable.size());
  std::vector<Eigen::MatrixXd> h_kv(usable.size());
  Eigen::Matrix<double, 2, Eigen::Dynamic> j_all(2, n);
  Eigen::Matrix<double, 2, 6> j_pose;
  for (size_t v = 0; v < usable.size(); ++v) {
    const View& view = views[usable[v].input_index];
    Eigen::Matrix<double, 6, 6> h_vv = Eigen::Matrix<double, 6, 6>::Zero();
    h_kv[v] = Eigen::MatrixXd::Zero(k, 6);
    for (size_t c = 0; c < view.pixels.size(); ++c) {
      if (!included[v][c]) continue;
      const double w = view.weights.empty() ? 1.0 : view.weights[c];
      if (!EvaluateCornerAny(type,
                             usable[v].p_on_board[c],
                             view.pixels[c],
                             w,
                             params.data(),
                             poses[v].data(),
                             nullptr,
                             &j_all,
                             &j_pose)) {
        continue;
      }
      Eigen::Matrix<double, 2, Eigen::Dynamic> j_k(2, k);
      for (int i = 0; i < k; ++i) j_k.col(i) = j_all.col(free_index[i]);
      h_kk.noalias() += j_k.transpose() * j_k;
      h_kv[v].noalias() += j_k.transpose() * j_pose;
      h_vv.noalias() += j_pose.transpose() * j_pose;
    }
    // The pose block must be well conditioned (relative to its own scale:
    // a view with 1-2 used corners has rank 2-4 up to round-off).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> pose_eigen(
        h_vv);
    const Eigen::Matrix<double, 6, 1> pose_values = pose_eigen.eigenvalues();
    if (!(pose_values.minCoeff() > 1e-12 * pose_values.maxCoeff())) {
      out.message = "the pose of view '" + view.name + "' is not determined";
      return out;
    }
    h_vv_inverse[v] = pose_eigen.eigenvectors() *
                      pose_values.cwiseInverse().asDiagonal() *
                      pose_eigen.eigenvectors().transpose();
    schur.noalias() -= h_kv[v] * h_vv_inverse[v] * h_kv[v].transpose();
  }
  schur += h_kk;
  const int n_all = n;
  if (k == 0) {
    // Every intrinsic held: nothing to marginalize; each pose on its own.
    out.intrinsics = Eigen::MatrixXd::Zero(n_all, n_all);
    out.poses.resize(usable.size());
    for (size_t v = 0; v < usable.size(); ++v) {
      out.poses[v] = sigma2 * h_vv_inverse[v];
    }
    out.ok = true;
    return out;
  }
  // Rank test on the Jacobi-scaled Schur complement, as
  // ComputeTangentCovariance does for small problems.
  Eigen::VectorXd scale = schur.diagonal().cwiseMax(1e-300).cwiseSqrt();
  const Eigen::MatrixXd scaled = scale.cwiseInverse().asDiagonal() * schur *
                                 scale.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
  const Eigen::VectorXd values = eigen.eigenvalues();
  if (!(values.minCoeff() > 1e-14 * values.maxCoeff())) {
    const Eigen::VectorXd weakest = eigen.eigenvectors().col(0);
    int worst = 0;
    weakest.cwiseAbs().maxCoeff(&worst);
    out.message = "rank deficient: the data does not determine '" +
                  ParamNames(type)[free_index[worst]] +
                  "' (fix it with --fix, or add views that tilt the board)";
    return out;
  }
  const Eigen::MatrixXd scaled_inverse = eigen.eigenvectors() *
                                         values.cwiseInverse().asDiagonal() *
                                         eigen.eigenvectors().transpose();
  const Eigen::MatrixXd schur_inverse = scale.cwiseInverse().asDiagonal() *
                                        scaled_inverse *
                                        scale.cwiseInverse().asDiagonal();
  out.intrinsics = Eigen::MatrixXd::Zero(n, n);
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) {
      out.intrinsics(free_index[a], free_index[b]) =
          sigma2 * schur_inverse(a, b);
    }
  }
  out.poses.resize(usable.size());
  for (size_t v = 0; v < usable.size(); ++v) {
    const Eigen::MatrixXd g = h_kv[v] * h_vv_inverse[v];  // k x 6
    out.poses[v] =
        sigma2 * (h_vv_inverse[v] + g.transpose() * schur_inverse * g);
  }
  out.ok = true;
  return out;
}

void SetPoseSigmas(const Eigen::Matrix<double, 6, 6>& tangent,
                   ViewStats* stats) {
  const Eigen::MatrixXd pose = PoseCovarianceFromTangent(tangent);
  for (int i = 0; i < 3; ++i) {
    stats->rotation_sigma_deg[i] =
        std::sqrt(std::max(0.0, pose(i, i))) * 180.0 / M_PI;
    stats->translation_sigma_m[i] =
        std::sqrt(std::max(0.0, pose(i + 3, i + 3)));
  }
}

ResidualStats StatsOf(const std::vector<CornerResidual>& corners,
                      bool inliers_only) {
  ResidualStats stats;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Vector2d sum2 = Eigen::Vector2d::Zero();
  for (const CornerResidual& c : corners) {
    if (inliers_only && c.outlier) continue;
    if (!c.residual.allFinite()) continue;
    ++stats.num_corners;
    sum += c.residual;
    sum2 += c.residual.cwiseProduct(c.residual);
  }
  if (stats.num_corners == 0) return stats;
  const double m = stats.num_corners;
  stats.mean_px = sum / m;
  stats.rms_px = std::sqrt((sum2.x() + sum2.y()) / (2.0 * m));
  const Eigen::Vector2d var =
      sum2 / m - stats.mean_px.cwiseProduct(stats.mean_px);
  stats.std_px = var.cwiseMax(0.0).cwiseSqrt();
  return stats;
}

std::vector<Eigen::Vector2d> PointsOf(const PlanarBoard& board,
                                      const View& view) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(view.ids.size());
  for (int id : view.ids) points.push_back(board.Point(id));
  return points;
}

// Checks one view's arrays; empty when fine, else the reason.
std::string CheckView(const PlanarBoard& board, const View& view) {
  if (view.ids.size() != view.pixels.size()) {
    return "ids and pixels differ in size";
  }
  if (!view.weights.empty() && view.weights.size() != view.pixels.size()) {
    return "weights and pixels differ in size";
  }
  std::vector<bool> seen(static_cast<size_t>(board.cols) * board.rows, false);
  for (size_t i = 0; i < view.ids.size(); ++i) {
    const int id = view.ids[i];
    if (id < 0 || id >= board.cols * board.rows) {
      return "corner id " + std::to_string(id) + " is not on the " +
             std::to_string(board.cols) + "x" + std::to_string(board.rows) +
             " board";
    }
    if (seen[id]) return "corner id " + std::to_string(id) + " given twice";
    seen[id] = true;
    if (!view.pixels[i].allFinite()) {
      return "corner " + std::to_string(id) + " is not finite";
    }
    if (!view.weights.empty() &&
        !(view.weights[i] > 0.0 && std::isfinite(view.weights[i]))) {
      return "corner " + std::to_string(id) + " has weight " +
             Num(view.weights[i]) + " (must be > 0)";
    }
  }
  return "";
}

// The closed form the model starts from (Model::kSeed).
CameraSeed SeedOf(CameraModelType type) {
  return VisitCameraModel(type,
                          [](auto model) { return decltype(model)::kSeed; });
}

// Params from the seed for `type`: the seed's [fx, fy, cx, cy, distortion...]
// (the layout of CameraSeed) converted by the model's ParamsFromSeed (Zhang's
// k1, k2 in the first slots and zeros elsewhere for the perspective models,
// the Kannala-Brandt fit as it is, or fitted to the model's lens);
// std::nullopt when the model cannot represent the seed.
std::optional<std::vector<double>> ParamsFromSeed(
    CameraModelType type,
    const IntrinsicsSeed& seed,
    const Eigen::Vector2i& image_size) {
  std::vector<double> seed_params(NumSeedParams(SeedOf(type)), 0.0);
  seed_params[0] = seed.camera_matrix(0, 0);
  seed_params[1] = seed.camera_matrix(1, 1);
  seed_params[2] = seed.camera_matrix(0, 2);
  seed_params[3] = seed.camera_matrix(1, 2);
  for (int i = 0; i < seed.distortion.size() &&
                  4 + i < static_cast<int>(seed_params.size());
       ++i) {
    seed_params[4 + i] = seed.distortion[i];
  }
  std::vector<double> params(NumParams(type), 0.0);
  const bool ok = VisitCameraModel(type, [&](auto model) {
    return decltype(model)::ParamsFromSeed(
        seed_params.data(), image_size, params.data());
  });
  if (!ok) return std::nullopt;
  return params;
}

// camera_from_board of one view with known intrinsics, in closed form: the
// pixels unprojected to normalized points (x / z, y / z), their homography
// from the board, and Zhang's pose from it with K = I.
std::optional<Rigid3> PoseFromView(CameraModelType type,
                                   const std::vector<double>& params,
                                   const std::vector<Eigen::Vector2d>& points,
                                   const std::vector<Eigen::Vector2d>& pixels,
                                   std::string* why) {
  std::vector<Eigen::Vector2d> normalized;
  for (size_t c = 0; c < pixels.size(); ++c) {
    Eigen::Vector3d ray;
    if (!Unproject(type, params.data(), pixels[c], &ray) || !(ray.z() > 0.0)) {
      *why = "a corner cannot be unprojected with the intrinsics";
      return std::nullopt;
    }
    normalized.push_back(ray.head<2>() / ray.z());
  }
  const auto h = EstimateHomography(points, normalized, why);
  if (!h) return std::nullopt;
  return PoseFromHomography(Eigen::Matrix3d::Identity(), *h, why);
}

// The calibration as a staged problem: observation k is corner
// index_[k] = (usable view, corner); its residual w (projected - observed) /
// sigma, all intrinsics and the view's pose free (the fixed intrinsics held
// by a SubsetManifold). A view the veto drops loses its corners and its pose.
class CornersProblem : public StagedProblem {
 public:
  CornersProblem(CameraModelType type,
                 const std::vector<bool>& fixed,
                 const std::vector<View>& views,
                 std::vector<UsableView> usable,
                 std::vector<double> params,
                 const std::vector<Rigid3>& poses)
      : type_(type),
        fixed_(fixed),
        views_(views),
        usable_(std::move(usable)),
        params_(std::move(params)),
        dropped_(usable_.size(), false) {
    for (const Rigid3& pose : poses)
      poses_.push_back(PoseBlockFromRigid3(pose));
    for (size_t v = 0; v < usable_.size(); ++v) {
      const View& view = views_[usable_[v].input_index];
      for (size_t c = 0; c < view.pixels.size(); ++c) {
        index_.push_back({static_cast<int>(v), static_cast<int>(c)});
      }
    }
    num_free_intrinsics_ =
        static_cast<int>(std::count(fixed_.begin(), fixed_.end(), false));
  }

  int NumObservations() const override {
    return static_cast<int>(index_.size());
  }
  int ResidualSize(int) const override { return 2; }
  int NumFreeParameters() const override {
    return num_free_intrinsics_ + 6 * NumActiveViews();
  }
  void AddParameterBlocks(ceres::Problem* problem) override {
    // A stage starts: its solve changes the values.
    residuals_stale_ = true;
    stage_sigma_px_ = sigma_px_;
    built_sigma_px_ = sigma_px_;
    built_dropped_ = dropped_;
    const int n = static_cast<int>(params_.size());
    std::vector<int> held;
    for (int i = 0; i < n; ++i) {
      if (fixed_[i]) held.push_back(i);
    }
    AddPartlyHeldBlock(problem, params_.data(), n, held);
    for (size_t v = 0; v < usable_.size(); ++v) {
      if (dropped_[v]) continue;
      problem->AddParameterBlock(
          poses_[v].data(), kPoseBlockSize, CreatePoseManifold());
    }
  }
  void AddResidualBlock(int k,
                        ceres::LossFunction* loss,
                        ceres::Problem* problem) override {
    const auto [v, c] = index_[k];
    CHECK(!dropped_[v]);
    const View& view = views_[usable_[v].input_index];
    problem->AddResidualBlock(CreateCornerCost(type_,
                                               usable_[v].p_on_board[c],
                                               view.pixels[c],
                                               Weight(k) / sigma_px_),
                              loss,
                              params_.data(),
                              poses_[v].data());
  }
  // Every block is whitened by the one sigma: the kept blocks' residuals
  // times sigma then / sigma now, unless a view was dropped since (its pose
  // block is still in the problem).
  double RewhitenKeptBlocks() override {
    if (dropped_ != built_dropped_) return 0.0;
    residuals_stale_ = true;
    stage_sigma_px_ = sigma_px_;
    return built_sigma_px_ / sigma_px_;
  }
  double WhitenedNorm(int k) const override {
    return Weight(k) * ResidualPx(k).norm() / sigma_px_;
  }
  // The robust (Rayleigh median) sigma of the weighted residual norms, from
  // every corner or from the inliers alike.
  void EstimateSigmas(const std::vector<bool>& use, SigmaSource) override {
    std::vector<double> norms;
    for (int k = 0; k < NumObservations(); ++k) {
      if (!use[k]) continue;
      const Eigen::Vector2d r = ResidualPx(k);
      norms.push_back(r.allFinite() ? Weight(k) * r.norm()
                                    : std::numeric_limits<double>::infinity());
    }
    sigma_px_ = std::max(kMinSigmaPx, RobustSigma(std::move(norms)));
  }
  double InSigmas(double px) const override { return px / sigma_px_; }
  // A view left with fewer than 4 inliers cannot hold its pose, and one with
  // more outliers than inliers is a misdetection (wrong corner order, another
  // board) whose few "inliers" fit by chance: dropped, with its corners, and
  // said so.
  bool Veto(std::vector<bool>* inliers, std::string* message) override {
    std::vector<int> total(usable_.size(), 0), kept(usable_.size(), 0);
    for (int k = 0; k < NumObservations(); ++k) {
      ++total[index_[k].first];
      kept[index_[k].first] += (*inliers)[k];
    }
    for (size_t v = 0; v < usable_.size(); ++v) {
      if (dropped_[v]) continue;
      // A board behind the camera, or where the lens model does not see, is
      // an implausible pose, however it fits (view_checks.h).
      const std::optional<UnseenCorner> unseen = FirstUnseenCorner(
          type_, params_, pose(static_cast<int>(v)), usable_[v].p_on_board);
      if (unseen) {
        dropped_[v] = true;
        dropped_messages_.push_back(
            BehindCameraMessage(views_[usable_[v].input_index].name,
                                *unseen,
                                type_,
                                "in the refinement"));
        continue;
      }
      if (kept[v] >= 4 && 2 * kept[v] >= total[v]) continue;
      dropped_[v] = true;
      dropped_messages_.push_back(
          views_[usable_[v].input_index].name + ": " + std::to_string(kept[v]) +
          " of " + std::to_string(total[v]) +
          " corners left after outlier rejection (at least 4 and half "
          "needed)");
    }
    for (int k = 0; k < NumObservations(); ++k) {
      if (dropped_[index_[k].first]) (*inliers)[k] = false;
    }
    if (NumActiveViews() >= 2) return true;
    *message = "fewer than 2 views left after outlier rejection";
    return false;
  }
  std::vector<const double*> CovarianceBlocks() const override {
    return {params_.data()};
  }
  // The Schur-complement covariance (ComputeSchurCovariance), linear in the
  // number of views; the poses' covariances are kept for the view table.
  CovarianceResult Covariance(ceres::Problem*,
                              double scale,
                              const std::vector<bool>& use) override {
    std::vector<UsableView> active;
    std::vector<std::array<double, kPoseBlockSize>> poses;
    std::vector<std::vector<bool>> included;
    for (size_t v = 0; v < usable_.size(); ++v) {
      if (dropped_[v]) continue;
      active.push_back(usable_[v]);
      poses.push_back(poses_[v]);
      included.emplace_back(views_[usable_[v].input_index].pixels.size(),
                            false);
    }
    std::vector<int> slot(usable_.size(), -1);
    for (size_t v = 0, a = 0; v < usable_.size(); ++v) {
      if (!dropped_[v]) slot[v] = static_cast<int>(a++);
    }
    for (int k = 0; k < NumObservations(); ++k) {
      const auto [v, c] = index_[k];
      if (slot[v] >= 0 && use[k]) included[slot[v]][c] = true;
    }
    // The whitened residual variance times the stage's sigma^2: px^2.
    variance_px2_ = scale * stage_sigma_px_ * stage_sigma_px_;
    schur_ = ComputeSchurCovariance(
        type_, params_, fixed_, views_, active, poses, included, variance_px2_);
    CovarianceResult out;
    out.ok = schur_.ok;
    out.message = schur_.message;
    if (schur_.ok) out.tangent = schur_.intrinsics;
    return out;
  }
  ceres::LinearSolverType LinearSolver() const override {
    return ceres::DENSE_SCHUR;
  }
  std::string StageName(StageKind kind,
                        LossType loss,
                        int,
                        double loss_scale_sigmas) const override {
    return CornerStageName(kind, loss, loss_scale_sigmas * sigma_px_);
  }

  int NumActiveViews() const {
    return static_cast<int>(
        std::count(dropped_.begin(), dropped_.end(), false));
  }
  // The residual projected - observed (px, before the weight) of observation
  // k at the current values; NaN where the corner cannot be projected. Every
  // observation's is computed once after each stage: the values change only
  // in a stage's solve, which AddParameterBlocks or RewhitenKeptBlocks starts
  // (the sigma estimates, the flags, the weights and the result read them
  // several times in between).
  Eigen::Vector2d ResidualPx(int k) const {
    if (residuals_stale_) {
      residuals_.resize(index_.size());
      for (size_t i = 0; i < index_.size(); ++i) {
        residuals_[i] = ComputeResidualPx(static_cast<int>(i));
      }
      residuals_stale_ = false;
    }
    return residuals_[k];
  }
  Eigen::Vector2d ComputeResidualPx(int k) const {
    const auto [v, c] = index_[k];
    const Rigid3 pose = Rigid3FromPoseBlock(poses_[v].data());
    const Eigen::Vector2d& b = usable_[v].p_on_board[c];
    Eigen::Vector2d pixel;
    if (!Project(type_,
                 params_.data(),
                 pose * Eigen::Vector3d(b.x(), b.y(), 0.0),
                 &pixel)) {
      return Eigen::Vector2d::Constant(kNaN);
    }
    return pixel - views_[usable_[v].input_index].pixels[index_[k].second];
  }
  double Weight(int k) const {
    const View& view = views_[usable_[index_[k].first].input_index];
    return view.weights.empty() ? 1.0 : view.weights[index_[k].second];
  }
  std::pair<int, int> index(int k) const { return index_[k]; }
  bool dropped(int v) const { return dropped_[v]; }
  const std::vector<UsableView>& usable() const { return usable_; }
  const std::vector<double>& params() const { return params_; }
  Rigid3 pose(int v) const { return Rigid3FromPoseBlock(poses_[v].data()); }
  const std::vector<std::string>& dropped_messages() const {
    return dropped_messages_;
  }
  double sigma_px() const { return sigma_px_; }
  double variance_px2() const { return variance_px2_; }
  const SchurCovariance& schur() const { return schur_; }

 private:
  // Floor of the robust sigma: noise-free corners still whiten finitely.
  static constexpr double kMinSigmaPx = 1e-12;

  const CameraModelType type_;
  const std::vector<bool> fixed_;
  const std::vector<View>& views_;
  const std::vector<UsableView> usable_;
  std::vector<double> params_;
  std::vector<std::array<double, kPoseBlockSize>> poses_;
  std::vector<bool> dropped_;
  std::vector<std::pair<int, int>> index_;
  std::vector<std::string> dropped_messages_;
  int num_free_intrinsics_ = 0;
  double sigma_px_ = 1.0;
  // The sigma of the last stage's fit (its covariance's whitening), and the
  // sigma and the dropped views the last AddParameterBlocks built at.
  double stage_sigma_px_ = 1.0;
  double built_sigma_px_ = 1.0;
  std::vector<bool> built_dropped_;
  // ResidualPx's values, and whether a stage has run since they were computed.
  mutable std::vector<Eigen::Vector2d> residuals_;
  mutable bool residuals_stale_ = true;
  double variance_px2_ = 0.0;
  SchurCovariance schur_;
};

// The usable views of `views` (Result::skipped_views gets the others with
// the reason).
std::vector<UsableView> UsableViews(const PlanarBoard& board,
                                    const std::vector<View>& views,
                                    std::vector<std::string>* skipped) {
  std::vector<UsableView> usable;
  for (size_t i = 0; i < views.size(); ++i) {
    const View& view = views[i];
    std::string why = CheckView(board, view);
    if (why.empty() && view.pixels.size() < 4) {
      why = std::to_string(view.pixels.size()) + " corners, at least 4 needed";
    }
    UsableView u;
    u.input_index = static_cast<int>(i);
    if (why.empty()) {
      u.p_on_board = PointsOf(board, view);
      if (!EstimateHomography(u.p_on_board, view.pixels, &why)) {
        why = "no homography: " + why;
      } else {
        why.clear();
      }
    }
    if (!why.empty()) {
      skipped->push_back(view.name + ": " + why);
      continue;
    }
    usable.push_back(std::move(u));
  }
  return usable;
}

}  // namespace

bool Options::Check(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  for (const std::string& name : fixed) {
    if (!ParamIndex(model, name)) {
      std::string known;
      for (const std::string& p : ParamNames(model)) {
        known += (known.empty() ? "" : ", ") + p;
      }
      return fail("parameter '" + name + "' is not a parameter of " +
                  CameraModelName(model) + " (" + known + ")");
    }
  }
  if (!(loss_scale_px >= 0.0 && std::isfinite(loss_scale_px))) {
    return fail("loss scale must be >= 0 px (0 = automatic)");
  }
  if (!(outlier_sigma >= 0.0 && std::isfinite(outlier_sigma))) {
    return fail("outlier sigma must be >= 0 (0 = flag nothing)");
  }
  if (map_columns < 2 || map_columns > 1000) {
    return fail("map columns must be between 2 and 1000");
  }
  return solve.Check(error);
}

namespace {

// The checks of Calibrate's start; empty when fine.
std::string CheckInputs(const PlanarBoard& board,
                        const Eigen::Vector2i& image_size,
                        const Options& options) {
  std::string error;
  if (!options.Check(&error)) return "invalid options: " + error;
  if (board.cols < 1 || board.rows < 1 || !(board.square_m > 0.0)) {
    return "invalid board";
  }
  if (image_size.x() < 2 || image_size.y() < 2) return "invalid image size";
  return "";
}

// Result's header fields, the same for Seed and Refine.
Result StartResult(const Eigen::Vector2i& image_size, const Options& options) {
  Result result;
  result.model = options.model;
  result.image_size = image_size;
  result.loss = options.loss;
  const int n = NumParams(options.model);
  result.fixed.assign(n, false);
  for (const std::string& name : options.fixed) {
    const std::optional<int> index = ParamIndex(options.model, name);
    if (index) result.fixed[*index] = true;
  }
  return result;
}

// RMS over both axes of the finite residuals.
double RmsPx(const CornersProblem& problem) {
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < problem.NumObservations(); ++k) {
    if (problem.dropped(problem.index(k).first)) continue;
    const Eigen::Vector2d e = problem.ResidualPx(k);
    if (!e.allFinite()) continue;
    sum += e.squaredNorm();
    ++count;
  }
  return count ? std::sqrt(sum / (2.0 * count)) : kNaN;
}

// Step 4's per-corner and per-view results of the solved problem.
void FillCornersAndViews(const PlanarBoard& board,
                         const std::vector<View>& views,
                         const CornersProblem& problem,
                         const StagedSolveResult& solved,
                         Result* result) {
  const CameraModelType type = result->model;
  const SchurCovariance& covariance = problem.schur();
  int view_slot = 0;
  int k = 0;
  for (size_t v = 0; v < problem.usable().size(); ++v) {
    const View& view = views[problem.usable()[v].input_index];
    const int first = k;
    k += static_cast<int>(view.pixels.size());
    if (problem.dropped(v)) continue;
    ViewStats stats;
    stats.name = view.name;
    stats.num_corners = static_cast<int>(view.pixels.size());
    stats.camera_from_board = problem.pose(static_cast<int>(v));
    if (covariance.ok) SetPoseSigmas(covariance.poses[view_slot], &stats);
    std::vector<bool> is_inlier(view.pixels.size(), true);
    double sum_all = 0.0, sum_in = 0.0;
    int n_in = 0;
    for (size_t c = 0; c < view.pixels.size(); ++c) {
      const int obs = first + static_cast<int>(c);
      CornerResidual corner;
      corner.view = view_slot;
      corner.id = view.ids[c];
      corner.observed = view.pixels[c];
      corner.residual = problem.ResidualPx(obs);
      corner.weight = problem.Weight(obs);
      corner.robust_weight = solved.weights[obs];
      corner.outlier = solved.is_outlier[obs];
      is_inlier[c] = !corner.outlier;
      const double e2 =
          corner.residual.allFinite() ? corner.residual.squaredNorm() : 0.0;
      sum_all += e2;
      if (!corner.outlier) {
        sum_in += e2;
        ++n_in;
      } else {
        ++stats.num_outliers;
      }
      result->corners.push_back(corner);
    }
    stats.rms_error_px = std::sqrt(sum_all / (2.0 * stats.num_corners));
    stats.inlier_rms_error_px = n_in ? std::sqrt(sum_in / (2.0 * n_in)) : kNaN;
    stats.linearity_px =
        LinearityError(type, problem.params(), board, view, {});
    stats.inlier_linearity_px =
        LinearityError(type, problem.params(), board, view, is_inlier);
    result->views.push_back(stats);
    result->view_indices.push_back(problem.usable()[v].input_index);
    ++view_slot;
  }
  result->num_outliers = 0;
  for (const CornerResidual& c : result->corners) {
    result->num_outliers += c.outlier;
  }
  result->all = StatsOf(result->corners, false);
  result->inliers = StatsOf(result->corners, true);
  // Linearity over all views: RMS of the per-view values, weighted alike.
  auto linearity_over_views = [&](bool inlier) {
    double sum = 0.0;
    int count = 0;
    for (const ViewStats& s : result->views) {
      const double value = inlier ? s.inlier_linearity_px : s.linearity_px;
      if (!std::isfinite(value)) continue;
      sum += value * value;
      ++count;
    }
    return count ? std::sqrt(sum / count) : kNaN;
  };
  result->all.linearity_px = linearity_over_views(false);
  result->inliers.linearity_px = linearity_over_views(true);
}

// The checks of a refined result, as warnings; the image maps.
void AddChecks(const Options& options, Result* result) {
  const CameraModelType type = result->model;
  const std::vector<double>& params = result->refined.params;
  const int n = NumParams(type);
  if (result->views.size() < 3) {
    result->warnings.push_back(
        "only " + std::to_string(result->views.size()) +
        " views: the principal point and the distortion are barely "
        "determined (no redundancy in Zhang's constraints); use 10-20 views "
        "that tilt the board and cover the image");
  }
  std::string monotonic_message;
  result->distortion_monotonic = RadialDistortionMonotonic(
      type, params, result->image_size, &monotonic_message);
  if (!result->distortion_monotonic)
    result->warnings.push_back(monotonic_message);
  result->maps = ComputeImageMaps(type,
                                  params,
                                  result->refined.covariance,
                                  result->image_size,
                                  options.map_columns);
  result->invertible_over_image = result->maps.num_not_invertible == 0;
  if (!result->invertible_over_image) {
    result->warnings.push_back(
        "the model cannot be inverted over the whole image (grey cells of the "
        "distortion map): undistorting those pixels fails");
  }
  if (!result->refined.covariance.size()) {
    result->warnings.push_back("no covariance: " +
                               result->refined.covariance_message);
    return;
  }
  const std::vector<std::string> names = ParamNames(type);
  for (int i = 0; i < n; ++i) {
    if (result->fixed[i]) continue;
    const double sigma =
        std::sqrt(std::max(0.0, result->refined.covariance(i, i)));
    if (sigma > std::abs(params[i])) {
      result->warnings.push_back(
          names[i] + " = " + Num(params[i], 4) + " +- " + Num(sigma, 3) +
          (i < 4 ? ": not determined by the data (add views that tilt the "
                   "board and cover the image)"
                 : ": not significantly different from 0; --fix=" + names[i] +
                       " would hold it at its seed value"));
    }
  }
}

}  // namespace

Result Seed(const PlanarBoard& board,
            const std::vector<View>& views,
            const Eigen::Vector2i& image_size,
            const Options& options) {
  Result result = StartResult(image_size, options);
  result.message = CheckInputs(board, image_size, options);
  if (!result.message.empty()) return result;
  const CameraModelType type = options.model;
  std::vector<UsableView> usable =
      UsableViews(board, views, &result.skipped_views);
  if (usable.size() < 2) {
    result.message =
        "need at least 2 usable views, have " + std::to_string(usable.size());
    return result;
  }

  // Zhang's alternation redoes every view's homography each round (up to 50
  // rounds), so with many views it runs on kMaxSeedViews of them, evenly
  // spaced; every view's pose then comes from the seed's camera
  // (PoseFromView). K from 24 views is as good a start as from 1000.
  std::vector<int> seed_views;
  const int num_usable = static_cast<int>(usable.size());
  for (int k = 0; k < std::min(num_usable, kMaxSeedViews); ++k) {
    seed_views.push_back(
        num_usable <= kMaxSeedViews
            ? k
            : static_cast<int>(int64_t{k} * num_usable / kMaxSeedViews));
  }
  std::vector<std::vector<Eigen::Vector2d>> seed_points, seed_pixels;
  for (int v : seed_views) {
    seed_points.push_back(usable[v].p_on_board);
    seed_pixels.push_back(views[usable[v].input_index].pixels);
  }
  std::string why;
  const std::optional<IntrinsicsSeed> seed =
      SeedOf(type) == CameraSeed::kKannalaBrandt
          ? SeedKannalaBrandt(seed_points, seed_pixels, image_size, &why)
          : SeedIntrinsics(seed_points, seed_pixels, image_size, &why);
  if (!seed) {
    result.message = "closed-form seed failed: " + why;
    return result;
  }
  const std::optional<std::vector<double>> seed_params =
      ParamsFromSeed(type, *seed, image_size);
  if (!seed_params) {
    result.message = "closed-form seed failed: no " + CameraModelName(type) +
                     " lens matches the seed's";
    return result;
  }
  const std::vector<double> params = *seed_params;
  std::vector<Rigid3> seed_poses(usable.size());
  for (size_t k = 0; k < seed_views.size(); ++k) {
    seed_poses[seed_views[k]] = seed->camera_from_board[k];
  }
  if (seed_views.size() < usable.size()) {
    for (size_t v = 0; v < usable.size(); ++v) {
      std::optional<Rigid3> pose =
          PoseFromView(type,
                       params,
                       usable[v].p_on_board,
                       views[usable[v].input_index].pixels,
                       &why);
      if (!pose) {
        // The seed's distortion may not invert at the edge of the image
        // (Zhang's k1, k2 are a fit to the corners only): the pinhole pose of
        // the pixels' homography, as Zhang's first pass has it.
        const auto h = EstimateHomography(
            usable[v].p_on_board, views[usable[v].input_index].pixels, &why);
        if (h) pose = PoseFromHomography(seed->camera_matrix, *h, &why);
      }
      if (!pose) {
        result.message = "closed-form pose of view '" +
                         views[usable[v].input_index].name + "' failed: " + why;
        return result;
      }
      seed_poses[v] = *pose;
    }
  }
  result.closed_form.params = params;
  result.closed_form.camera_from_board = seed_poses;
  for (const UsableView& u : usable)
    result.view_indices.push_back(u.input_index);
  const CornersProblem at_seed(
      type, result.fixed, views, std::move(usable), params, seed_poses);
  result.closed_form.rms_error_px = RmsPx(at_seed);
  result.closed_form.covariance_message =
      "not computed: Zhang's closed form is a linear fit of homographies, "
      "not a maximum-likelihood estimate";
  result.ok = true;
  return result;
}

Result Refine(const PlanarBoard& board,
              const std::vector<View>& views,
              const Eigen::Vector2i& image_size,
              const Result& seeded,
              const Options& options) {
  Result result = StartResult(image_size, options);
  result.message = CheckInputs(board, image_size, options);
  if (!result.message.empty()) return result;
  CHECK(seeded.ok);
  CHECK_EQ(seeded.view_indices.size(),
           seeded.closed_form.camera_from_board.size());
  CHECK_EQ(seeded.closed_form.params.size(),
           static_cast<size_t>(NumParams(options.model)));
  result.skipped_views = seeded.skipped_views;
  result.closed_form = seeded.closed_form;
  // A view whose seed puts the board behind the camera is dropped before the
  // solve (view_checks.h).
  std::vector<UsableView> usable;
  std::vector<Rigid3> seed_poses;
  for (size_t v = 0; v < seeded.view_indices.size(); ++v) {
    const int index = seeded.view_indices[v];
    std::vector<Eigen::Vector2d> points = PointsOf(board, views[index]);
    const Rigid3& pose = seeded.closed_form.camera_from_board[v];
    const std::optional<UnseenCorner> unseen = FirstUnseenCorner(
        options.model, seeded.closed_form.params, pose, points);
    if (unseen) {
      result.skipped_views.push_back(
          BehindCameraMessage(views[index].name,
                              *unseen,
                              options.model,
                              "at the closed-form seed"));
      continue;
    }
    usable.push_back({index, std::move(points)});
    seed_poses.push_back(pose);
  }
  if (usable.size() < 2) {
    result.message = "need at least 2 usable views, have " +
                     std::to_string(usable.size()) +
                     " with the board in front of the camera";
    return result;
  }
  result.closed_form.camera_from_board = seed_poses;
  CornersProblem problem(options.model,
                         result.fixed,
                         views,
                         std::move(usable),
                         seeded.closed_form.params,
                         seed_poses);

  // 2-3. The staged solve (core/optim/staged_solve.h): with a robust loss two
  // robust stages (the loss scale re-estimated from the first one's
  // residuals), outliers by the k-sigma rule, least squares on the inliers
  // re-flagged while the flags change (at most 3 fits); with kNone least
  // squares on every corner. Covariance by the Schur complement.
  StagedSolveOptions staged;
  staged.loss = options.loss;
  staged.loss_scale = options.loss_scale_px;
  staged.min_auto_loss_scale = kMinAutoLossScalePx;
  staged.outlier_sigma = options.outlier_sigma;
  staged.min_outlier_threshold = kMinOutlierThresholdPx;
  staged.flag_passes = 1;
  staged.solve = options.solve;
  const StagedSolveResult solved = SolveStaged(staged, &problem);
  result.summaries = solved.summaries;
  for (const ReportSolverRun& run : solved.runs) {
    result.stage_names.push_back(run.stage);
  }
  for (const std::string& m : problem.dropped_messages()) {
    result.skipped_views.push_back(m);
  }
  if (!solved.ok) {
    result.message = solved.message;
    const std::string failed = "the refinement failed (";
    if (result.message.rfind(failed, 0) == 0) {
      result.message = "refinement failed: " + solved.summary.message;
    }
    return result;
  }
  if (options.loss != LossType::kNone) {
    result.loss_scale_px = solved.loss_scale_sigmas * problem.sigma_px();
    // The closed form of the views kept.
    result.closed_form.camera_from_board.clear();
    for (size_t v = 0; v < problem.usable().size(); ++v) {
      if (!problem.dropped(v)) {
        result.closed_form.camera_from_board.push_back(seed_poses[v]);
      }
    }
  }
  result.outlier_threshold_px = solved.threshold_sigmas * problem.sigma_px();
  result.degrees_of_freedom = solved.degrees_of_freedom;
  if (!solved.covariance.ok && problem.variance_px2() == 0.0) {
    result.refined.covariance_message =
        "not computed: " + std::to_string(solved.num_residuals) +
        " residuals for " + std::to_string(solved.num_free_parameters) +
        " parameters leave nothing to estimate the noise from";
  } else {
    result.sigma_px = std::sqrt(problem.variance_px2());
    if (solved.covariance.ok) {
      result.refined.covariance = solved.covariance.tangent;
    } else {
      result.refined.covariance_message = solved.covariance.message;
    }
  }

  // 4. Results and checks.
  result.refined.params = problem.params();
  for (size_t v = 0; v < problem.usable().size(); ++v) {
    if (!problem.dropped(v)) {
      result.refined.camera_from_board.push_back(
          problem.pose(static_cast<int>(v)));
    }
  }
  result.refined.rms_error_px = RmsPx(problem);
  FillCornersAndViews(board, views, problem, solved, &result);
  AddChecks(options, &result);
  std::vector<std::vector<Eigen::Vector2d>> points;
  for (const int index : result.view_indices)
    points.push_back(PointsOf(board, views[index]));
  for (std::string& w : ViewWarnings(result.views, points))
    result.warnings.push_back(std::move(w));
  result.ok = true;
  return result;
}

Result Calibrate(const PlanarBoard& board,
                 const std::vector<View>& views,
                 const Eigen::Vector2i& image_size,
                 const Options& options) {
  const Result seeded = Seed(board, views, image_size, options);
  if (!seeded.ok) return seeded;
  return Refine(board, views, image_size, seeded, options);
}

// ---- Verify -----------------------------------------------------------------

VerifyResult Verify(CameraModelType type,
                    const std::vector<double>& params,
                    const PlanarBoard& board,
                    const std::vector<View>& views,
                    const SolveOptions& solve) {
  VerifyResult result;
  CHECK_EQ(static_cast<int>(params.size()), NumParams(type));
  for (size_t i = 0; i < views.size(); ++i) {
    const View& view = views[i];
    std::string why = CheckView(board, view);
    if (why.empty() && view.pixels.size() < 4) {
      why = std::to_string(view.pixels.size()) + " corners, at least 4 needed";
    }
    std::vector<Eigen::Vector2d> points = PointsOf(board, view);
    std::optional<Rigid3> pose;
    if (why.empty()) {
      pose = PoseFromView(type, params, points, view.pixels, &why);
      if (!pose) why = "no pose: " + why;
    }
    if (!why.empty()) {
      result.skipped_views.push_back(view.name + ": " + why);
      continue;
    }
    std::array<double, kPoseBlockSize> block = PoseBlockFromRigid3(*pose);
    std::vector<double> fixed_params = params;
    ceres::Problem problem;
    problem.AddParameterBlock(fixed_params.data(), NumParams(type));
    problem.SetParameterBlockConstant(fixed_params.data());
    problem.AddParameterBlock(
        block.data(), kPoseBlockSize, CreatePoseManifold());
    for (size_t c = 0; c < view.pixels.size(); ++c) {
      problem.AddResidualBlock(
          CreateCornerCost(type, points[c], view.pixels[c], 1.0),
          nullptr,
          fixed_params.data(),
          block.data());
    }
    SolveOptions pose_solve = solve;
    pose_solve.linear_solver_type = ceres::DENSE_QR;
    ceres::Solver::Summary summary;
    Solve(pose_solve, &problem, &summary);
    ViewStats stats;
    stats.name = view.name;
    stats.num_corners = static_cast<int>(view.pixels.size());
    stats.camera_from_board = Rigid3FromPoseBlock(block.data());
    double sum = 0.0;
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 2, Eigen::Dynamic> j_params(2, NumParams(type));
    Eigen::Matrix<double, 2, 6> j_pose;
    for (size_t c = 0; c < view.pixels.size(); ++c) {
      CornerResidual corner;
      corner.view = static_cast<int>(result.views.size());
      corner.id = view.ids[c];
      corner.observed = view.pixels[c];
      if (!EvaluateCornerAny(type,
                             points[c],
                             view.pixels[c],
                             1.0,
                             params.data(),
                             block.data(),
                             &corner.residual,
                             &j_params,
                             &j_pose)) {
        // Behind the camera at the fitted pose: not a usable residual.
        corner.residual = Eigen::Vector2d::Constant(kNaN);
        corner.outlier = true;
        result.corners.push_back(corner);
        continue;
      }
      h += j_pose.transpose() * j_pose;
      sum += corner.residual.squaredNorm();
      result.corners.push_back(corner);
    }
    const int evaluated = static_cast<int>(std::count_if(
        result.corners.end() - view.pixels.size(),
        result.corners.end(),
        [](const CornerResidual& c) { return c.residual.allFinite(); }));
    stats.num_outliers = stats.num_corners - evaluated;
    stats.rms_error_px = evaluated ? std::sqrt(sum / (2.0 * evaluated)) : kNaN;
    stats.inlier_rms_error_px = stats.rms_error_px;
    const int dof = 2 * evaluated - 6;
    if (dof > 0) {
      Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(h);
      if (ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() > 0.0) {
        SetPoseSigmas(
            ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity()) * (sum / dof),
            &stats);
      }
    }
    stats.linearity_px = LinearityError(type, params, board, view, {});
    stats.inlier_linearity_px = stats.linearity_px;
    result.views.push_back(stats);
  }
  if (result.views.empty()) {
    result.message = "no view could be checked";
    return result;
  }
  result.all = StatsOf(result.corners, false);
  double lin_sum = 0.0;
  int lin_count = 0;
  for (const ViewStats& s : result.views) {
    if (!std::isfinite(s.linearity_px)) continue;
    lin_sum += s.linearity_px * s.linearity_px;
    ++lin_count;
  }
  result.all.linearity_px = lin_count ? std::sqrt(lin_sum / lin_count) : kNaN;
  result.ok = true;
  return result;
}

}  // namespace calib::intrinsics
