#include "problems/handeye/handeye_report.h"

#include "core/optim/covariance.h"
#include "core/report/number_format.h"
#include "core/report/parallel_images.h"
#include "core/report/plots.h"
#include "core/report/pose_metrics.h"
#include "core/report/units.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace calib::handeye {
namespace {

// A kept closed form further than this many refined sigmas from the refined
// result is worth a warning.
constexpr double kClosedFormWarnSigmas = 3.0;
// Above this fraction of outlier stations, the data (not a few stations) is
// suspect.
constexpr double kManyOutliersFraction = 0.25;
constexpr int kFewStations = 8;

std::string Label(const StationPoses& poses, int i) {
  return i < static_cast<int>(poses.labels.size())
             ? poses.labels[i]
             : "station " + std::to_string(i + 1);
}

std::string Frame(const std::string& name, bool target) {
  // "gripper_from_camera": target frame "gripper", source frame "camera".
  const size_t at = name.find("_from_");
  return target ? name.substr(0, at) : name.substr(at + 6);
}

std::optional<Eigen::Matrix<double, 6, 6>> Block(const Estimate& e, int k) {
  if (e.covariance.rows() != 12) return std::nullopt;
  return Eigen::Matrix<double, 6, 6>(e.covariance.block<6, 6>(6 * k, 6 * k));
}

}  // namespace

std::string StationPlace(const StationPoses& poses, int i) {
  const std::string label = i < static_cast<int>(poses.labels.size())
                                ? poses.labels[i]
                                : "station " + std::to_string(i + 1);
  const int line = i < static_cast<int>(poses.line_numbers.size())
                       ? poses.line_numbers[i]
                       : 0;
  if (poses.path.empty()) return label;
  if (line > 0 && label.rfind("line ", 0) == 0)
    return poses.path + ":" + std::to_string(line);
  return poses.path + ":" + (line > 0 ? std::to_string(line) + " (" : "") +
         label + (line > 0 ? ")" : "");
}

std::pair<std::string, std::string> UnknownNames(HandEyeSetup setup) {
  if (setup == HandEyeSetup::kEyeInHand)
    return {"gripper_from_camera", "base_from_target"};
  return {"gripper_from_target", "base_from_camera"};
}

std::vector<PresentedPose> PresentPoses(const Result& result,
                                        const Estimate& estimate) {
  const auto names = UnknownNames(result.setup);
  const bool in_hand = result.setup == HandEyeSetup::kEyeInHand;
  // Camera's transform first: X for eye_in_hand, Y for eye_to_hand.
  const int first = in_hand ? 0 : 1;
  std::vector<PresentedPose> out;
  for (int k : {first, 1 - first}) {
    PresentedPose p;
    p.name = k == 0 ? names.first : names.second;
    const std::string to = Frame(p.name, true), from = Frame(p.name, false);
    p.direction = "p_in_" + to + " = " + p.name + " * p_in_" + from + " (the " +
                  from + "'s pose in the " + to + " frame)";
    const Rigid3& pose = k == 0 ? estimate.x : estimate.y;
    p.matrix = pose.ToMatrix4();
    p.record.name = p.name;
    p.record.description = p.direction;
    p.record.transform = pose;
    p.record.covariance = Block(estimate, k);
    out.push_back(p);
  }
  return out;
}

