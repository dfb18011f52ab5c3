#include "problems/registration/registration_report.h"

#include "core/optim/covariance.h"
#include "core/optim/solve.h"
#include "core/report/number_format.h"
#include "core/report/pose_metrics.h"
#include "core/report/units.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace calib::registration {
namespace {

// A closed form further than this many refined sigmas from the refined result
// is worth a warning: outliers are pulling it.
constexpr double kClosedFormWarnSigmas = 3.0;
// Above this fraction of flagged pairs, the data (not a few pairs) is suspect.
constexpr double kManyOutliersFraction = 0.25;
// Below this many pairs the noise estimate has few degrees of freedom.
constexpr int kFewPairs = 6;
// A given sigma off the data's robust estimate by more than this factor (either
// way) is worth a warning.
constexpr double kSigmaMismatch = 0.5;
// Loss scales, in point sigmas, outside which the robust loss either discounts
// good pairs or does not act on bad ones.
constexpr double kMinLossScaleSigmas = 2.0;
constexpr double kMaxLossScaleSigmas = 30.0;

std::string Where(const PointPairs& pairs, int i) {
  const std::string file = pairs.path.empty() ? "pair" : pairs.path;
  const int line = i < static_cast<int>(pairs.line_numbers.size())
                       ? pairs.line_numbers[i]
                       : 0;
  return line > 0 ? file + ":" + std::to_string(line)
                  : file + " #" + std::to_string(i + 1);
}

}  // namespace

PresentedTransform PresentEstimate(const Rigid3& target_from_source,
                                   double scale,
                                   const Eigen::MatrixXd& covariance,
                                   const ReportOptions& options) {
  PresentedTransform p;
  const std::string forward =
      options.target_frame + "_from_" + options.source_frame;
  const std::string backward =
      options.source_frame + "_from_" + options.target_frame;
  const Rigid3& t_from_s = target_from_source;
  const double s = scale;
  Eigen::Matrix4d forward_matrix = t_from_s.ToMatrix4();
  forward_matrix.topLeftCorner<3, 3>() *= s;
  p.record.scale = options.invert ? 1.0 / s : s;
  if (!options.invert) {
    p.name = forward;
    p.direction = "p_in_" + options.target_frame + " = " + forward +
                  " * p_in_" + options.source_frame;
    p.matrix = forward_matrix;
    p.record.transform = t_from_s;
  } else {
    p.name = backward;
    p.direction = "p_in_" + options.source_frame + " = " + backward +
                  " * p_in_" + options.target_frame;
    p.matrix = forward_matrix.inverse();
    // The inverse similarity: (s R)^-1 = R^T / s, translation -R^T t / s.
    const Rigid3 inverse = t_from_s.Inverse();
    p.record.transform = Rigid3(inverse.rotation, inverse.translation / s);
  }
  p.record.name = p.name;
  p.record.description = p.direction;
  if (covariance.rows() >= 6) {
    const Eigen::Matrix<double, 6, 6> pose_cov =
        covariance.topLeftCorner<6, 6>();
    if (!options.invert) {
      p.record.covariance = pose_cov;
      if (covariance.rows() == 7) p.record.scale_variance = covariance(6, 6);
    } else if (covariance.rows() == 6) {
      p.record.covariance = InversePoseCovariance(t_from_s, pose_cov);
    }
    // With a scale and --invert, the inverse's covariance would need the
    // scale's cross terms: it is left out rather than reported wrongly.
  }
  return p;
}

