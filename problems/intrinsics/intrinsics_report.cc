#include "problems/intrinsics/intrinsics_report.h"

#include "core/optim/robust_scale.h"
#include "core/optim/solve.h"
#include "core/report/number_format.h"
#include "core/report/parallel_images.h"
#include "core/report/plots.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace calib::intrinsics {
namespace {

std::string UnitOf(int index) { return index < 4 ? "px" : ""; }

// A file-name-safe version of a view name ("left02.jpg" -> "left02_jpg").
std::string Slug(const std::string& name) {
  std::string out;
  for (char c : name) {
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-') ? c : '_';
  }
  return out.substr(0, 80);
}

// The views table: per view the corners, errors and the board pose.
ReportTable ViewsTable(const std::vector<ViewStats>& views) {
  ReportTable table;
  table.name = "views";
  table.caption =
      "per view: corners, RMS reprojection error (all corners, inliers), "
      "ROS linearity error, camera_from_board as rotation vector (deg) and "
      "translation (m) with 1-sigma";
  table.label_column = "view";
  // rms_px first: the HTML report charts the first column.
  table.columns = {"rms_px",
                   "inlier_rms_px",
                   "corners",
                   "outliers",
                   "lin_px",
                   "inlier_lin_px",
                   "rx_deg",
                   "ry_deg",
                   "rz_deg",
                   "tx_m",
                   "ty_m",
                   "tz_m",
                   "sigma_r_deg",
                   "sigma_t_m"};
  for (const ViewStats& view : views) {
    const Eigen::Vector3d r =
        view.camera_from_board.RotationVector() * 180.0 / M_PI;
    const Eigen::Vector3d& t = view.camera_from_board.translation;
    table.labels.push_back(view.name);
    table.values.push_back({view.rms_error_px,
                            view.inlier_rms_error_px,
                            double(view.num_corners),
                            double(view.num_outliers),
                            view.linearity_px,
                            view.inlier_linearity_px,
                            r.x(),
                            r.y(),
                            r.z(),
                            t.x(),
                            t.y(),
                            t.z(),
                            view.rotation_sigma_deg.norm(),
                            view.translation_sigma_m.norm()});
    table.flagged.push_back(view.num_outliers > 0);
  }
  return table;
}

ReportTable CornersTable(const std::vector<ViewStats>& views,
                         const std::vector<CornerResidual>& corners,
                         bool with_weights) {
  ReportTable table;
  table.name = "corners";
  table.caption =
      "per corner: observed pixel, residual (projected - observed) and its "
      "norm (px)" +
      std::string(with_weights ? ", input weight, robust weight" : "");
  table.label_column = "image:corner";
  // error_px first: the HTML report charts (histograms) the first column.
  table.columns = {"error_px", "x_px", "y_px", "dx_px", "dy_px"};
  if (with_weights) {
    table.columns.push_back("weight");
    table.columns.push_back("robust_weight");
  }
  for (const CornerResidual& c : corners) {
    table.labels.push_back(views[c.view].name + ":" + std::to_string(c.id));
    std::vector<double> row = {c.residual.norm(),
                               c.observed.x(),
                               c.observed.y(),
                               c.residual.x(),
                               c.residual.y()};
    if (with_weights) {
      row.push_back(c.weight);
      row.push_back(c.robust_weight);
    }
    table.values.push_back(row);
    table.flagged.push_back(c.outlier);
  }
  return table;
}

}  // namespace