namespace {

// What MakeReport's sections share: the inputs, the unknowns' names, the
// setup, the kept closed form (nullptr when none) and the presented poses.
struct ReportContext {
  const StationPoses& poses;
  const Result& result;
  const ReportOptions& options;
  int n;
  std::pair<std::string, std::string> names;
  bool in_hand;
  const Estimate* kept;
  std::vector<PresentedPose> refined;
  std::vector<PresentedPose> closed;
};

// The notes: the setup's equation, the closed forms and the refinement, the
// outliers and the station sigmas.
void AddNotes(const ReportContext& c, Report* report) {
  const Result& result = c.result;
  const int n = c.n;
  const auto& names = c.names;
  const bool in_hand = c.in_hand;
  const Estimate* const kept = c.kept;
  report->notes.push_back(
      std::string("setup ") + HandEyeSetupName(result.setup) +
      ": every station i "
      "satisfies base_from_gripper_i * " +
      names.first + " = " + names.second + " * " +
      (in_hand ? "target_from_camera_i" : "camera_from_target_i") +
      "; the residual of a station is its measured camera_from_target against "
      "the one predicted from the robot pose (rotation angle, translation), in "
      "the camera frame.");
  if (kept) {
    report->notes.push_back(
        "closed forms: " +
        std::string(
            result.mode == Mode::kAxyb
                ? "Shah (AX=YB, both unknowns at once)"
                : "Park-Martin, Tsai-Lenz, Daniilidis (AX=XB over " +
                      std::to_string(result.diversity.num_pairs) +
                      " station pairs, " +
                      std::to_string(result.diversity.num_pairs_skipped) +
                      " skipped for too little rotation), then Y "
                      "given X") +
        "; kept: " + kept->name +
        " (lowest median residual). refined: Ceres over both unknowns, one "
        "whitened 6-D residual per station, " +
        LossTypeName(result.loss) + " loss at " +
        FormatFixed(result.loss_scale, 1) +
        " sigmas, then least squares on the inliers.");
  }
  report->notes.push_back(
      std::to_string(result.num_outliers) + " of " + std::to_string(n) +
      " stations flagged as outliers; station sigmas " +
      FormatFixed(result.sigma_rotation_deg, 4) + " deg, " +
      FormatFixed(result.sigma_translation_m * kMToMm, 3) + " mm per axis (" +
      (result.sigma_estimated ? "estimated from the inliers" : "given") + ").");
}

// The refined and closed-form transforms, and the refined covariance (deg,
// mm).
void AddMatrices(const ReportContext& c, Report* report) {
  const Result& result = c.result;
  const auto& names = c.names;
  const Estimate* const kept = c.kept;
  const std::vector<PresentedPose>& refined = c.refined;
  const std::vector<PresentedPose>& closed = c.closed;
  for (size_t k = 0; k < refined.size(); ++k) {
    report->matrices.push_back({refined[k].name + " (refined)",
                                refined[k].direction,
                                refined[k].matrix});
  }
  for (size_t k = 0; k < closed.size(); ++k) {
    report->matrices.push_back(
        {closed[k].name + " (closed form " + kept->name + ")",
         closed[k].direction,
         closed[k].matrix});
  }
  if (result.refined.covariance.rows() == 12) {
    Eigen::VectorXd units(12);
    units << kRadToDeg, kRadToDeg, kRadToDeg, kMToMm, kMToMm, kMToMm, kRadToDeg,
        kRadToDeg, kRadToDeg, kMToMm, kMToMm, kMToMm;
    report->matrices.push_back(
        {"covariance of " + names.first + " and " + names.second + " (refined)",
         "12x12 over [small rotation of " + names.first +
             " about its target axes (deg), translation (mm), the same for " +
             names.second + "]",
         units.asDiagonal() * result.refined.covariance * units.asDiagonal()});
  }
}

// One set of transforms (closed form or refined) into the side-by-side
// values, the camera's transform first; the first set creates the rows.
void AddPoseValues(const ReportContext& c,
                   const std::vector<PresentedPose>& presented,
                   bool is_refined,
                   Report* report) {
  const ReportOptions& options = c.options;
  const auto& names = c.names;
  for (size_t p = 0; p < presented.size(); ++p) {
    const PresentedPose& pose = presented[p];
    const Rigid3& t = pose.record.transform;
    const Eigen::Vector3d rotvec = t.RotationVector() * kRadToDeg;
    const Eigen::Vector3d trans = t.translation * kMToMm;
    std::optional<Eigen::Vector3d> rs, ts;
    if (pose.record.covariance) {
      rs = RotationVectorSigma(t,
                               pose.record.covariance->topLeftCorner<3, 3>()) *
           kRadToDeg;
      ts = pose.record.covariance->bottomRightCorner<3, 3>()
               .diagonal()
               .cwiseMax(0.0)
               .cwiseSqrt() *
           kMToMm;
    }
    const bool is_x = pose.name == names.first;
    const std::optional<Rigid3>& truth =
        is_x ? options.truth_x : options.truth_y;
    const char* axes[] = {"x", "y", "z"};
    for (int k = 0; k < 6; ++k) {
      const size_t index = p * 6 + k;
      if (report->values.size() <= index) {
        ReportValue v;
        v.group = pose.name + (k < 3 ? " rotation vector" : " translation");
        v.name = std::string(k < 3 ? "r" : "t") + axes[k % 3];
        v.unit = k < 3 ? "deg" : "mm";
        if (truth)
          v.truth = k < 3 ? (truth->RotationVector() * kRadToDeg)(k)
                          : (truth->translation * kMToMm)(k - 3);
        report->values.push_back(v);
      }
      ReportValue& v = report->values[index];
      const double value = k < 3 ? rotvec(k) : trans(k - 3);
      std::optional<double> sigma;
      if (k < 3 && rs) sigma = (*rs)(k);
      if (k >= 3 && ts) sigma = (*ts)(k - 3);
      (is_refined ? v.refined : v.closed_form) = value;
      (is_refined ? v.refined_sigma : v.closed_form_sigma) = sigma;
    }
  }
}

// The metrics: stations, outliers, sigmas, RMS residuals, held-out errors
// and the motion's diversity.
void AddMetrics(const ReportContext& c, Report* report) {
  const Result& result = c.result;
  const int n = c.n;
  const Estimate* const kept = c.kept;
  AddMetric(report, "num_stations", n, "", "stations read");
  AddMetric(report,
            "num_outliers",
            result.num_outliers,
            "",
            "stations flagged as outliers");
  AddMetric(report,
            "station_sigma_rotation_deg",
            result.sigma_rotation_deg,
            "deg",
            "1-sigma per axis of a station's rotation residual (inliers)");
  AddMetric(report,
            "station_sigma_translation_mm",
            result.sigma_translation_m * kMToMm,
            "mm",
            "1-sigma per axis of a station's translation residual (inliers)");
  AddMetric(report,
            "refined_rms_rotation_deg",
            result.refined.rms_rotation_deg,
            "deg",
            "RMS rotation residual of all stations under the refined result");
  AddMetric(
      report,
      "refined_rms_translation_mm",
      result.refined.rms_translation_mm,
      "mm",
      "RMS translation residual of all stations under the refined result");
  if (kept) {
    AddMetric(report,
              "closed_form_rms_rotation_deg",
              kept->rms_rotation_deg,
              "deg",
              "the same under the kept closed form (" + kept->name + ")");
    AddMetric(report,
              "closed_form_rms_translation_mm",
              kept->rms_translation_mm,
              "mm",
              "the same under the kept closed form (" + kept->name + ")");
  }
  if (result.folds >= 2) {
    AddMetric(
        report,
        "holdout_rms_rotation_deg",
        result.holdout_rms_rotation_deg,
        "deg",
        std::to_string(result.folds) +
            "-fold held-out error of the predicted camera pose (inliers): "
            "the accuracy to expect at a new station");
    AddMetric(report,
              "holdout_rms_translation_mm",
              result.holdout_rms_translation_mm,
              "mm",
              std::to_string(result.folds) +
                  "-fold held-out error of the predicted camera position");
  }
  AddMetric(report,
            "motion_pairs",
            result.diversity.num_pairs,
            "",
            "station pairs used by the AX=XB closed forms");
  AddMetric(report,
            "max_pair_rotation_deg",
            result.diversity.max_pair_rotation_deg,
            "deg",
            "largest robot rotation between two stations");
  AddMetric(report,
            "axis_spread",
            result.diversity.axis_spread,
            "",
            "smallest / largest eigenvalue of the scatter of the rotation axes "
            "between stations (0: one axis only)");
}

// The closed form's and the refined errors against the ground truth, when
// both transforms are given.
void AddTruthMetrics(const ReportContext& c, Report* report) {
  const Result& result = c.result;
  const ReportOptions& options = c.options;
  const auto& names = c.names;
  const Estimate* const kept = c.kept;
  if (options.truth_x && options.truth_y) {
    const auto errors = [&](const Estimate& e, const std::string& prefix) {
      AddPoseErrorMetrics(
          report, prefix + "_" + names.first, e.x, *options.truth_x);
      AddPoseErrorMetrics(
          report, prefix + "_" + names.second, e.y, *options.truth_y);
    };
    if (kept) errors(*kept, "closed_form");
    errors(result.refined, "refined");
  }
}

// The table of every closed form (ours and the others) and the refinement.
void AddClosedFormTable(const ReportContext& c, Report* report) {
  const Result& result = c.result;
  const ReportOptions& options = c.options;
  const auto& names = c.names;
  const Estimate* const kept = c.kept;
  // Every closed form (ours and the others) in one table.
  {
    ReportTable table;
    table.name = "closed_forms";
    table.caption =
        "every closed form: " + names.first + " and " + names.second +
        " (rotation vector deg, translation mm), RMS station residuals, time";
    table.label_column = "method";
    const char* axes[] = {"x", "y", "z"};
    for (const std::string& who : {names.first, names.second}) {
      for (int k = 0; k < 3; ++k)
        table.columns.push_back(who + "_r" + axes[k] + "_deg");
      for (int k = 0; k < 3; ++k)
        table.columns.push_back(who + "_t" + axes[k] + "_mm");
    }
    table.columns.push_back("rms_rotation_deg");
    table.columns.push_back("rms_translation_mm");
    table.columns.push_back("time_ms");
    std::vector<const Estimate*> rows;
    for (const Estimate& e : result.seeds) rows.push_back(&e);
    for (const Estimate& e : options.others) rows.push_back(&e);
    rows.push_back(&result.refined);
    for (const Estimate* e : rows) {
      table.labels.push_back(e->name + (e == kept ? " (kept)" : ""));
      std::vector<double> row;
      for (const Rigid3* t : {&e->x, &e->y}) {
        const Eigen::Vector3d r = t->RotationVector() * kRadToDeg;
        const Eigen::Vector3d tr = t->translation * kMToMm;
        for (int k = 0; k < 3; ++k) row.push_back(e->ok ? r(k) : NAN);
        for (int k = 0; k < 3; ++k) row.push_back(e->ok ? tr(k) : NAN);
      }
      row.push_back(e->ok ? e->rms_rotation_deg : NAN);
      row.push_back(e->ok ? e->rms_translation_mm : NAN);
      row.push_back(e->seconds * 1e3);
      table.values.push_back(row);
      table.flagged.push_back(!e->ok);
      if (!e->ok)
        report->notes.push_back(e->name +
                                " could not be computed: " + e->message);
    }
    report->tables.push_back(table);
  }
}

// The per-station table and the outliers.
void AddStationTable(const ReportContext& c, Report* report) {
  const StationPoses& poses = c.poses;
  const Result& result = c.result;
  const int n = c.n;
  // Per-station table.
  {
    ReportTable table;
    table.name = "stations";
    table.caption =
        "per station: residual of the measured camera pose under the refined "
        "result, whitened norm (sigmas), robust weight, held-out prediction "
        "error";
    table.label_column = "station";
    table.columns = {"rotation_deg",
                     "translation_mm",
                     "whitened_norm",
                     "weight",
                     "holdout_rotation_deg",
                     "holdout_translation_mm"};
    for (int i = 0; i < n; ++i) {
      table.labels.push_back(Label(poses, i));
      table.values.push_back({result.refined.errors[i].rotation_deg,
                              result.refined.errors[i].translation_mm,
                              result.whitened_norms[i],
                              result.weights[i],
                              result.holdout_errors[i].rotation_deg,
                              result.holdout_errors[i].translation_mm});
      table.flagged.push_back(result.is_outlier[i]);
    }
    report->tables.push_back(table);
  }
  for (int i = 0; i < n; ++i) {
    if (!result.is_outlier[i]) continue;
    ReportOutlier outlier;
    outlier.where = StationPlace(poses, i);
    outlier.table = "stations";  // the table above: one row per station
    outlier.row = static_cast<size_t>(i);
    outlier.value = result.whitened_norms[i];
    outlier.unit = "sigma";
    outlier.reason =
        "residual " + FormatFixed(result.refined.errors[i].rotation_deg, 3) +
        " deg, " + FormatFixed(result.refined.errors[i].translation_mm, 2) +
        " mm = " + FormatFixed(result.whitened_norms[i], 1) +
        " sigmas > outlier threshold; robust weight " +
        FormatFixed(result.weights[i], 4);
    report->outliers.push_back(outlier);
  }
}

// The warnings (motion diversity, direction, covariance, outliers, few
// stations, closed form far from the refinement, no convergence) and the
// solver runs.
void AddWarnings(const ReportContext& c, Report* report) {
  const Result& result = c.result;
  const int n = c.n;
  const Estimate* const kept = c.kept;
  // Warnings.
  if (!result.diversity.ok)
    report->warnings.push_back("motion diversity: " + result.diversity.warning);
  if (result.direction.suspicious)
    report->warnings.push_back("direction: " + result.direction.advice);
  if (!result.refined.covariance_message.empty())
    report->warnings.push_back("no covariance for the refined result: " +
                               result.refined.covariance_message);
  if (n > 0 && result.num_outliers > kManyOutliersFraction * n) {
    report->warnings.push_back(
        std::to_string(result.num_outliers) + " of " + std::to_string(n) +
        " stations are outliers: check the input (pose directions, units, "
        "robot and camera poses that were not recorded together)");
  }
  if (n < kFewStations) {
    report->warnings.push_back(
        "only " + std::to_string(n) +
        " stations: the noise estimate, and so the uncertainty, is rough; "
        "record 10-20");
  }
  if (kept && result.refined.covariance.rows() == 12) {
    Eigen::Matrix<double, 12, 1> difference;
    difference.segment<3>(0) = RotationVectorFromQuaternion(
        kept->x.rotation * result.refined.x.rotation.conjugate());
    difference.segment<3>(3) =
        kept->x.translation - result.refined.x.translation;
    difference.segment<3>(6) = RotationVectorFromQuaternion(
        kept->y.rotation * result.refined.y.rotation.conjugate());
    difference.segment<3>(9) =
        kept->y.translation - result.refined.y.translation;
    const Eigen::Matrix<double, 12, 1> sigma =
        result.refined.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
    const double worst =
        difference.cwiseQuotient(sigma.cwiseMax(1e-300)).cwiseAbs().maxCoeff();
    if (worst > kClosedFormWarnSigmas && result.num_outliers > 0) {
      report->warnings.push_back(
          "the closed form is " + FormatFixed(worst, 1) +
          " sigma from the refined result: the outliers pull the closed forms; "
          "use the refined one");
    }
  }
  if (result.summary.termination_type != ceres::CONVERGENCE) {
    report->warnings.push_back(
        std::string("the refinement did not converge (") +
        ceres::TerminationTypeToString(result.summary.termination_type) +
        "): raise --max_iterations");
  }
  report->solver_runs = result.solver_runs;
}

// The station residuals and the stations in 3-D, drawn in parallel.
void AddPictures(const ReportContext& c, Report* report) {
  const StationPoses& poses = c.poses;
  const Result& result = c.result;
  const int n = c.n;
  const bool in_hand = c.in_hand;
  // Pictures: the data of each is gathered here, the two are then drawn and
  // encoded in parallel (every core; the bytes do not depend on the thread
  // count, core/report/parallel_images.h).
  std::vector<PictureJob> jobs;
  std::vector<std::string> labels;
  std::vector<double> values;
  std::vector<PlotFrame> frames;
  std::vector<PlotSegment> segments;
  {
    for (int i = 0; i < n; ++i) {
      labels.push_back(Label(poses, i));
      values.push_back(result.whitened_norms[i]);
    }
    jobs.push_back(
        {"station_residuals.png",
         "whitened 6-D residual of each station under the refined result",
         [&]() {
           return PlotBars(labels,
                           values,
                           "sigmas",
                           std::sqrt(6.0),
                           "expected",
                           std::optional<double>(result.outlier_threshold),
                           "whitened residual of each station (outliers red)");
         }});
  }
  {
    // The stations and the estimated frames in the robot base frame.
    const Rigid3& x = result.refined.x;
    const Rigid3& y = result.refined.y;
    double extent = 0.0;
    for (const Rigid3& a : poses.base_from_gripper)
      extent = std::max(extent, a.translation.norm());
    extent = std::max(extent, y.translation.norm());
    const double small = std::max(0.02, 0.06 * extent);
    const bool label_all = n <= 12;
    frames.push_back({Rigid3(), "base", 2 * small, false});
    const std::string fixed = in_hand ? "target" : "camera";
    frames.push_back({y, fixed, 2 * small, false});
    for (int i = 0; i < n; ++i) {
      const Rigid3& a = poses.base_from_gripper[i];
      const bool outlier = result.is_outlier[i];
      frames.push_back(
          {a, label_all || outlier ? Label(poses, i) : "", small, outlier});
      const Rigid3 moving = a * x;  // the camera (eye_in_hand) or the target
      frames.push_back({moving, "", 0.6 * small, outlier});
      segments.push_back({a.translation, moving.translation, false});
      segments.push_back({moving.translation, y.translation, true});
    }
    const std::string title =
        std::string("stations in the base frame: gripper, ") +
        (in_hand ? "camera (small axes) and target"
                 : "target (small axes) and camera") +
        "; outliers highlighted";
    jobs.push_back({"stations_3d.png",
                    "the robot's gripper at every station, the " +
                        std::string(in_hand ? "camera" : "target") +
                        " it carries (gripper -> " +
                        (in_hand ? "camera" : "target") + " solid) and the " +
                        fixed + " (dashed), under the refined result",
                    [&frames, &segments, title]() {
                      return PlotFrames3d(frames, segments, title, 1000, 600);
                    }});
  }
  AddRenderedPictures(jobs, 0, report);
}

}  // namespace

Report MakeReport(const StationPoses& poses,
                  const Result& result,
                  const ReportOptions& options) {
  Report report =
      StartReport(options.title, options.command_line, options.inputs);
  const Estimate* kept =
      result.kept_seed >= 0 ? &result.seeds[result.kept_seed] : nullptr;
  const ReportContext c{
      poses,
      result,
      options,
      static_cast<int>(poses.size()),
      UnknownNames(result.setup),
      result.setup == HandEyeSetup::kEyeInHand,
      kept,
      PresentPoses(result, result.refined),
      kept ? PresentPoses(result, *kept) : std::vector<PresentedPose>{}};
  AddNotes(c, &report);
  AddMatrices(c, &report);
  // Values side by side: the camera's transform first.
  if (kept) AddPoseValues(c, c.closed, false, &report);
  AddPoseValues(c, c.refined, true, &report);
  AddMetrics(c, &report);
  AddTruthMetrics(c, &report);
  AddClosedFormTable(c, &report);
  AddStationTable(c, &report);
  AddWarnings(c, &report);
  AddPictures(c, &report);
  return report;
}

}  // namespace calib::handeye
