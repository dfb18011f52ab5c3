#include "problems/handeye/handeye.h"

#include "core/optim/covariance.h"
#include "core/optim/robust_scale.h"
#include "core/optim/staged_solve.h"
#include "core/parameter_blocks.h"
#include "problems/handeye/cost_functions.h"
#include "problems/handeye/xy_problem.h"

#include <Eigen/Eigenvalues>
#include <ceres/problem.h>
#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>

namespace calib::handeye {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;
// Floors of estimated sigmas: noise-free data must still give finite whitened
// residuals.
constexpr double kMinSigmaRad = 1e-12;
constexpr double kMinSigmaM = 1e-12;
// Motion diversity thresholds.
constexpr double kMinAxisSpread = 0.02;
constexpr double kMinMaxPairRotationDeg = 20.0;
// The direction check calls the given inputs suspicious when a variant fits
// this many times better (RMS rotation residual).
constexpr double kDirectionRatio = 5.0;
// A gripper_from_camera (or _target) longer than this, and longer than Y, is
// implausible (m).
constexpr double kMaxPlausibleXm = 0.5;

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// Rotation residual (rad, camera frame) and translation residual (m) of every
// station.
void StationResiduals(HandEyeSetup setup,
                      const Rigid3& x,
                      const Rigid3& y,
                      const std::vector<Rigid3>& a,
                      const std::vector<Rigid3>& b,
                      std::vector<Eigen::Vector3d>* rotation,
                      std::vector<Eigen::Vector3d>* translation) {
  const std::vector<Rigid3> predicted = PredictCameraFromTarget(setup, x, y, a);
  rotation->resize(a.size());
  translation->resize(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    // As cost_functions.h's StationResidual.
    (*rotation)[i] = RotationVectorFromQuaternion(predicted[i].rotation *
                                                  b[i].rotation.conjugate());
    (*translation)[i] = predicted[i].translation - b[i].translation;
  }
}

// The rotation (rad) and translation (m) residual of one station, as
// cost_functions.h's StationResidual.
void StationResidualAt(HandEyeSetup setup,
                       const Rigid3& x,
                       const Rigid3& y,
                       const Rigid3& a,
                       const Rigid3& b,
                       Eigen::Vector3d* rotation,
                       Eigen::Vector3d* translation) {
  const Rigid3 predicted = setup == HandEyeSetup::kEyeInHand
                               ? x.Inverse() * a.Inverse() * y
                               : y.Inverse() * a * x;
  *rotation =
      RotationVectorFromQuaternion(predicted.rotation * b.rotation.conjugate());
  *translation = predicted.translation - b.translation;
}

// The covariance of the least-squares fit of X and Y in `problem` (its two
// blocks; its residual blocks the stations' 6-D residuals, whitened by the two
// scalar sigmas) under a fuller noise model than those sigmas: one 6 x 6
// covariance S of a station's whitened residual in the camera frame, every
// axis its own and rotation correlated with translation, estimated from the
// residuals (docs/handeye.md "Covariance"):
//   C = H^-1 (sum_i J_i^T S J_i) H^-1,        H = J^T J,
//   S = 1/N sum_i e~_i e~_i^T,                e~_i = (I - L_i)^-1/2 e_i,
// e_i, J_i the whitened residual of station i and its tangent Jacobian, N the
// stations, L_i = J_i H^-1 J_i^T the station's leverage (what the fit took out
// of its residual; with S = I, E[e~ e~^T] = I exactly to first order, Bell &
// McCaffrey 2002). A rotation error about a distant origin (the camera's
// centre, the robot's flange) moves the target sideways by the rotation times
// its distance: two scalars miss that, S does not. When the scalars are right,
// S = I on average and C is the scaled (J^T J)^-1 of before. A sandwich with
// each station's own e_i e_i^T instead of S is as unbiased but scatters far
// more from one data set to the next (a 12 x 12 from N rank-1 terms).
// ok == false, with Ceres' message, when H is rank deficient.
CovarianceResult StationNoiseCovariance(
    ceres::Problem* problem, const std::vector<const double*>& blocks) {
  CovarianceResult result = ComputeTangentCovariance(problem, blocks, 1.0);
  if (!result.ok) return result;
  const Eigen::MatrixXd h_inverse = result.tangent;
  const int n = static_cast<int>(h_inverse.rows());
  // Every station's whitened residual and 6 x n tangent Jacobian, the blocks'
  // columns in the order of `blocks` (as h_inverse's).
  using RowMajor6 = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<ceres::ResidualBlockId> ids;
  problem->GetResidualBlocks(&ids);
  std::vector<Eigen::Matrix<double, 6, 1>> e(ids.size());
  std::vector<Eigen::MatrixXd> j(ids.size());
  std::vector<double*> parameters;
  for (size_t i = 0; i < ids.size(); ++i) {
    problem->GetParameterBlocksForResidualBlock(ids[i], &parameters);
    std::vector<RowMajor6> jacobians(parameters.size());
    std::vector<double*> pointers(parameters.size(), nullptr);
    std::vector<int> columns(parameters.size(), -1);
    for (size_t k = 0; k < parameters.size(); ++k) {
      for (size_t b = 0, offset = 0; b < blocks.size(); ++b) {
        if (blocks[b] == parameters[k]) columns[k] = static_cast<int>(offset);
        offset += problem->ParameterBlockTangentSize(blocks[b]);
      }
      if (columns[k] < 0) continue;  // not asked for: held constant
      jacobians[k].resize(6, problem->ParameterBlockTangentSize(parameters[k]));
      pointers[k] = jacobians[k].data();
    }
    double cost = 0.0;
    if (problem->GetCostFunctionForResidualBlock(ids[i])->num_residuals() !=
            6 ||
        !problem->EvaluateResidualBlock(
            ids[i], false, &cost, e[i].data(), pointers.data())) {
      result.ok = false;
      result.tangent.resize(0, 0);
      result.message = "the station residuals could not be evaluated";
      return result;
    }
    j[i] = Eigen::MatrixXd::Zero(6, n);
    for (size_t k = 0; k < parameters.size(); ++k) {
      if (columns[k] >= 0)
        j[i].middleCols(columns[k], jacobians[k].cols()) = jacobians[k];
    }
  }
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  Matrix6d s = Matrix6d::Zero();
  for (size_t i = 0; i < ids.size(); ++i) {
    const Matrix6d leverage = j[i] * h_inverse * j[i].transpose();
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(
        Matrix6d::Identity() - 0.5 * (leverage + leverage.transpose()));
    // I - L_i has eigenvalues in [0, 1]; the floor keeps a station that alone
    // fixes a direction (eigenvalue 0, residual 0 along it) finite.
    const Vector6d inv_sqrt =
        eigen.eigenvalues().cwiseMax(1e-6).cwiseSqrt().cwiseInverse();
    const Vector6d corrected = eigen.eigenvectors() * inv_sqrt.asDiagonal() *
                               eigen.eigenvectors().transpose() * e[i];
    s += corrected * corrected.transpose() / static_cast<double>(ids.size());
  }
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(n, n);
  for (size_t i = 0; i < ids.size(); ++i)
    meat.noalias() += j[i].transpose() * s * j[i];
  const Eigen::MatrixXd c = h_inverse * meat * h_inverse;
  result.tangent = 0.5 * (c + c.transpose());
  return result;
}

// X and Y as a staged problem: one whitened 6-D residual block per station
// (rotation in sigma_r, translation in sigma_t). The two sigmas weight the
// kinds against each other, so a refit re-estimates them and solves twice.
class StationProblem : public XyProblem {
 public:
  StationProblem(HandEyeSetup setup,
                 const Rigid3& x0,
                 const Rigid3& y0,
                 const std::vector<Rigid3>& a,
                 const std::vector<Rigid3>& b,
                 double sigma_r,
                 double sigma_t)
      : XyProblem(x0, y0),
        setup_(setup),
        a_(a),
        b_(b),
        sigma_r_(sigma_r),
        sigma_t_(sigma_t) {}

