#include "problems/thermal_rgb/thermal_rgb_report.h"

#include "core/report/number_format.h"
#include "core/report/plots.h"
#include "core/report/units.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <utility>

namespace calib::thermal_rgb {
namespace {

cv::Mat ToBgr(const cv::Mat& image) {
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else {
    bgr = image.clone();
  }
  return bgr;
}

// The corners with their grid drawn, corner 0 as a large red disc, the first
// row in red, the rest in green.
cv::Mat DrawCornerOrder(const cv::Mat& image,
                        const std::vector<Eigen::Vector2d>& corners,
                        int cols,
                        const std::string& title) {
  cv::Mat out = ToBgr(image);
  auto point = [](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x() * 16)),
                     static_cast<int>(std::lround(p.y() * 16)));
  };
  for (size_t i = 0; i + 1 < corners.size(); ++i) {
    if ((i + 1) % cols == 0) continue;
    const cv::Scalar colour = i < static_cast<size_t>(cols)
                                  ? cv::Scalar(0, 0, 255)
                                  : cv::Scalar(0, 200, 0);
    cv::line(out,
             point(corners[i]),
             point(corners[i + 1]),
             colour,
             1,
             cv::LINE_AA,
             4);
  }
  for (size_t i = 0; i < corners.size(); ++i) {
    cv::circle(out,
               point(corners[i]),
               i == 0 ? 6 * 16 : 2 * 16,
               i == 0 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 200, 0),
               i == 0 ? 2 : 1,
               cv::LINE_AA,
               4);
  }
  // The title in white on a black outline: a 3 px black pass, then 1 px white.
  for (const auto& [colour, thickness] :
       {std::pair(cv::Scalar(0, 0, 0), 3),
        std::pair(cv::Scalar(255, 255, 255), 1)}) {
    cv::putText(out,
                title,
                cv::Point(8, 20),
                cv::FONT_HERSHEY_SIMPLEX,
                0.5,
                colour,
                thickness,
                cv::LINE_AA);
  }
  return out;
}

// Two images side by side on a common height.
cv::Mat SideBySide(const cv::Mat& a, const cv::Mat& b) {
  const int height = std::max(a.rows, b.rows);
  cv::Mat out(height, a.cols + b.cols + 8, CV_8UC3, cv::Scalar(255, 255, 255));
  a.copyTo(out(cv::Rect(0, 0, a.cols, a.rows)));
  b.copyTo(out(cv::Rect(a.cols + 8, 0, b.cols, b.rows)));
  return out;
}

}  // namespace

PresentedPose PresentPose(const Rigid3& pose,
                          const Eigen::Matrix<double, 6, 6>* covariance) {
  PresentedPose p;
  const Eigen::Vector3d phi = pose.RotationVector();
  p.rotation_deg = phi * kRadToDeg;
  p.translation_mm = pose.translation * kMToMm;
  p.angle_deg = phi.norm() * kRadToDeg;
  if (covariance) {
    const Eigen::Matrix3d j = SO3LeftJacobianInverse(phi);
    const Eigen::Matrix3d rot =
        j * covariance->topLeftCorner<3, 3>() * j.transpose();
    p.rotation_sigma_deg = rot.diagonal().cwiseSqrt() * kRadToDeg;
    p.translation_sigma_mm =
        covariance->bottomRightCorner<3, 3>().diagonal().cwiseSqrt() * kMToMm;
  }
  return p;
}