Report MakeReport(const PlanarBoard& board,
                  const Result& result,
                  const ReportOptions& options) {
  Report report =
      StartReport(options.title, options.command_line, options.inputs);
  const std::vector<std::string> names = ParamNames(result.model);
  const int n = static_cast<int>(names.size());
  report.notes.push_back(
      "model " + CameraModelName(result.model) +
      (HasRosDistortionModel(result.model)
           ? " (ROS " + RosDistortionModelName(result.model) + ")"
           : std::string(" (no ROS distortion_model)")) +
      ", image " + std::to_string(result.image_size.x()) + "x" +
      std::to_string(result.image_size.y()) + " px, board " +
      std::to_string(board.cols) + "x" + std::to_string(board.rows) +
      " inner corners of " + FormatSignificant(board.square_m * 1000, 4) +
      " mm");
  report.notes.push_back(
      std::to_string(result.views.size()) + " views used, " +
      std::to_string(result.skipped_views.size()) + " skipped; " +
      std::to_string(result.all.num_corners) + " corners, " +
      std::to_string(result.num_outliers) + " outliers (|residual| > " +
      FormatSignificant(result.outlier_threshold_px, 3) + " px)");
  report.notes.push_back(
      "pixels (0,0) = centre of the top-left pixel; sigmas are 1-sigma from "
      "the covariance scaled by the residual variance (" +
      std::to_string(result.degrees_of_freedom) + " degrees of freedom)");
  for (int i = 0; i < n; ++i) {
    ReportValue value;
    value.group = i < 4 ? "intrinsics" : "distortion";
    value.name = names[i] + (result.fixed[i] ? " (fixed)" : "");
    value.unit = UnitOf(i);
    value.closed_form = result.closed_form.params[i];
    value.refined = result.refined.params[i];
    if (result.refined.covariance.size() && !result.fixed[i]) {
      value.refined_sigma =
          std::sqrt(std::max(0.0, result.refined.covariance(i, i)));
    }
    if (options.truth && static_cast<int>(options.truth->size()) == n) {
      value.truth = (*options.truth)[i];
    }
    report.values.push_back(value);
  }
  report.matrices.push_back({"camera_matrix (refined)",
                             "K = [fx 0 cx; 0 fy cy; 0 0 1], px",
                             K(result.refined.params.data())});
  if (result.refined.covariance.size()) {
    std::string order;
    for (const std::string& name : names)
      order += (order.empty() ? "" : ", ") + name;
    report.matrices.push_back(
        {"covariance (refined)",
         "of [" + order + "]; px^2 for fx..cy; fixed parameters are 0",
         result.refined.covariance});
  }
  AddMetric(&report,
            "rms_error_px",
            result.all.rms_px,
            "px",
            "RMS reprojection error over every corner and both axes");
  AddMetric(&report,
            "inlier_rms_error_px",
            result.inliers.rms_px,
            "px",
            "RMS reprojection error without the outliers");
  AddMetric(&report,
            "closed_form_rms_error_px",
            result.closed_form.rms_error_px,
            "px",
            "RMS reprojection error of Zhang's closed form");
  AddMetric(&report,
            "sigma_px",
            result.sigma_px,
            "px",
            "per-axis residual sigma sqrt(SSR / (m - n)) of the final fit");
  AddMetric(&report,
            "degrees_of_freedom",
            result.degrees_of_freedom,
            "",
            "m - n: residuals (2 per corner) minus free parameters");
  AddMetric(&report,
            "inlier_mean_dx_px",
            result.inliers.mean_px.x(),
            "px",
            "mean residual along x (inliers)");
  AddMetric(&report,
            "inlier_mean_dy_px",
            result.inliers.mean_px.y(),
            "px",
            "mean residual along y (inliers)");
  AddMetric(&report,
            "inlier_std_dx_px",
            result.inliers.std_px.x(),
            "px",
            "standard deviation of the residual along x (inliers)");
  AddMetric(&report,
            "inlier_std_dy_px",
            result.inliers.std_px.y(),
            "px",
            "standard deviation of the residual along y (inliers)");
  AddMetric(&report,
            "linearity_px",
            result.all.linearity_px,
            "px",
            "ROS lin.: RMS distance of undistorted interior corners to the "
            "line through their row's ends, all corners");
  AddMetric(&report,
            "inlier_linearity_px",
            result.inliers.linearity_px,
            "px",
            "the same, without outliers");
  AddMetric(&report,
            "num_outliers",
            result.num_outliers,
            "",
            "corners whose residual exceeds the outlier threshold");
  AddMetric(&report,
            "outlier_threshold_px",
            result.outlier_threshold_px,
            "px",
            "outlier_sigma times the robust per-axis sigma");
  if (result.loss != LossType::kNone) {
    AddMetric(&report,
              "loss_scale_px",
              result.loss_scale_px,
              "px",
              LossTypeName(result.loss) + " loss scale of the robust stages");
  }
  if (result.maps.projection_sigma_px.size()) {
    const Eigen::MatrixXd& map = result.maps.projection_sigma_px;
    double worst = 0.0;
    for (int i = 0; i < map.size(); ++i) {
      if (std::isfinite(map(i))) worst = std::max(worst, map(i));
    }
    AddMetric(&report,
              "projection_sigma_max_px",
              worst,
              "px",
              "largest 1-sigma of projecting a fixed ray, over the image");
    const double centre = map(map.rows() / 2, map.cols() / 2);
    AddMetric(&report,
              "projection_sigma_centre_px",
              centre,
              "px",
              "the same at the image centre");
  }
  if (result.maps.distortion_px.size()) {
    double worst = 0.0;
    for (int i = 0; i < result.maps.distortion_px.size(); ++i) {
      const double d = result.maps.distortion_px(i);
      if (std::isfinite(d)) worst = std::max(worst, d);
    }
    AddMetric(&report,
              "distortion_max_px",
              worst,
              "px",
              "largest displacement by the lens over the image");
  }
  report.tables.push_back(ViewsTable(result.views));
  report.tables.push_back(CornersTable(result.views, result.corners, true));
  for (size_t i = 0; i < result.corners.size(); ++i) {
    const CornerResidual& c = result.corners[i];
    if (!c.outlier) continue;
    ReportOutlier outlier;
    outlier.where = result.views[c.view].name + ":" + std::to_string(c.id);
    outlier.table = "corners";  // CornersTable: one row per corner, in order
    outlier.row = i;
    outlier.value = c.residual.norm();
    outlier.unit = "px";
    outlier.reason =
        "error " + FormatSignificant(c.residual.norm(), 3) + " px > " +
        FormatSignificant(result.outlier_threshold_px, 3) + " px (" +
        "outlier_sigma rule); robust weight " +
        FormatSignificant(c.robust_weight, 2) +
        (result.loss == LossType::kNone ? "; kept (--loss=none)"
                                        : "; removed from the fit");
    report.outliers.push_back(outlier);
  }
  for (size_t s = 0; s < result.summaries.size(); ++s) {
    report.solver_runs.push_back(
        SolverRunFromSummary(result.stage_names[s], result.summaries[s]));
  }
  report.warnings = options.warnings;
  for (const std::string& skipped : result.skipped_views) {
    report.warnings.push_back("skipped " + skipped);
  }
  for (const std::string& warning : result.warnings)
    report.warnings.push_back(warning);
  return report;
}