  int NumObservations() const override { return static_cast<int>(a_.size()); }
  int ResidualSize(int) const override { return 6; }
  void AddResidualBlock(int i,
                        ceres::LossFunction* loss,
                        ceres::Problem* problem) override {
    problem->AddResidualBlock(
        StationResidual::Create(setup_, a_[i], b_[i], sigma_r_, sigma_t_),
        loss,
        x(),
        y());
  }
  double WhitenedNorm(int i) const override {
    Eigen::Vector3d r, t;
    StationResidualAt(setup_, X(), Y(), a_[i], b_[i], &r, &t);
    return std::sqrt((r / sigma_r_).squaredNorm() +
                     (t / sigma_t_).squaredNorm());
  }
  // Robust: each kind's chi-3 median sigma. Inliers: each kind's RMS per
  // component; each kind has 3 m components and shares the 12 unknowns with
  // the other (3 m - 6 degrees of freedom).
  void EstimateSigmas(const std::vector<bool>& use,
                      SigmaSource source) override {
    std::vector<double> r, t;
    double sr = 0.0, st = 0.0;
    for (size_t i = 0; i < a_.size(); ++i) {
      if (!use[i]) continue;
      Eigen::Vector3d rot, trans;
      StationResidualAt(setup_, X(), Y(), a_[i], b_[i], &rot, &trans);
      r.push_back(rot.norm());
      t.push_back(trans.norm());
      sr += rot.squaredNorm();
      st += trans.squaredNorm();
    }
    if (source == SigmaSource::kRobust) {
      sigma_r_ = std::max(kMinSigmaRad, RobustSigma3d(std::move(r)));
      sigma_t_ = std::max(kMinSigmaM, RobustSigma3d(std::move(t)));
    } else {
      const double dof = std::max(1.0, 3.0 * r.size() - 6.0);
      sigma_r_ = std::max(kMinSigmaRad, std::sqrt(sr / dof));
      sigma_t_ = std::max(kMinSigmaM, std::sqrt(st / dof));
    }
  }
  int SigmaPassesPerRefit() const override { return 2; }
  // Estimated sigmas: the covariance under the 6 x 6 noise model of the
  // residuals (StationNoiseCovariance); given sigmas: (J^T J)^-1 under the
  // noise the caller stated.
  CovarianceResult Covariance(ceres::Problem* problem,
                              double scale,
                              const std::vector<bool>& use) override {
    (void)use;
    if (!full_noise_covariance_)
      return ComputeTangentCovariance(problem, CovarianceBlocks(), scale);
    return StationNoiseCovariance(problem, CovarianceBlocks());
  }
  void set_full_noise_covariance(bool full) { full_noise_covariance_ = full; }
  bool Veto(std::vector<bool>* inliers, std::string* message) override {
    const int kept =
        static_cast<int>(std::count(inliers->begin(), inliers->end(), true));
    if (kept >= 3) return true;
    *message = "fewer than 3 stations are left after removing " +
               std::to_string(static_cast<int>(inliers->size()) - kept) +
               " outliers";
    return false;
  }
  std::string StageName(StageKind kind,
                        LossType loss,
                        int index,
                        double) const override {
    return kind == StageKind::kRobust
               ? "robust " + LossTypeName(loss) + " " + std::to_string(index)
               : "least squares on the inliers";
  }

