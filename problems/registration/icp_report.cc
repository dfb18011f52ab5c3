#include "problems/registration/icp_report.h"

#include "core/optim/solve.h"
#include "core/report/number_format.h"
#include "core/report/parallel_images.h"
#include "core/report/plots.h"
#include "core/report/units.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace calib::registration {
namespace {

// The closed-form ICP and the refinement further apart than this many refined
// sigmas: worth a warning (the robust loss moved the result).
constexpr double kClosedFormWarnSigmas = 3.0;
constexpr int kHistogramBins = 40;

std::string MetricName(IcpMetric metric) {
  return metric == IcpMetric::kPointToPlane ? "point-to-plane"
                                            : "point-to-point";
}

std::vector<Eigen::Vector3d> Moved(const PointCloud& cloud, const Rigid3& t) {
  std::vector<Eigen::Vector3d> moved(cloud.points.size());
  for (size_t i = 0; i < moved.size(); ++i) moved[i] = t * cloud.points[i];
  return moved;
}

}  // namespace

PresentedTransform PresentIcpRefined(const IcpResult& result,
                                     const ReportOptions& options) {
  return PresentEstimate(result.refined.target_from_source,
                         1.0,
                         result.refined.covariance,
                         options);
}

PresentedTransform PresentIcpClosedForm(const IcpResult& result,
                                        const ReportOptions& options) {
  return PresentEstimate(result.closed_form.target_from_source,
                         1.0,
                         result.closed_form.covariance,
                         options);
}