Report MakeVerifyReport(CameraModelType model,
                        const std::vector<double>& params,
                        const VerifyResult& result,
                        const ReportOptions& options) {
  Report report =
      StartReport(options.title, options.command_line, options.inputs);
  report.notes.push_back(
      "verification of given intrinsics (ROS cameracheck): each view's board "
      "pose by PnP with the intrinsics held; nothing is solved for the camera");
  const std::vector<std::string> names = ParamNames(model);
  for (size_t i = 0; i < names.size(); ++i) {
    ReportValue value;
    value.group = i < 4 ? "intrinsics" : "distortion";
    value.name = names[i];
    value.unit = UnitOf(static_cast<int>(i));
    value.refined = params[i];
    report.values.push_back(value);
  }
  AddMetric(
      &report,
      "rms_error_px",
      result.all.rms_px,
      "px",
      "RMS reprojection error over every corner, each view's pose by PnP");
  AddMetric(&report,
            "linearity_px",
            result.all.linearity_px,
            "px",
            "ROS lin.: RMS distance of undistorted interior corners to their "
            "row's line");
  report.tables.push_back(ViewsTable(result.views));
  report.tables.push_back(CornersTable(result.views, result.corners, false));
  report.warnings = options.warnings;
  for (const std::string& skipped : result.skipped_views) {
    report.warnings.push_back("skipped " + skipped);
  }
  return report;
}