  double sigma_r() const { return sigma_r_; }
  double sigma_t() const { return sigma_t_; }

 private:
  const HandEyeSetup setup_;
  const std::vector<Rigid3>& a_;
  const std::vector<Rigid3>& b_;
  double sigma_r_;
  double sigma_t_;
  bool full_noise_covariance_ = false;
};

SolveOptions SmallSolve(const SolveOptions& options) {
  SolveOptions solve = options;
  solve.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 12 unknowns
  return solve;
}

void SetCovariance(const CovarianceResult& cov, Estimate* estimate) {
  if (cov.ok) {
    estimate->covariance = TwoPoseCovariance(cov.tangent);
  } else {
    estimate->covariance_message = cov.message;
  }
}

// Least-squares covariance of a closed form at its own values, weighted by the
// robust sigmas of its own residuals, under the 6 x 6 noise of those residuals
// (StationNoiseCovariance).
void FillSeedCovariance(HandEyeSetup setup,
                        const std::vector<Rigid3>& a,
                        const std::vector<Rigid3>& b,
                        Estimate* estimate) {
  StationProblem sp(setup, estimate->x, estimate->y, a, b, 1.0, 1.0);
  const std::vector<bool> all(a.size(), true);
  sp.EstimateSigmas(all, SigmaSource::kRobust);
  ceres::Problem problem;
  const int m = BuildLeastSquares(&sp, all, &problem);
  const std::optional<double> variance =
      ResidualVariance(LossFreeCost(&problem), m, sp.NumFreeParameters());
  if (!variance) {
    estimate->covariance_message =
        "no residual degrees of freedom (need 3 stations or more)";
    return;
  }
  // As the refinement's (StationProblem::Covariance with estimated sigmas).
  SetCovariance(StationNoiseCovariance(&problem, sp.CovarianceBlocks()),
                estimate);
}

std::vector<Rigid3> Inverted(const std::vector<Rigid3>& poses) {
  std::vector<Rigid3> out(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) out[i] = poses[i].Inverse();
  return out;
}

std::vector<Rigid3> StationCs(HandEyeSetup setup,
                              const std::vector<Rigid3>& b) {
  std::vector<Rigid3> c(b.size());
  for (size_t i = 0; i < b.size(); ++i) c[i] = StationC(setup, b[i]);
  return c;
}

// One closed form; errors filled, covariance at the seed.
Estimate RunSeed(const std::string& name,
                 HandEyeSetup setup,
                 const std::vector<Rigid3>& a,
                 const std::vector<Rigid3>& b,
                 const std::vector<MotionPair>& pairs) {
  const auto start = std::chrono::steady_clock::now();
  Estimate e;
  e.name = name;
  const std::vector<Rigid3> c = StationCs(setup, b);
  std::string why;
  if (name == "shah") {
    const auto xy = SolveAxybShah(a, c, &why);
    if (xy) {
      e.ok = true;
      e.x = xy->first;
      e.y = xy->second;
    }
  } else {
    const AxxbMethod method = name == "park"   ? AxxbMethod::kParkMartin
                              : name == "tsai" ? AxxbMethod::kTsaiLenz
                                               : AxxbMethod::kDaniilidis;
    const auto x = SolveAxxb(method, pairs, &why);
    if (x) {
      e.ok = true;
      e.x = *x;
      e.y = SolveYGivenX(a, c, *x);
    }
  }
  e.seconds = Seconds(start);
  if (!e.ok) {
    e.message = why;
    return e;
  }
  FillStationErrors(setup, a, b, &e);
  return e;
}

MotionDiversity CheckDiversity(const std::vector<MotionPair>& pairs,
                               int num_skipped) {
  MotionDiversity d;
  d.num_pairs = static_cast<int>(pairs.size());
  d.num_pairs_skipped = num_skipped;
  std::vector<double> angles;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const MotionPair& p : pairs) {
    const Eigen::Vector3d w = p.a.RotationVector();
    const double angle = w.norm();
    angles.push_back(angle * kDegPerRad);
    if (angle > 0) scatter += (w / angle) * (w / angle).transpose();
  }
  if (!angles.empty()) {
    d.max_pair_rotation_deg = *std::max_element(angles.begin(), angles.end());
    d.median_pair_rotation_deg = Median(angles);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
    d.axis_spread = ev(2) > 0 ? ev(0) / ev(2) : 0.0;
    d.dominant_axis = eig.eigenvectors().col(2);
  }
  std::ostringstream warning;
  if (pairs.empty()) {
    d.ok = false;
    warning << "no two stations differ in rotation by the "
               "minimum: rotate the gripper between stations (by 30 deg or "
               "more, about different axes)";
  } else {
    if (d.axis_spread < kMinAxisSpread) {
      d.ok = false;
      const Eigen::Vector3d& ax = d.dominant_axis;
      warning.precision(2);
      warning << std::fixed
              << "the robot's rotations between stations are nearly all "
                 "about one axis (gripper frame ("
              << ax.x() << ", " << ax.y() << ", " << ax.z() << "); axis spread "
              << std::setprecision(3) << d.axis_spread
              << "): the translation along it is poorly determined; add "
                 "stations rotated about the two other axes";
    }
    if (d.max_pair_rotation_deg < kMinMaxPairRotationDeg) {
      if (!d.ok) warning << "; ";
      d.ok = false;
      warning.precision(1);
      warning << std::fixed << "the largest rotation between two stations is "
              << d.max_pair_rotation_deg
              << " deg: add stations rotated by 30 deg or more";
    }
  }
  d.warning = warning.str();
  return d;
}