namespace {

// The refined and closed-form thermal_from_rgb, the thermal K and the pose's
// covariance (deg, mm) when there is one.
void AddMatrices(const Result& result, Report* report) {
  report->matrices.push_back({"thermal_from_rgb (refined)",
                              "p_in_thermal = thermal_from_rgb * p_in_rgb (m)",
                              result.thermal_from_rgb.ToMatrix4()});
  report->matrices.push_back({"thermal_from_rgb (closed form)",
                              "per-frame PnP, robust mean",
                              result.seed_thermal_from_rgb.ToMatrix4()});
  report->matrices.push_back({"thermal camera matrix (refined)",
                              "K of the thermal camera (px)",
                              K(result.params.data())});
  if (result.has_covariance) {
    Eigen::Matrix<double, 6, 6> units = Eigen::Matrix<double, 6, 6>::Identity();
    units.topLeftCorner<3, 3>() *= kRadToDeg;
    units.bottomRightCorner<3, 3>() *= kMToMm;
    report->matrices.push_back(
        {"covariance of thermal_from_rgb (refined)",
         "6x6 over [small rotation about the thermal axes x, y, z (deg), "
         "translation x, y, z (mm)]",
         units * result.pose_covariance * units});
  }
}

// The pose (rotation vector, angle) and the thermal intrinsics, closed form
// and refined side by side with their sigmas and the truth when given.
void AddValues(const Result& result,
               const ReportOptions& options,
               Report* report) {
  const PresentedPose seed = PresentPose(
      result.seed_thermal_from_rgb,
      result.has_seed_covariance ? &result.seed_pose_covariance : nullptr);
  const PresentedPose refined =
      PresentPose(result.thermal_from_rgb,
                  result.has_covariance ? &result.pose_covariance : nullptr);
  std::optional<PresentedPose> truth;
  if (options.truth_thermal_from_rgb) {
    truth = PresentPose(*options.truth_thermal_from_rgb, nullptr);
  }
  const char* axes[] = {"x", "y", "z"};
  for (int k = 0; k < 6; ++k) {
    ReportValue v;
    const bool rot = k < 3;
    const int a = k % 3;
    v.group = rot ? "rotation vector" : "translation";
    v.name = std::string(rot ? "r" : "t") + axes[a];
    v.unit = rot ? "deg" : "mm";
    v.closed_form = rot ? seed.rotation_deg[a] : seed.translation_mm[a];
    v.refined = rot ? refined.rotation_deg[a] : refined.translation_mm[a];
    if (result.has_seed_covariance) {
      v.closed_form_sigma =
          rot ? seed.rotation_sigma_deg[a] : seed.translation_sigma_mm[a];
    }
    if (result.has_covariance) {
      v.refined_sigma =
          rot ? refined.rotation_sigma_deg[a] : refined.translation_sigma_mm[a];
    }
    if (truth)
      v.truth = rot ? truth->rotation_deg[a] : truth->translation_mm[a];
    report->values.push_back(v);
  }
  {
    ReportValue v;
    v.group = "rotation";
    v.name = "angle";
    v.unit = "deg";
    v.closed_form = seed.angle_deg;
    v.refined = refined.angle_deg;
    if (truth) v.truth = truth->angle_deg;
    report->values.push_back(v);
  }
  const std::vector<std::string> names = ParamNames(kThermalModel);
  for (size_t i = 0; i < names.size(); ++i) {
    ReportValue v;
    v.group = "thermal intrinsics";
    v.name = names[i];
    v.unit = i < 4 ? "px" : "";
    v.closed_form = result.seed_params[i];
    v.refined = result.params[i];
    for (size_t k = 0; k < result.free_params.size(); ++k) {
      if (result.free_params[k] == static_cast<int>(i) &&
          result.intrinsics_covariance.rows() > static_cast<int>(k)) {
        v.refined_sigma = std::sqrt(result.intrinsics_covariance(k, k));
      }
    }
    if (options.truth_params) v.truth = (*options.truth_params)[i];
    report->values.push_back(v);
  }
}

// The fit's metrics: RMS at the closed form and refined, sigma, rotation
// angle, corners used, outliers, reversed frames, corners without depth.
void AddMetrics(const Result& result, Report* report) {
  const PresentedPose refined =
      PresentPose(result.thermal_from_rgb,
                  result.has_covariance ? &result.pose_covariance : nullptr);
  AddMetric(
      report,
      "closed_form_rms_px",
      result.seed_rms_px,
      "px",
      "thermal reprojection RMS per axis at the closed form, all corners");
  AddMetric(report,
            "rms_px",
            result.rms_px,
            "px",
            "thermal reprojection RMS per axis, refined, all corners");
  AddMetric(report,
            "inlier_rms_px",
            result.inlier_rms_px,
            "px",
            "thermal reprojection RMS per axis, refined, inliers");
  AddMetric(
      report,
      "sigma_px",
      result.sigma_px,
      "px",
      "1-sigma of a thermal corner (residual variance with the degrees of "
      "freedom counted)");
  AddMetric(
      report,
      "rotation_angle_deg",
      refined.angle_deg,
      "deg",
      "rotation angle of thermal_from_rgb (a wrong corner order gives ~180)");
  AddMetric(report,
            "corners_used",
            result.num_used,
            "",
            "corners with a 3-D point in the frames used");
  AddMetric(report,
            "outliers",
            result.num_outliers,
            "",
            "corners flagged by the k-sigma rule (left out of the final fit)");
  AddMetric(report,
            "outlier_threshold_px",
            result.outlier_threshold_px,
            "px",
            "outlier threshold on the thermal residual");
  AddMetric(report,
            "reversed_frames",
            result.num_reversed_frames,
            "",
            "frames whose thermal corners were reversed");
  int without_depth = 0;
  for (const FrameResult& f : result.frames)
    without_depth += f.num_without_depth;
  AddMetric(report,
            "corners_without_depth",
            without_depth,
            "",
            "corners dropped because they could not be lifted to 3-D");
}

// The per-frame and per-corner tables, and the outliers.
void AddTables(const Result& result, Report* report) {
  ReportTable frames;
  frames.name = "frames";
  frames.caption =
      "per frame: thermal RMS (inliers), corners, dropped, outliers, the "
      "order kept (1 = reversed) and the PnP rotation angle of each order";
  frames.label_column = "frame";
  frames.columns = {"rms_px",
                    "corners",
                    "without_depth",
                    "outliers",
                    "reversed",
                    "angle_as_detected_deg",
                    "angle_reversed_deg"};
  for (const FrameResult& f : result.frames) {
    frames.labels.push_back(f.name);
    frames.values.push_back({f.rms_px,
                             double(f.num_corners),
                             double(f.num_without_depth),
                             double(f.num_outliers),
                             double(f.reversed),
                             f.angle_as_detected_deg,
                             f.angle_reversed_deg});
    frames.flagged.push_back(f.num_outliers * 2 > f.num_corners);
  }
  report->tables.push_back(frames);
  ReportTable corners;
  corners.name = "corners";
  corners.caption =
      "per corner: thermal residual (projected - observed, px); corners "
      "without depth are left out";
  corners.label_column = "frame:corner";
  corners.columns = {"error_px", "dx_px", "dy_px"};
  for (const FrameResult& f : result.frames) {
    for (size_t c = 0; c < f.residuals_px.size(); ++c) {
      const Eigen::Vector2d& r = f.residuals_px[c];
      if (!r.allFinite()) continue;
      corners.labels.push_back(f.name + ":" + std::to_string(c));
      corners.values.push_back({r.norm(), r.x(), r.y()});
      corners.flagged.push_back(f.outlier[c]);
      if (f.outlier[c]) {
        report->outliers.push_back(
            {f.name + ":" + std::to_string(c),
             r.norm(),
             "px",
             "thermal error " + FormatSignificant(r.norm(), 3) + " px > " +
                 FormatSignificant(result.outlier_threshold_px, 3) +
                 " px (k-sigma rule)",
             corners.name,
             corners.labels.size() - 1});
      }
    }
  }
  report->tables.push_back(corners);
}

}  // namespace

