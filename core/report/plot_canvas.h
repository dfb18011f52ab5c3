#pragma once

// Internals shared by the plot files (plot_canvas.cc, plot_2d.cc,
// plot_frames3d.cc, plot_histogram.cc, plot_clouds.cc): the chart layout, the
// colours, the drawing primitives (fixed-point anti-aliased lines and circles,
// anchored text), the axis, tick and label code, and the orthographic views of
// the 3-D pictures. Internal to core/report: not part of plots.h's contract.

#include "core/report/plots.h"

#include <Eigen/Core>
#include <glog/logging.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace calib {
namespace plot_internal {

inline constexpr int kChartWidth = 800;
inline constexpr int kChartHeight = 500;

inline constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
inline constexpr double kTextScale = 0.5;
inline constexpr double kSmallTextScale = 0.45;
inline constexpr double kTitleScale = 0.65;

// Chart frame margins (the right margin depends on the chart).
inline constexpr int kPlotLeft = 84;
inline constexpr int kPlotTop = 58;
inline constexpr int kPlotBottom =
    436;  // leaves room for tick labels and x label

// Fractional bits of the coordinates given to OpenCV's drawing functions, so
// anti-aliased lines and circles sit at sub-pixel positions.
inline constexpr int kShift = 4;
inline constexpr double kShiftScale = 1 << kShift;

inline const cv::Scalar kWhite(255, 255, 255);
inline const cv::Scalar kTextColour(30, 30, 30);
inline const cv::Scalar kAxisColour(70, 70, 70);
inline const cv::Scalar kGridColour(228, 228, 228);
inline const cv::Scalar kInlierBlue(190, 110, 30);
inline const cv::Scalar kOutlierRed(30, 30, 215);
inline const cv::Scalar kReferenceColour(0, 120, 235);
// Shared by the 3-D pictures.
inline const cv::Scalar kHighlightOrange(0, 130, 245);
inline const cv::Scalar kPanelBorder(200, 200, 200);
inline constexpr double kDefaultExtent =
    0.2;  // metres, when there is nothing to fit

// Where a text anchor sits on the text: its left end, centre or right end.
enum class Align { kLeft, kCenter, kRight };

// `p` in OpenCV's fixed-point coordinates (kShift fractional bits).
cv::Point Fixed(const cv::Point2d& p);

// An anti-aliased line at sub-pixel positions.
void Line(cv::Mat* canvas,
          const cv::Point2d& a,
          const cv::Point2d& b,
          const cv::Scalar& colour,
          int thickness = 1);

// An anti-aliased circle at a sub-pixel centre and radius (px); `thickness`
// cv::FILLED fills it.
void Circle(cv::Mat* canvas,
            const cv::Point2d& centre,
            double radius,
            const cv::Scalar& colour,
            int thickness = 1);

// The size in px of `text` in the chart font at `scale`.
cv::Size TextSize(const std::string& text, double scale);

// Writes `text` with its capital letters vertically centred on `anchor.y` and
// its left end, centre or right end at `anchor.x`.
void PutText(cv::Mat* canvas,
             const std::string& text,
             const cv::Point& anchor,
             Align align,
             double scale = kTextScale,
             const cv::Scalar& colour = kTextColour);

// PutText centred on `rect` (integer halves of its size), in the default
// scale and colour: the "no values" note of an empty chart.
void PutCentredText(cv::Mat* canvas,
                    const std::string& text,
                    const cv::Rect& rect);

// As PutText, on a white box with a 2 px margin (labels drawn over data).
void PutBoxedText(cv::Mat* canvas,
                  const std::string& text,
                  const cv::Point& anchor,
                  Align align,
                  double scale = kSmallTextScale,
                  const cv::Scalar& colour = kTextColour);

// Writes `text` turned 90 degrees counter-clockwise (read bottom to top),
// centred on `centre`, or with its end (the top) at `centre.y` when
// `top_aligned`. OpenCV cannot rotate text, so it is drawn on a white patch,
// rotated, and blended in by taking the darker pixel (the text is dark).
void PutVerticalText(cv::Mat* canvas,
                     const std::string& text,
                     const cv::Point& centre,
                     bool top_aligned,
                     double scale = kTextScale);

// `text` shortened to at most `max_chars` characters, ending in "..".
std::string Shorten(const std::string& text, size_t max_chars);

// `text` shortened (Shorten) until it is at most `max_width` px wide.
std::string FitText(const std::string& text, double scale, int max_width);

// A value for a label: 3 significant digits, no exponent for ordinary sizes.
std::string FormatValue(double value);

// The "nice number" step for about `max_ticks` ticks over `span`: 1, 2 or 5
// times a power of ten, at least span / max_ticks.
double NiceStep(double span, int max_ticks);

// The multiples of `step` within [lo, hi] (at most 100 of them).
std::vector<double> Ticks(double lo, double hi, double step);

// A tick label with as many decimals as the step needs ("0.25" is not a
// possible step, so one decimal per power of ten below 1 is enough).
std::string FormatTick(double value, double step);

// One axis: the data range [lo, hi] and its tick step.
struct Axis {
  double lo = 0.0;
  double hi = 1.0;
  double step = 0.2;
};

// An axis for data in [lo, hi]: with `expand`, widened to whole steps (charts
// of values); without, exactly [lo, hi] (image coordinates, colour bars). An
// empty or single-valued range is widened so it has a size.
Axis MakeAxis(double lo, double hi, int max_ticks, bool expand);

// A plot area on a canvas with its axes; maps data to canvas pixels.
struct Frame {
  cv::Rect rect;
  Axis x;
  Axis y;
  bool y_down = false;  // y grows downwards (image coordinates)