DirectionCheck CheckDirection(HandEyeSetup setup,
                              const std::vector<Rigid3>& a,
                              const std::vector<Rigid3>& b,
                              const MotionPairOptions& pair_options,
                              double given_rms_rotation_deg) {
  DirectionCheck d;
  d.given_rms_rotation_deg = given_rms_rotation_deg;
  d.best_rms_rotation_deg = given_rms_rotation_deg;
  // A X = Y C with A inverted is the same equation as with C inverted or with
  // the other setup (X and Y swapped), and with both inverted the same as the
  // original (X and Y swapped): one variant tells them all apart from the
  // given inputs (docs/handeye.md). Both inverted is caught after the
  // refinement, by the sizes of X and Y (CheckSwapped).
  const std::vector<Rigid3> va = Inverted(a);
  int skipped = 0;
  const std::vector<MotionPair> pairs =
      SelectMotionPairs(va, StationCs(setup, b), pair_options, &skipped);
  const Estimate e = RunSeed("park", setup, va, b, pairs);
  if (e.ok && e.rms_rotation_deg * kDirectionRatio < given_rms_rotation_deg) {
    d.suspicious = true;
    d.invert_robot = true;
    d.best_rms_rotation_deg = e.rms_rotation_deg;
    const std::string other =
        setup == HandEyeSetup::kEyeInHand ? "eye_to_hand" : "eye_in_hand";
    std::ostringstream advice;
    advice.precision(3);
    advice << "the poses fit far better with one input inverted (RMS rotation "
              "residual "
           << d.best_rms_rotation_deg << " deg instead of "
           << d.given_rms_rotation_deg
           << " deg): either the robot poses are gripper_from_base (invert "
              "them, or pass --invert_robot), or the camera poses are "
              "target_from_camera (--invert_camera), or the camera is "
              "mounted the other way (--setup="
           << other << ")";
    d.advice = advice.str();
  }
  return d;
}