Report MakeReport(const Result& result, const ReportOptions& options) {
  Report report =
      StartReport(options.title, options.command_line, options.inputs);
  report.notes = options.notes;
  report.notes.push_back("seed: " + result.seed_method);
  report.notes.push_back(result.intrinsics_note);
  report.notes.push_back(
      "corner order: " + std::to_string(result.num_reversed_frames) +
      " frame(s) with the thermal corners reversed (the chessboard's "
      "180-degree ambiguity), the others as detected; in each frame the order "
      "whose thermal_from_rgb rotates less was kept");
  if (!result.has_covariance) {
    report.notes.push_back("covariance " + result.covariance_message);
  }

  AddMatrices(result, &report);
  AddValues(result, options, &report);
  AddMetrics(result, &report);
  AddTables(result, &report);
  report.solver_runs = result.solver_runs;
  report.warnings = result.warnings;
  return report;
}

std::vector<std::pair<std::string, std::string>> MakeFramePictures(
    const Result& result,
    int index,
    const cv::Mat& rgb,
    const cv::Mat& thermal,
    const std::vector<Eigen::Vector2d>& rgb_px,
    const std::vector<Eigen::Vector2d>& thermal_px,
    int cols,
    const cv::Mat& alignment,
    Report* report) {
  std::vector<std::pair<std::string, std::string>> files;
  const FrameResult& frame = result.frames[index];
  const std::string slug = std::to_string(index);
  auto add = [&](const std::string& name,
                 const cv::Mat& image,
                 const std::string& caption) {
    const std::string bytes = EncodePng(image);
    if (bytes.empty()) return;
    files.emplace_back(name, bytes);
    report->images.push_back({name, caption, bytes});
  };
  // Thermal corners in the order used (that of the RGB corners).
  std::vector<Eigen::Vector2d> used = thermal_px;
  if (frame.reversed) std::reverse(used.begin(), used.end());
  if (!rgb.empty() && !thermal.empty()) {
    add("detections_" + slug + ".png",
        SideBySide(
            DrawCornerOrder(rgb, rgb_px, cols, "RGB: " + frame.name),
            DrawCornerOrder(thermal,
                            used,
                            cols,
                            std::string("thermal, order ") +
                                (frame.reversed ? "reversed" : "as detected"))),
        frame.name +
            ": corners in the RGB and the thermal image, in the order used "
            "(corner 0 circled, the first row in red): the two must match");
  }
  if (!thermal.empty()) {
    std::vector<Eigen::Vector2d> observed, residuals;
    std::vector<bool> outliers;
    for (size_t c = 0; c < used.size() && c < frame.residuals_px.size(); ++c) {
      if (!frame.residuals_px[c].allFinite()) continue;
      observed.push_back(used[c]);
      residuals.push_back(frame.residuals_px[c]);
      outliers.push_back(frame.outlier[c]);
    }
    const double magnification = 20.0;
    add("thermal_residuals_" + slug + ".png",
        DrawViewResiduals(ToBgr(thermal),
                          Eigen::Vector2i(thermal.cols, thermal.rows),
                          observed,
                          residuals,
                          outliers,
                          magnification,
                          frame.name + ": thermal RMS " +
                              FormatSignificant(frame.rms_px, 3) + " px"),
        frame.name +
            ": thermal corners (green; outliers red) and their "
            "residuals x" +
            FormatSignificant(magnification, 3));
  }
  if (!alignment.empty()) {
    add("alignment_" + slug + ".png",
        alignment,
        frame.name +
            ": edges of the warped thermal image over the RGB "
            "image's edges; on the board they must coincide");
  }
  return files;
}

}  // namespace calib::thermal_rgb