void AddTransformSection(const PresentedTransform& closed,
                         const PresentedTransform& refined,
                         const ReportOptions& options,
                         Report* report_out) {
  Report& report = *report_out;
  report.matrices.push_back(
      {refined.name + " (refined)", refined.direction, refined.matrix});
  report.matrices.push_back(
      {closed.name + " (closed form)", closed.direction, closed.matrix});
  if (refined.record.covariance) {
    // In the user's units: degrees and millimetres.
    Eigen::Matrix<double, 6, 6> units = Eigen::Matrix<double, 6, 6>::Identity();
    units.topLeftCorner<3, 3>() *= kRadToDeg;
    units.bottomRightCorner<3, 3>() *= kMToMm;
    report.matrices.push_back(
        {"covariance of " + refined.name + " (refined)",
         "6x6 over [small rotation about the " +
             (options.invert ? options.source_frame : options.target_frame) +
             " axes x, y, z (deg), translation x, y, z (mm)]",
         units * *refined.record.covariance * units});
  }

  // Values side by side.
  std::optional<Rigid3> truth;
  if (options.truth)
    truth = options.invert ? options.truth->Inverse() : *options.truth;
  const auto add_values = [&](const PresentedTransform& p, bool is_refined) {
    const Eigen::Vector3d rotvec =
        p.record.transform.RotationVector() * kRadToDeg;
    const Eigen::Vector3d t = p.record.transform.translation * kMToMm;
    std::optional<Eigen::Vector3d> rot_sigma, t_sigma;
    if (p.record.covariance) {
      rot_sigma =
          RotationVectorSigma(p.record.transform,
                              p.record.covariance->topLeftCorner<3, 3>()) *
          kRadToDeg;
      t_sigma = p.record.covariance->bottomRightCorner<3, 3>()
                    .diagonal()
                    .cwiseSqrt() *
                kMToMm;
    }
    const char* axes[] = {"x", "y", "z"};
    for (int k = 0; k < 6; ++k) {
      if (static_cast<int>(report.values.size()) <= k) {
        ReportValue v;
        v.group = k < 3 ? "rotation vector" : "translation";
        v.name = std::string(k < 3 ? "r" : "t") + axes[k % 3];
        v.unit = k < 3 ? "deg" : "mm";
        if (truth) {
          v.truth = k < 3 ? (truth->RotationVector() * kRadToDeg)(k)
                          : (truth->translation * kMToMm)(k - 3);
        }
        report.values.push_back(v);
      }
      ReportValue& v = report.values[k];
      const double value = k < 3 ? rotvec(k) : t(k - 3);
      std::optional<double> sigma;
      if (k < 3 && rot_sigma) sigma = (*rot_sigma)(k);
      if (k >= 3 && t_sigma) sigma = (*t_sigma)(k - 3);
      (is_refined ? v.refined : v.closed_form) = value;
      (is_refined ? v.refined_sigma : v.closed_form_sigma) = sigma;
    }
  };
  add_values(closed, false);
  add_values(refined, true);
}

void AddTransformMetrics(const PresentedTransform& closed,
                         const PresentedTransform& refined,
                         const ReportOptions& options,
                         Report* report_out) {
  Report& report = *report_out;
  std::optional<Rigid3> truth;
  if (options.truth)
    truth = options.invert ? options.truth->Inverse() : *options.truth;
  if (refined.record.covariance) {
    const std::string frame =
        options.invert ? options.source_frame : options.target_frame;
    const Eigen::Vector3d sr = refined.record.covariance->topLeftCorner<3, 3>()
                                   .diagonal()
                                   .cwiseSqrt() *
                               kRadToDeg;
    const char* axes[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      AddMetric(
          &report,
          std::string("rotation_sigma_about_") + frame + "_" + axes[k] + "_deg",
          sr(k),
          "deg",
          std::string("1-sigma of a small rotation about the ") + frame + " " +
              axes[k] + " axis");
    }
  }
  if (truth) {
    for (const auto* p : {&closed, &refined}) {
      const std::string prefix = p == &closed ? "closed_form" : "refined";
      AddPoseErrorMetrics(&report, prefix, p->record.transform, *truth);
    }
  }
}

double ClosedFormSigmasFromRefined(const PresentedTransform& closed,
                                   const PresentedTransform& refined) {
  if (!refined.record.covariance) return 0.0;
  Eigen::Matrix<double, 6, 1> difference;
  difference.head<3>() = RotationVectorFromQuaternion(
      closed.record.transform.rotation *
      refined.record.transform.rotation.conjugate());
  difference.tail<3>() = closed.record.transform.translation -
                         refined.record.transform.translation;
  const Eigen::Matrix<double, 6, 1> sigma =
      refined.record.covariance->diagonal().cwiseSqrt();
  return difference.cwiseQuotient(sigma.cwiseMax(1e-300)).cwiseAbs().maxCoeff();
}

PresentedTransform PresentRefined(const Result& result,
                                  const ReportOptions& options) {
  return PresentEstimate(result.refined.target_from_source,
                         result.refined.scale,
                         result.refined.covariance,
                         options);
}

PresentedTransform PresentClosedForm(const Result& result,
                                     const ReportOptions& options) {
  return PresentEstimate(result.closed_form.target_from_source,
                         result.closed_form.scale,
                         result.closed_form.covariance,
                         options);
}