// Both inputs inverted fit as well as the right ones, with X and Y swapped;
// X (the camera or target on the gripper) is then the long transform. Flags
// it when |t_X| exceeds both |t_Y| and kMaxPlausibleXm.
void CheckSwapped(HandEyeSetup setup,
                  const Rigid3& x,
                  const Rigid3& y,
                  DirectionCheck* d) {
  const double tx = x.translation.norm(), ty = y.translation.norm();
  if (d->suspicious || !(tx > kMaxPlausibleXm && tx > ty)) return;
  const auto names =
      setup == HandEyeSetup::kEyeInHand
          ? std::make_pair("gripper_from_camera", "base_from_target")
          : std::make_pair("gripper_from_target", "base_from_camera");
  std::ostringstream advice;
  advice.precision(3);
  advice << names.first << " is " << tx << " m long, longer than "
         << names.second << " (" << ty
         << " m): the data fit exactly as well with both inputs inverted and "
            "the two swapped, so the robot poses may be gripper_from_base "
            "and the camera poses target_from_camera; if so, pass "
            "--invert_robot --invert_camera";
  d->suspicious = true;
  d->invert_robot = d->invert_camera = true;
  d->advice = advice.str();
}

// Indices in an order that depends only on the data (robot translation, then
// rotation), so that the folds do not change when the stations are shuffled.
std::vector<int> CanonicalOrder(const std::vector<Rigid3>& a) {
  std::vector<int> order(a.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int i) {
    const Rigid3& p = a[i];
    return std::array<double, 7>{p.translation.x(),
                                 p.translation.y(),
                                 p.translation.z(),
                                 p.rotation.x(),
                                 p.rotation.y(),
                                 p.rotation.z(),
                                 p.rotation.w()};
  };
  std::sort(order.begin(), order.end(), [&](int i, int j) {
    return key(i) < key(j);
  });
  return order;
}

}  // namespace