  double U(double value) const {
    return rect.x + (value - x.lo) / (x.hi - x.lo) * rect.width;
  }
  double V(double value) const {
    const double t = (value - y.lo) / (y.hi - y.lo) * rect.height;
    return y_down ? rect.y + t : rect.y + rect.height - t;
  }
  cv::Point2d ToCanvas(double xv, double yv) const { return {U(xv), V(yv)}; }
};

// A white kChartWidth x kChartHeight BGR canvas.
cv::Mat WhiteChart();

// The chart title at the top left, shortened to fit the chart.
void DrawTitle(cv::Mat* canvas, const std::string& title);

// Light grid lines at the ticks, drawn under the data.
void DrawGrid(cv::Mat* canvas, const Frame& frame, bool x_grid, bool y_grid);

// The frame, tick marks and labels, and axis labels, drawn over the data. The
// y label is vertical, left of the widest tick label.
void DrawFrame(cv::Mat* canvas,
               const Frame& frame,
               const std::string& x_label,
               const std::string& y_label,
               bool x_ticks,
               int x_label_dy = 40);

// Runs `draw`, returning a white chart with a note if OpenCV (or the standard
// library) throws, so no plot ever costs a report.
template <typename Draw>
cv::Mat Guarded(const char* what, const std::string& title, Draw draw) {
  try {
    cv::Mat result = draw();
    if (result.type() == CV_8UC3 && !result.empty()) return result;
    LOG(WARNING) << what << ": unexpected image type " << result.type();
  } catch (const std::exception& e) {
    LOG(WARNING) << what << " failed: " << e.what();
  } catch (...) {
    LOG(WARNING) << what << " failed";
  }
  try {
    cv::Mat chart = WhiteChart();
    DrawTitle(&chart, title);
    PutText(&chart,
            "(the plot could not be drawn)",
            cv::Point(kChartWidth / 2, kChartHeight / 2),
            Align::kCenter);
    return chart;
  } catch (...) {
    return cv::Mat();
  }
}

// An orthographic view: picture right, picture up and towards the viewer.
struct View3d {
  Eigen::Vector3d right;
  Eigen::Vector3d up;
  Eigen::Vector3d toward_viewer;
  std::string caption;
  std::string short_caption;  // when `caption` does not fit
};

// Picture coordinates (px, y down) of a world point in a view; kept within
// +-1e6 px so OpenCV's fixed-point coordinates cannot overflow.
struct Projector {
  const View3d* view = nullptr;
  cv::Point2d centre_px;
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double px_per_m = 1.0;

  Eigen::Vector2d Plane(const Eigen::Vector3d& p) const {
    return {p.dot(view->right), p.dot(view->up)};
  }
  cv::Point2d operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector2d q = (Plane(p) - centre_m) * px_per_m;
    return {std::clamp(centre_px.x + q.x(), -1e6, 1e6),
            std::clamp(centre_px.y - q.y(), -1e6, 1e6)};
  }
};

// Fits the views of a 3-D picture to the same points: sets each of the
// `num_views` projectors' centre_m to the centre of the points' bounding box in
// its view plane (zero when there are no points or the box is not finite), and
// returns the one scale (px per m) at which every view's box, its extent times
// `margin`, fits in area_width x area_height px. Extents up to min_extent_m do
// not limit the scale; when nothing does, min(area) / kDefaultExtent.
// `for_each_point(visit)` calls visit(const Eigen::Vector3d&) for every point,
// in the views' world frame (m). The projectors' `view` must be set.
template <typename ForEachPoint>
double FitProjectors(const ForEachPoint& for_each_point,
                     double area_width,
                     double area_height,
                     double margin,
                     double min_extent_m,
                     int num_views,
                     Projector* projectors) {
  double px_per_m = std::numeric_limits<double>::infinity();
  for (int v = 0; v < num_views; ++v) {
    Projector& p = projectors[v];
    Eigen::Vector2d lo =
        Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    bool any = false;
    for_each_point([&](const Eigen::Vector3d& point) {
      const Eigen::Vector2d q = p.Plane(point);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
      any = true;
    });
    if (!any) lo = hi = Eigen::Vector2d::Zero();
    p.centre_m = 0.5 * (lo + hi);
    const Eigen::Vector2d extent = hi - lo;
    if (!p.centre_m.allFinite() || !extent.allFinite()) {
      p.centre_m.setZero();
      continue;
    }
    if (extent.x() > min_extent_m) {
      px_per_m = std::min(px_per_m, area_width / (margin * extent.x()));
    }
    if (extent.y() > min_extent_m) {
      px_per_m = std::min(px_per_m, area_height / (margin * extent.y()));
    }
  }
  if (!std::isfinite(px_per_m) || !(px_per_m > 0.0)) {
    px_per_m = std::min(area_width, area_height) / kDefaultExtent;
  }
  return px_per_m;
}

// The caption of `view` that fits `max_width` px at kTextScale: `caption`, or
// `short_caption` when it is wider.
const std::string& FittingCaption(const View3d& view, int max_width);

// A dashed line (7 px on, 5 px off; solid when very long or degenerate).
void DashedLine(cv::Mat* canvas,
                const cv::Point2d& a,
                const cv::Point2d& b,
                const cv::Scalar& colour,
                int thickness);

// The round length (1, 2 or 5 times a power of ten, metres) closest below
// `max_px` on the picture, and its label in mm or m.
std::pair<double, std::string> ScaleBarLength(double px_per_m, double max_px);

// The scale bar of the 3-D pictures: a bar from `left` to `right` at height
// `y` (px), a short tick at each end, and `label` right-aligned 8 px left of
// the bar.
void DrawScaleBar(cv::Mat* canvas,
                  double left,
                  double right,
                  int y,
                  const std::string& label);

}  // namespace plot_internal
}  // namespace calib