namespace {

// The per-pair table. The leave-one-out column only when some pair has one:
// with 3 pairs, the 2 left when one is out cannot fix a transform, and a
// column of "nan" would read as a failure.
ReportTable PairsTable(const PointPairs& pairs, const Result& result) {
  const int n = pairs.size();
  const bool any_loo = std::any_of(result.loo_errors_m.begin(),
                                   result.loo_errors_m.end(),
                                   [](double e) { return std::isfinite(e); });
  const bool some_loo_nan =
      any_loo && std::any_of(result.loo_errors_m.begin(),
                             result.loo_errors_m.end(),
                             [](double e) { return !std::isfinite(e); });
  ReportTable table;
  table.name = "pairs";
  if (any_loo) {
    table.caption =
        "per pair: 3-D distance under the refined and the closed-form "
        "result, leave-one-out prediction error, robust weight";
    if (some_loo_nan) {
      table.caption +=
          " (leave-one-out nan: the other pairs cannot fix a transform)";
    }
  } else {
    table.caption =
        "per pair: 3-D distance under the refined and the closed-form "
        "result, robust weight (no leave-one-out error: " +
        std::string(n <= 3 ? "with " + std::to_string(n) +
                                 " pairs, the others cannot fix a transform "
                                 "when one is left out"
                           : "not computed") +
        ")";
  }
  table.label_column = "line";
  table.columns = {"error_mm", "closed_form_error_mm"};
  if (any_loo) table.columns.push_back("leave_one_out_error_mm");
  table.columns.push_back("weight");
  for (int i = 0; i < n; ++i) {
    const int line = i < static_cast<int>(pairs.line_numbers.size())
                         ? pairs.line_numbers[i]
                         : 0;
    table.labels.push_back(line > 0 ? std::to_string(line)
                                    : "#" + std::to_string(i + 1));
    std::vector<double> row = {result.refined.errors_m[i] * kMToMm,
                               result.closed_form.errors_m[i] * kMToMm};
    if (any_loo) row.push_back(result.loo_errors_m[i] * kMToMm);
    row.push_back(result.weights[i]);
    table.values.push_back(row);
    table.flagged.push_back(result.is_outlier[i]);
  }
  return table;
}

}  // namespace