bool Options::Check(std::string* error) const {
  auto fail = [&](const std::string& message) {
    *error = message;
    return false;
  };
  const std::vector<std::string> names = SeedNames(mode);
  if (seed != "auto" &&
      std::find(names.begin(), names.end(), seed) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : "|") + n;
    return fail("seed '" + seed + "' is not auto|" + list + " for this mode");
  }
  if (!(pairs.min_rotation_deg >= 0.0 && pairs.min_rotation_deg < 90.0))
    return fail("min_rotation_deg must be in [0, 90)");
  if (!(loss_scale >= 0.0) || !std::isfinite(loss_scale))
    return fail("loss_scale must be >= 0");
  if (!(sigma_rotation_deg >= 0.0) || !std::isfinite(sigma_rotation_deg))
    return fail("sigma_rotation_deg must be >= 0");
  if (!(sigma_translation_m >= 0.0) || !std::isfinite(sigma_translation_m))
    return fail("sigma_translation_m must be >= 0");
  if ((sigma_rotation_deg > 0.0) != (sigma_translation_m > 0.0))
    return fail("give both sigmas (rotation and translation) or neither");
  if (!(outlier_sigma > 0.0) || !std::isfinite(outlier_sigma))
    return fail("outlier_sigma must be > 0");
  if (folds < 0 || folds == 1) return fail("folds must be 0 or >= 2");
  return solve.Check(error);
}

std::vector<std::string> SeedNames(Mode mode) {
  if (mode == Mode::kAxyb) return {"shah"};
  return {"park", "tsai", "daniilidis"};
}

void FillStationErrors(HandEyeSetup setup,
                       const std::vector<Rigid3>& a,
                       const std::vector<Rigid3>& b,
                       Estimate* estimate) {
  std::vector<Eigen::Vector3d> rot, trans;
  StationResiduals(setup, estimate->x, estimate->y, a, b, &rot, &trans);
  estimate->errors.resize(a.size());
  std::vector<double> r(a.size()), t(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    r[i] = rot[i].norm() * kDegPerRad;
    t[i] = trans[i].norm() * 1e3;
    estimate->errors[i] = {r[i], t[i]};
  }
  estimate->rms_rotation_deg = Rms(r);
  estimate->rms_translation_mm = Rms(t);
}

std::vector<Rigid3> PredictCameraFromTarget(
    HandEyeSetup setup,
    const Rigid3& x,
    const Rigid3& y,
    const std::vector<Rigid3>& base_from_gripper) {
  std::vector<Rigid3> out(base_from_gripper.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const Rigid3& a = base_from_gripper[i];
    out[i] = setup == HandEyeSetup::kEyeInHand ? x.Inverse() * a.Inverse() * y
                                               : y.Inverse() * a * x;
  }
  return out;
}

