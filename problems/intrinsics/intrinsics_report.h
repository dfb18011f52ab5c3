#pragma once

// The report of a camera calibration (calib_camera): the report model of
// core/report/report.h filled from a Result, and its PNG pictures.

#include "core/report/report.h"
#include "problems/intrinsics/intrinsics.h"

#include <opencv2/core.hpp>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace calib::intrinsics {

struct ReportOptions {
  std::string title = "calib_camera";
  std::string command_line;
  std::vector<std::pair<std::string, std::string>> inputs;
  // Ground-truth parameters (synthetic data), shown next to the estimates.
  std::optional<std::vector<double>> truth;
  // The app's own warnings (e.g. the images --skip_unreadable left out),
  // first among the report's.
  std::vector<std::string> warnings;
};

// Closed form vs refined with 1-sigma, the metrics, the per-view and
// per-corner tables, the outliers ("left02.jpg:17"), the solver runs and the
// warnings. `result.ok` must hold.
Report MakeReport(const PlanarBoard& board,
                  const Result& result,
                  const ReportOptions& options);

// The report of Verify() (ROS cameracheck): per view the reprojection error,
// linearity and board pose.
Report MakeVerifyReport(CameraModelType model,
                        const std::vector<double>& params,
                        const VerifyResult& result,
                        const ReportOptions& options);

// The pictures of a calibration, as PNG bytes with their file names, also
// listed (with the bytes) in report->images:
//   view_<name>.png   detections and magnified residuals, for the
//                     max_view_pictures views of largest RMS (images[v] is
//                     the image of result.views[v], or empty: white canvas);
//   residuals.png     scatter of every residual, the outlier circle;
//   per_view_rms.png  bars of the per-view RMS;
//   coverage.png      where on the image the corners were;
//   distortion.png    distortion magnitude over the image;
//   uncertainty.png   the projection-uncertainty map.
// `load_image(v)` returns the image of result.views[v] (empty when not at
// hand); it is called only for the views drawn, once each, from the worker
// threads (concurrently for different v: it must be safe to call so).
// The pictures are drawn and PNG-encoded over ResolveNumThreads(num_threads)
// threads (core/report/parallel_images.h; 0 = every core); the names, bytes
// and order do not depend on the thread count.
std::vector<std::pair<std::string, std::string>> MakeReportPictures(
    const Result& result,
    const std::function<cv::Mat(int)>& load_image,
    int max_view_pictures,
    int num_threads,
    Report* report);

}  // namespace calib::intrinsics