std::vector<std::pair<std::string, std::string>> MakeReportPictures(
    const Result& result,
    const std::function<cv::Mat(int)>& load_image,
    int max_view_pictures,
    int num_threads,
    Report* report) {
  // Every picture is a job drawn and encoded on the worker threads; the jobs
  // only read what is built here (and the Result), so the bytes do not depend
  // on the thread count.
  std::vector<PictureJob> jobs;
  auto add = [&](const std::string& path,
                 std::function<cv::Mat()> draw,
                 const std::string& caption) {
    jobs.push_back({path, caption, std::move(draw)});
  };
  // Per-view corners, residuals and outlier flags.
  std::vector<std::vector<Eigen::Vector2d>> observed(result.views.size());
  std::vector<std::vector<Eigen::Vector2d>> residuals(result.views.size());
  std::vector<std::vector<bool>> outliers(result.views.size());
  std::vector<Eigen::Vector2d> all_residuals, all_points;
  std::vector<bool> all_outliers;
  for (const CornerResidual& c : result.corners) {
    observed[c.view].push_back(c.observed);
    residuals[c.view].push_back(c.residual);
    outliers[c.view].push_back(c.outlier);
    all_residuals.push_back(c.residual);
    all_outliers.push_back(c.outlier);
    all_points.push_back(c.observed);
  }
  // Views with the largest RMS first.
  std::vector<int> order(result.views.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return result.views[a].rms_error_px > result.views[b].rms_error_px;
  });
  if (static_cast<int>(order.size()) > max_view_pictures) {
    order.resize(std::max(0, max_view_pictures));
  }
  // Magnify so that a 3-sigma residual is about 2 % of the image width.
  const double magnification =
      std::clamp(std::round(0.02 * result.image_size.x() /
                            std::max(1e-6, 3.0 * result.sigma_px)),
                 1.0,
                 1000.0);
  for (int v : order) {
    const ViewStats& view = result.views[v];
    add(
        "view_" + Slug(view.name) + ".png",
        [&, v]() {
          const ViewStats& shown = result.views[v];
          return DrawViewResiduals(
              load_image(v),
              result.image_size,
              observed[v],
              residuals[v],
              outliers[v],
              magnification,
              shown.name + ": RMS " + FormatSignificant(shown.rms_error_px, 3) +
                  " px, " + std::to_string(shown.num_outliers) + " outliers");
        },
        view.name + ": detected corners (green; outliers red) and residuals x" +
            FormatSignificant(magnification, 3));
  }
  add(
      "residuals.png",
      [&]() {
        return PlotResidualScatter(
            all_residuals,
            all_outliers,
            result.outlier_threshold_px,
            "outlier threshold",
            "residuals (projected - observed), all corners");
      },
      "every corner's residual; the circle is the outlier threshold");
  std::vector<std::string> labels;
  std::vector<double> rms;
  for (const ViewStats& view : result.views) {
    labels.push_back(view.name);
    rms.push_back(view.rms_error_px);
  }
  add(
      "per_view_rms.png",
      [&]() {
        return PlotBars(labels,
                        rms,
                        "px",
                        result.all.rms_px,
                        "overall RMS",
                        2.0 * std::max(result.inliers.rms_px, 1e-9),
                        "RMS per view");
      },
      "RMS reprojection error per view; red: above twice the inlier RMS");
  add(
      "coverage.png",
      [&]() {
        return PlotCoverage(
            result.image_size, all_points, 0, "coverage: corners of all views");
      },
      "where the corners fell on the image: empty cells are not calibrated "
      "by data");
  add(
      "distortion.png",
      [&]() {
        return PlotScalarField(result.image_size,
                               result.maps.distortion_px,
                               "px",
                               "distortion: |pixel - pinhole pixel|",
                               "not invertible",
                               {});
      },
      "how far the lens moves each pixel from its pinhole position");
  Eigen::MatrixXd uncertainty;
  std::string uncertainty_title;
  if (result.maps.projection_sigma_px.size()) {
    // Far from the corners the uncertainty grows by orders of magnitude; clip
    // the colours at 4x the median so the calibrated region stays readable.
    Eigen::MatrixXd map = result.maps.projection_sigma_px;
    std::vector<double> finite;
    for (int i = 0; i < map.size(); ++i) {
      if (std::isfinite(map(i))) finite.push_back(map(i));
    }
    std::string title = "projection uncertainty (1-sigma)";
    if (!finite.empty()) {
      const double cap = 4.0 * Median(finite);
      const double largest = *std::max_element(finite.begin(), finite.end());
      if (largest > cap) {
        for (int i = 0; i < map.size(); ++i) {
          if (std::isfinite(map(i))) map(i) = std::min(map(i), cap);
        }
        title += ", clipped at " + FormatSignificant(cap, 2) + " px (max " +
                 FormatSignificant(largest, 3) + ")";
      }
    }
    uncertainty = std::move(map);
    uncertainty_title = title;
    add(
        "uncertainty.png",
        [&]() {
          return PlotScalarField(result.image_size,
                                 uncertainty,
                                 "px",
                                 uncertainty_title,
                                 "not invertible",
                                 all_points);
        },
        "1-sigma pixel error of projecting a fixed camera-frame ray, from the "
        "intrinsics' covariance; dots are the corners");
  }
  const std::vector<std::string> pngs = RenderPictures(jobs, num_threads);
  std::vector<std::pair<std::string, std::string>> files;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (pngs[i].empty()) continue;
    report->images.push_back({jobs[i].path, jobs[i].caption, pngs[i]});
    files.push_back({jobs[i].path, pngs[i]});
  }
  return files;
}

}  // namespace calib::intrinsics