Result Seed(const std::vector<Rigid3>& a,
            const std::vector<Rigid3>& b,
            const Options& options) {
  CHECK_EQ(a.size(), b.size());
  Result result;
  result.setup = options.setup;
  result.mode = options.mode;
  std::string why;
  if (!options.Check(&why)) {
    result.message = "invalid options: " + why;
    return result;
  }
  const int n = static_cast<int>(a.size());
  if (n < 3) {
    result.message = "need at least 3 stations, got " + std::to_string(n);
    return result;
  }
  const HandEyeSetup setup = options.setup;

  // 1. Closed forms.
  int num_skipped = 0;
  const std::vector<MotionPair> pairs =
      SelectMotionPairs(a, StationCs(setup, b), options.pairs, &num_skipped);
  result.diversity = CheckDiversity(pairs, num_skipped);
  for (const std::string& name : SeedNames(options.mode))
    result.seeds.push_back(RunSeed(name, setup, a, b, pairs));
  // Kept seed: the forced one, or the lowest sum of median residuals relative
  // to the best median of each kind (rotation, translation).
  double best_r = std::numeric_limits<double>::infinity();
  double best_t = best_r;
  for (Estimate& e : result.seeds) {
    if (!e.ok) continue;
    std::vector<double> r, t;
    for (const StationError& s : e.errors) {
      r.push_back(s.rotation_deg);
      t.push_back(s.translation_mm);
    }
    e.robust_cost = Median(r);  // temporarily the rotation median
    best_r = std::min(best_r, Median(r));
    best_t = std::min(best_t, Median(t));
  }
  double kept_cost = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < result.seeds.size(); ++k) {
    Estimate& e = result.seeds[k];
    if (!e.ok) continue;
    std::vector<double> t;
    for (const StationError& s : e.errors) t.push_back(s.translation_mm);
    e.robust_cost = e.robust_cost / std::max(best_r, 1e-300) +
                    Median(t) / std::max(best_t, 1e-300);
    const bool forced = options.seed == e.name;
    if (forced || (options.seed == "auto" && e.robust_cost < kept_cost)) {
      kept_cost = forced ? -1.0 : e.robust_cost;
      result.kept_seed = static_cast<int>(k);
    }
  }
  if (result.kept_seed < 0) {
    std::string reasons;
    for (const Estimate& e : result.seeds)
      reasons += (reasons.empty() ? "" : "; ") + e.name + ": " + e.message;
    result.message = "no closed form could be computed (" + reasons + ")";
    if (!result.diversity.warning.empty())
      result.message += "; " + result.diversity.warning;
    return result;
  }
  const Estimate& kept = result.seeds[result.kept_seed];
  if (options.check_direction)
    result.direction =
        CheckDirection(setup, a, b, options.pairs, kept.rms_rotation_deg);

  // Covariance of every closed form: least squares at the seed with the
  // sigmas of its own residuals.
  for (Estimate& e : result.seeds) {
    if (e.ok) FillSeedCovariance(setup, a, b, &e);
  }
  result.ok = true;
  return result;
}