namespace {

// The notes: what the transform maps, how the closed form and the refinement
// were computed, and the clouds' sizes.
void AddIcpNotes(const IcpResult& result,
                 const IcpOptions& icp_options,
                 const ReportOptions& options,
                 const PresentedTransform& refined,
                 Report* report) {
  report->notes.push_back(
      refined.name + " maps " +
      (options.invert ? options.target_frame : options.source_frame) +
      " points onto the " +
      (options.invert ? options.source_frame : options.target_frame) +
      " cloud: " + refined.direction + ".");
  report->notes.push_back(
      "closed form: ICP, " + MetricName(icp_options.metric) + ", " +
      std::to_string(result.iterations.size()) + " iterations, each " +
      (icp_options.step == IcpStep::kClosedForm
           ? std::string(icp_options.metric == IcpMetric::kPointToPoint
                             ? "an Arun/Umeyama SVD"
                             : "a linearised 6x6 solve")
           : std::string("a robust Ceres solve")) +
      ", started from " + result.init_name + "; stopped by " +
      IcpStopName(result.stop) + " (" + result.stop_reason + ").");
  report->notes.push_back(
      "refined: point-to-plane Ceres over the final correspondences with the " +
      LossTypeName(icp_options.loss) +
      " loss, re-matched until they settle. Covariances: Gauss-Newton on the "
      "last correspondence set, scaled by its residual variance.");
  report->notes.push_back(
      "clouds: source " + std::to_string(result.num_source_points) +
      " points, target " + std::to_string(result.num_target_points) +
      (result.voxel_size_m > 0.0
           ? "; down-sampled to " + std::to_string(result.num_source_used) +
                 " and " + std::to_string(result.num_target_used) + " (voxel " +
                 FormatFixed(result.voxel_size_m * kMToMm, 2) + " mm)"
           : std::string()) +
      (result.normals_estimated
           ? "; target normals estimated from " +
                 std::to_string(icp_options.normal_neighbors) + " neighbours"
           : "; target normals from the file") +
      ".");
}

// The metrics of the refined and closed-form results and of the ICP run.
void AddIcpMetrics(const IcpResult& result, Report* report) {
  AddMetric(report,
            "fitness",
            result.refined.fitness,
            "",
            "fraction of the source points matched within the cut-off (after "
            "trimming)");
  AddMetric(report,
            "inlier_rmse_mm",
            result.refined.inlier_rmse_m * kMToMm,
            "mm",
            "RMS 3-D distance of the matched source points to their target "
            "points");
  AddMetric(report,
            "inlier_plane_rmse_mm",
            result.refined.plane_rmse_m * kMToMm,
            "mm",
            "RMS point-to-plane distance of the matched source points");
  AddMetric(report,
            "num_correspondences",
            result.refined.num_correspondences,
            "",
            "correspondences of the refined result");
  AddMetric(report, "closed_form_fitness", result.closed_form.fitness, "", "");
  AddMetric(report,
            "closed_form_inlier_rmse_mm",
            result.closed_form.inlier_rmse_m * kMToMm,
            "mm",
            "");
  AddMetric(
      report,
      "iterations",
      static_cast<double>(result.iterations.size()),
      "",
      std::string("ICP iterations; stopped by ") + IcpStopName(result.stop));
  AddMetric(report,
            "final_max_distance_mm",
            result.final_max_distance_m * kMToMm,
            "mm",
            "correspondence cut-off of the last iteration");
  AddMetric(report,
            "residual_sigma_mm",
            result.sigma_m * kMToMm,
            "mm",
            "robust sigma of the refined point-to-plane residuals");
  const double largest = result.constraint_eigenvalues(5);
  if (largest > 0.0) {
    AddMetric(
        report,
        "constraint_ratio",
        result.constraint_eigenvalues(0) / largest,
        "",
        "smallest / largest eigenvalue of the point-to-plane normal matrix "
        "(near 0: a direction the geometry does not fix)");
  }
}

// The tables of the ICP iterations and of the starting guesses (when tried).
void AddIcpTables(const IcpResult& result, Report* report) {
  // Tables: iterations and starting guesses.
  ReportTable iterations;
  iterations.name = "iterations";
  iterations.caption =
      "per ICP iteration: cut-off, correspondences, fitness, RMSE, and the "
      "update's rotation and translation";
  iterations.label_column = "iteration";
  iterations.columns = {"max_distance_mm",
                        "correspondences",
                        "fitness",
                        "rmse_mm",
                        "rotation_change_deg",
                        "translation_change_mm"};
  for (size_t k = 0; k < result.iterations.size(); ++k) {
    const IcpIteration& it = result.iterations[k];
    iterations.labels.push_back(std::to_string(k + 1));
    iterations.values.push_back({it.max_distance_m * kMToMm,
                                 static_cast<double>(it.num_correspondences),
                                 it.fitness,
                                 it.rmse_m * kMToMm,
                                 it.rotation_change_rad * kRadToDeg,
                                 it.translation_change_m * kMToMm});
    iterations.flagged.push_back(false);
  }
  report->tables.push_back(iterations);
  if (!result.candidates.empty()) {
    ReportTable candidates;
    candidates.name = "starting_guesses";
    candidates.caption =
        "starting guesses, each run coarsely: fitness and RMSE at a common "
        "distance (the chosen one is marked)";
    candidates.label_column = "guess";
    candidates.columns = {"fitness", "rmse_mm", "rotation_deg"};
    for (const IcpCandidate& c : result.candidates) {
      candidates.labels.push_back(c.name + (c.chosen ? " (chosen)" : ""));
      candidates.values.push_back({c.fitness,
                                   c.rmse_m * kMToMm,
                                   c.init.RotationVector().norm() * kRadToDeg});
      candidates.flagged.push_back(false);
    }
    report->tables.push_back(candidates);
  }
}

// The warnings: ICP's, no covariance, a closed form far from the refinement,
// a refinement that did not converge; and the refinement's solver run.
void AddIcpWarnings(const IcpResult& result,
                    const PresentedTransform& closed,
                    const PresentedTransform& refined,
                    Report* report) {
  // Warnings.
  report->warnings = result.warnings;
  if (!result.refined.covariance_message.empty()) {
    report->warnings.push_back("no covariance for the refined result: " +
                               result.refined.covariance_message);
  }
  const double worst = ClosedFormSigmasFromRefined(closed, refined);
  if (worst > kClosedFormWarnSigmas) {
    report->warnings.push_back(
        "the closed-form ICP result is " + FormatFixed(worst, 1) +
        " sigma from the refined one: outlying correspondences pull it; use "
        "the refined one");
  }
  if (result.summary.termination_type != ceres::CONVERGENCE) {
    report->warnings.push_back(
        std::string("the refinement did not converge (") +
        ceres::TerminationTypeToString(result.summary.termination_type) + ")");
  }
  report->solver_runs.push_back(
      SolverRunFromSummary("refinement (last round)", result.summary));
}

// The residual histogram and the clouds before and after registration.
void AddIcpPictures(const PointCloud& source,
                    const PointCloud& target,
                    const Rigid3& before,
                    const IcpResult& result,
                    const ReportOptions& options,
                    const PresentedTransform& refined,
                    Report* report) {
  // Pictures.
  std::vector<double> distances_mm;
  distances_mm.reserve(result.distances_m.size());
  for (const double d : result.distances_m) distances_mm.push_back(d * kMToMm);
  const double cutoff_mm = result.final_max_distance_m * kMToMm;
  // The three pictures are drawn and encoded in parallel (every core; the
  // bytes do not depend on the thread count, core/report/parallel_images.h).
  const std::string source_label =
      options.source_frame + " (" + source.path + ")";
  const std::string target_label =
      options.target_frame + " (" + target.path + ")";
  const std::vector<PictureJob> jobs = {
      {"residual_histogram.png",
       "distance of each source point (as used) to its nearest target point "
       "under the refined result; the dashed line is the cut-off, the last "
       "bar collects the points beyond 3 cut-offs (no overlap, outliers)",
       [&]() {
         return PlotHistogram(distances_mm,
                              kHistogramBins,
                              3.0 * cutoff_mm,
                              "mm",
                              cutoff_mm,
                              "cut-off",
                              "Source-to-target distances (refined)");
       }},
      {"clouds_before.png",
       "the clouds before registration (source under " +
           std::string(result.init_name == "--init" ? "--init"
                                                    : "the identity") +
           "), projected along the target's principal axes",
       [&]() {
         return PlotCloudViews(target.points,
                               Moved(source, before),
                               target_label,
                               source_label,
                               "Before registration");
       }},
      {"clouds_after.png",
       "the clouds after registration (source under the refined " +
           refined.name + ")",
       [&]() {
         return PlotCloudViews(target.points,
                               Moved(source, result.refined.target_from_source),
                               target_label,
                               source_label,
                               "After registration");
       }}};
  AddRenderedPictures(jobs, 0, report);
}

}  // namespace

Report MakeIcpReport(const PointCloud& source,
                     const PointCloud& target,
                     const Rigid3& before,
                     const IcpResult& result,
                     const IcpOptions& icp_options,
                     const ReportOptions& options) {
  Report report =
      StartReport(options.title, options.command_line, options.inputs);
  const PresentedTransform refined = PresentIcpRefined(result, options);
  const PresentedTransform closed = PresentIcpClosedForm(result, options);

  AddIcpNotes(result, icp_options, options, refined, &report);
  AddTransformSection(closed, refined, options, &report);
  AddIcpMetrics(result, &report);
  AddTransformMetrics(closed, refined, options, &report);
  AddIcpTables(result, &report);
  AddIcpWarnings(result, closed, refined, &report);
  AddIcpPictures(source, target, before, result, options, refined, &report);
  return report;
}

}  // namespace calib::registration
