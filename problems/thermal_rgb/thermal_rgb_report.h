#pragma once

// The report of a thermal-to-RGB calibration (core/report/report.h): closed
// form vs refined with 1-sigma, per-frame corner order and errors, per-corner
// residuals, outliers, and the pictures of each frame.

#include "core/report/report.h"
#include "problems/thermal_rgb/thermal_rgb_types.h"

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace calib::thermal_rgb {

struct ReportOptions {
  std::string title = "calib_thermal";
  std::string command_line;
  std::vector<std::pair<std::string, std::string>> inputs;
  std::vector<std::string> notes;
  // Ground truth (synthetic data): compared value by value.
  std::optional<std::vector<double>> truth_params;
  std::optional<Rigid3> truth_thermal_from_rgb;
};

// Rotation vector (deg) and translation (mm) of a pose with their 1-sigma from
// a [left-correction rotation (rad), translation (m)] covariance (the rotation
// vector's through the inverse left Jacobian of SO(3)).
struct PresentedPose {
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_sigma_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_sigma_mm = Eigen::Vector3d::Zero();
  double angle_deg = 0.0;
};
PresentedPose PresentPose(const Rigid3& pose,
                          const Eigen::Matrix<double, 6, 6>* covariance);

Report MakeReport(const Result& result, const ReportOptions& options);

// The pictures of frame `index` (PNG bytes, by file name), added to
// report->images too: the detections in both images with the corner order
// (corner 0 and the first row marked, so that the two orders can be compared
// by eye), the thermal residuals, and the alignment (thermal edges over RGB
// edges) when `warped` is not empty. `thermal_px` is in the detector's order;
// rgb and thermal are 8-bit (gray or BGR).
std::vector<std::pair<std::string, std::string>> MakeFramePictures(
    const Result& result,
    int index,
    const cv::Mat& rgb,
    const cv::Mat& thermal,
    const std::vector<Eigen::Vector2d>& rgb_px,
    const std::vector<Eigen::Vector2d>& thermal_px,
    int cols,
    const cv::Mat& alignment,
    Report* report);

}  // namespace calib::thermal_rgb