Result Refine(const std::vector<Rigid3>& a,
              const std::vector<Rigid3>& b,
              const Result& seeded,
              const Options& options) {
  CHECK_EQ(a.size(), b.size());
  CHECK(seeded.ok && seeded.kept_seed >= 0 &&
        seeded.kept_seed < static_cast<int>(seeded.seeds.size()));
  Result result = seeded;
  result.ok = false;
  const HandEyeSetup setup = options.setup;
  const int n = static_cast<int>(a.size());
  const Estimate& kept = result.seeds[result.kept_seed];

  // 2. Robust stages, outliers, least squares on the inliers with the sigmas
  // (when estimated) the RMS of the inliers' residual components, re-flagged
  // until the flags no longer change, covariance scaled by the residual
  // variance (core/optim/staged_solve.h).
  const auto refine_start = std::chrono::steady_clock::now();
  result.sigma_estimated = !(options.sigma_rotation_deg > 0.0);
  StationProblem sp(
      setup,
      kept.x,
      kept.y,
      a,
      b,
      result.sigma_estimated ? 1.0 : options.sigma_rotation_deg / kDegPerRad,
      result.sigma_estimated ? 1.0 : options.sigma_translation_m);
  // Estimated sigmas are one scalar per kind, which the stations' noise need
  // not be: the final covariance then uses the 6 x 6 noise of the residuals.
  sp.set_full_noise_covariance(result.sigma_estimated);
  StagedSolveOptions staged;
  staged.loss = options.loss;
  staged.loss_scale = options.loss_scale;  // in sigmas already
  staged.outlier_sigma = options.outlier_sigma;
  staged.sigmas_known = !result.sigma_estimated;
  staged.solve = SmallSolve(options.solve);
  const StagedSolveResult solved = SolveStaged(staged, &sp);
  result.solver_runs = solved.runs;
  result.summary = solved.summary;
  result.loss = options.loss;
  result.loss_scale = options.loss == LossType::kNone
                          ? kAutoLossScaleSigmas
                          : solved.loss_scale_sigmas;
  if (!solved.ok) {
    result.message = solved.message;
    return result;
  }
  result.outlier_threshold = solved.threshold_sigmas;
  result.whitened_norms = solved.whitened_norms;
  result.weights = solved.weights;
  result.is_outlier = solved.is_outlier;
  result.num_outliers = solved.num_outliers;
  result.refined.name = "refined";
  result.refined.ok = true;
  result.refined.x = sp.X();
  result.refined.y = sp.Y();
  SetCovariance(solved.covariance, &result.refined);
  result.sigma_rotation_deg = sp.sigma_r() * kDegPerRad;
  result.sigma_translation_m = sp.sigma_t();
  FillStationErrors(setup, a, b, &result.refined);
  result.refined.seconds = Seconds(refine_start);
  if (options.check_direction)
    CheckSwapped(setup, result.refined.x, result.refined.y, &result.direction);
  std::vector<bool> inliers(n);
  for (int i = 0; i < n; ++i) inliers[i] = !result.is_outlier[i];

  // 3. k-fold held-out prediction of the camera poses.
  result.folds = std::min(options.folds, n - result.num_outliers);
  result.holdout_errors.assign(n,
                               {std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::quiet_NaN()});
  if (result.folds >= 2) {
    const std::vector<int> order = CanonicalOrder(a);
    std::vector<int> fold_of(n);
    for (int k = 0; k < n; ++k) fold_of[order[k]] = k % result.folds;
    std::vector<double> hr, ht;
    for (int f = 0; f < result.folds; ++f) {
      std::vector<bool> train(n);
      int num_train = 0;
      for (int i = 0; i < n; ++i) {
        train[i] = inliers[i] && fold_of[i] != f;
        num_train += train[i];
      }
      if (num_train < 3) continue;
      StationProblem fold(setup,
                          result.refined.x,
                          result.refined.y,
                          a,
                          b,
                          sp.sigma_r(),
                          sp.sigma_t());
      ceres::Problem problem;
      BuildLeastSquares(&fold, train, &problem);
      ceres::Solver::Summary summary;
      if (!Solve(staged.solve, &problem, &summary)) continue;
      std::vector<Eigen::Vector3d> rot, trans;
      StationResiduals(setup, fold.X(), fold.Y(), a, b, &rot, &trans);
      for (int i = 0; i < n; ++i) {
        if (fold_of[i] != f) continue;
        result.holdout_errors[i] = {rot[i].norm() * kDegPerRad,
                                    trans[i].norm() * 1e3};
        if (inliers[i]) {
          hr.push_back(result.holdout_errors[i].rotation_deg);
          ht.push_back(result.holdout_errors[i].translation_mm);
        }
      }
    }
    result.holdout_rms_rotation_deg = Rms(hr);
    result.holdout_rms_translation_mm = Rms(ht);
  }
  result.ok = true;
  return result;
}

Result Calibrate(const std::vector<Rigid3>& a,
                 const std::vector<Rigid3>& b,
                 const Options& options) {
  const Result seeded = Seed(a, b, options);
  if (!seeded.ok) return seeded;
  return Refine(a, b, seeded, options);
}

}  // namespace calib::handeye