Report MakeReport(const PointPairs& pairs,
                  const Result& result,
                  const ReportOptions& options) {
  Report report =
      StartReport(options.title, options.command_line, options.inputs);
  const PresentedTransform refined = PresentRefined(result, options);
  const PresentedTransform closed = PresentClosedForm(result, options);
  const int n = pairs.size();

  report.notes.push_back(
      refined.name + " maps " +
      (options.invert ? options.target_frame : options.source_frame) +
      " coordinates to " +
      (options.invert ? options.source_frame : options.target_frame) +
      " coordinates: " + refined.direction + ".");
  report.notes.push_back(
      "closed form: Arun/Umeyama SVD, least squares over all " +
      std::to_string(n) +
      " pairs. refined: Ceres, one 3-D residual per pair with the " +
      LossTypeName(result.loss) + " loss" +
      (result.loss == LossType::kNone
           ? std::string(".")
           : " (scale " + FormatFixed(result.loss_scale_m * kMToMm, 3) +
                 " mm)."));
  report.notes.push_back(
      std::to_string(result.num_outliers) + " of " + std::to_string(n) +
      " pairs flagged as outliers; point sigma " +
      FormatFixed(result.sigma_m * kMToMm, 3) + " mm (" +
      (result.sigma_estimated ? "estimated from the inliers" : "given") + ").");

  AddTransformSection(closed, refined, options, &report);
  if (result.refined.covariance.rows() == 7 ||
      std::abs(result.refined.scale - 1.0) > 0.0) {
    ReportValue v;
    v.group = "scale";
    v.name = "s";
    v.closed_form = closed.record.scale;
    v.refined = refined.record.scale;
    if (refined.record.scale_variance)
      v.refined_sigma = std::sqrt(*refined.record.scale_variance);
    report.values.push_back(v);
  }

  // Metrics.
  AddMetric(&report, "num_pairs", n, "", "point pairs read");
  AddMetric(&report,
            "num_outliers",
            result.num_outliers,
            "",
            "pairs flagged as outliers");
  AddMetric(&report,
            "point_sigma_mm",
            result.sigma_m * kMToMm,
            "mm",
            "1-sigma per coordinate of a pair's residual (inliers)");
  AddMetric(&report,
            "closed_form_rms_error_mm",
            result.closed_form.rms_error_m * kMToMm,
            "mm",
            "RMS 3-D distance of all pairs under the closed form");
  AddMetric(&report,
            "refined_rms_error_mm",
            result.refined.rms_error_m * kMToMm,
            "mm",
            "RMS 3-D distance of all pairs under the refined result");
  AddMetric(&report,
            "inlier_rms_error_mm",
            result.inlier_rms_error_m * kMToMm,
            "mm",
            "RMS 3-D distance of the inliers under the refined result");
  if (result.loo_rms_error_m > 0.0) {
    AddMetric(&report,
              "leave_one_out_rms_error_mm",
              result.loo_rms_error_m * kMToMm,
              "mm",
              "RMS error predicting each inlier from a fit without it: the "
              "accuracy to expect on a new point");
  }
  AddMetric(&report,
            "loss_scale_mm",
            result.loss_scale_m * kMToMm,
            "mm",
            "where the robust loss stops being quadratic");
  AddTransformMetrics(closed, refined, options, &report);

  report.tables.push_back(PairsTable(pairs, result));

  for (int i = 0; i < n; ++i) {
    if (!result.is_outlier[i]) continue;
    ReportOutlier outlier;
    outlier.where = Where(pairs, i);
    outlier.table = "pairs";  // PairsTable: one row per pair, in order
    outlier.row = static_cast<size_t>(i);
    outlier.value = result.refined.errors_m[i] * kMToMm;
    outlier.unit = "mm";
    outlier.reason = "error " + FormatFixed(outlier.value, 2) +
                     " mm > threshold " +
                     FormatFixed(result.outlier_threshold_m * kMToMm, 2) +
                     " mm; robust weight " + FormatFixed(result.weights[i], 4);
    report.outliers.push_back(outlier);
  }

  // Warnings.
  if (!result.refined.covariance_message.empty()) {
    report.warnings.push_back("no covariance for the refined result: " +
                              result.refined.covariance_message);
  }
  if (n > 0 && result.num_outliers > kManyOutliersFraction * n) {
    report.warnings.push_back(
        std::to_string(result.num_outliers) + " of " + std::to_string(n) +
        " pairs are outliers: check the input (units, column order --columns, "
        "pairs that do not correspond)");
  }
  if (n < kFewPairs) {
    report.warnings.push_back(
        "only " + std::to_string(n) +
        " pairs: the noise estimate, and so the uncertainty, is rough");
  }
  const double worst = ClosedFormSigmasFromRefined(closed, refined);
  if (worst > kClosedFormWarnSigmas && result.num_outliers > 0) {
    report.warnings.push_back(
        "the closed form is " + FormatFixed(worst, 1) +
        " sigma from the refined result: the outliers pull the least-squares "
        "solution; use the refined one");
  }

  if (result.summary.termination_type != ceres::CONVERGENCE) {
    report.warnings.push_back(
        std::string("the refinement did not converge (") +
        ceres::TerminationTypeToString(result.summary.termination_type) +
        "): the result may not be the optimum; raise --max_iterations");
  }
  if (!result.sigma_estimated && result.data_sigma_m > 0.0) {
    const double ratio = result.sigma_m / result.data_sigma_m;
    if (ratio < kSigmaMismatch || ratio > 1.0 / kSigmaMismatch) {
      report.warnings.push_back(
          "the given point sigma (" + FormatFixed(result.sigma_m * kMToMm, 3) +
          " mm) disagrees with the residuals (" +
          FormatFixed(result.data_sigma_m * kMToMm, 3) +
          " mm, robust estimate): the uncertainty and the outlier list assume "
          "the given one; check --sigma_m, or leave it out to estimate it");
    }
  }
  if (result.loss != LossType::kNone && result.data_sigma_m > 0.0) {
    const double in_sigmas = result.loss_scale_m / result.data_sigma_m;
    if (in_sigmas < kMinLossScaleSigmas) {
      report.warnings.push_back(
          "the loss scale (" + FormatFixed(result.loss_scale_m * kMToMm, 3) +
          " mm) is below " + FormatFixed(kMinLossScaleSigmas, 0) +
          " point sigmas: the loss discounts good pairs too, the result is "
          "noisier and its uncertainty conservative; raise --loss_scale or "
          "leave it at 0 (automatic)");
    } else if (in_sigmas > kMaxLossScaleSigmas) {
      report.warnings.push_back(
          "the loss scale (" + FormatFixed(result.loss_scale_m * kMToMm, 3) +
          " mm) is over " + FormatFixed(kMaxLossScaleSigmas, 0) +
          " point sigmas: the robust loss hardly acts on outliers (is "
          "--loss_scale in metres?)");
    }
  }
  if (options.invert && result.refined.covariance.rows() == 7) {
    report.warnings.push_back(
        "--invert with --with_scale: the uncertainty of the inverted "
        "similarity is not computed; run without --invert to get it");
  }

  report.solver_runs.push_back(SolverRunFromSummary(
      "refinement (" + std::to_string(result.num_refinement_stages) +
          " stages)",
      result.summary));
  return report;
}

}  // namespace calib::registration
