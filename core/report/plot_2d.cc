// The 2-D charts of plots.h: DrawViewResiduals, PlotResidualScatter, PlotBars,
// PlotCoverage and PlotScalarField.

#include "core/report/plot_canvas.h"
#include "core/report/plots.h"

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace calib {

using plot_internal::Align;
using plot_internal::Axis;
using plot_internal::Circle;
using plot_internal::DrawFrame;
using plot_internal::DrawGrid;
using plot_internal::DrawTitle;
using plot_internal::FitText;
using plot_internal::Fixed;
using plot_internal::FormatTick;
using plot_internal::FormatValue;
using plot_internal::Frame;
using plot_internal::Guarded;
using plot_internal::kAxisColour;
using plot_internal::kChartHeight;
using plot_internal::kChartWidth;
using plot_internal::kFont;
using plot_internal::kGridColour;
using plot_internal::kInlierBlue;
using plot_internal::kOutlierRed;
using plot_internal::kPlotBottom;
using plot_internal::kPlotLeft;
using plot_internal::kPlotTop;
using plot_internal::kReferenceColour;
using plot_internal::kShift;
using plot_internal::kSmallTextScale;
using plot_internal::kTextColour;
using plot_internal::kTextScale;
using plot_internal::kTitleScale;
using plot_internal::kWhite;
using plot_internal::Line;
using plot_internal::MakeAxis;
using plot_internal::NiceStep;
using plot_internal::PutBoxedText;
using plot_internal::PutCentredText;
using plot_internal::PutText;
using plot_internal::PutVerticalText;
using plot_internal::Shorten;
using plot_internal::TextSize;
using plot_internal::Ticks;
using plot_internal::WhiteChart;

namespace {

// Pictures of a view are scaled down to at most this many pixels on their
// longer side.
constexpr int kMaxImageSide = 1280;
// A view picture is at least this wide, so its title band has room.
constexpr int kMinViewWidth = 480;
const cv::Scalar kInlierGreen(0, 185, 0);
const cv::Scalar kNanGrey(205, 205, 205);
const cv::Scalar kNanHatch(150, 150, 150);

// OpenCV's viridis as a 256-entry table of BGR colours.
const cv::Mat& Viridis() {
  static const cv::Mat* const table = [] {
    cv::Mat ramp(256, 1, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<uchar>(i) = static_cast<uchar>(i);
    auto* colours = new cv::Mat;
    cv::applyColorMap(ramp, *colours, cv::COLORMAP_VIRIDIS);
    return colours;
  }();
  return *table;
}

// The viridis colour of t in [0, 1] (clamped).
cv::Vec3b ColourAt(double t) {
  const int index =
      static_cast<int>(std::lround(std::clamp(t, 0.0, 1.0) * 255.0));
  return Viridis().at<cv::Vec3b>(index);
}

// A vertical colour bar over `rect` for the values [axis.lo, axis.hi] (high at
// the top), ticks on its right, `label` above it.
void DrawColourBar(cv::Mat* canvas,
                   const cv::Rect& rect,
                   const Axis& axis,
                   const std::string& label) {
  for (int row = 0; row < rect.height; ++row) {
    const cv::Vec3b colour = ColourAt(1.0 - (row + 0.5) / rect.height);
    cv::line(*canvas,
             cv::Point(rect.x, rect.y + row),
             cv::Point(rect.br().x - 1, rect.y + row),
             cv::Scalar(colour[0], colour[1], colour[2]));
  }
  cv::rectangle(*canvas, rect, kAxisColour, 1);
  for (double t : Ticks(axis.lo, axis.hi, axis.step)) {
    const double v =
        rect.br().y - (t - axis.lo) / (axis.hi - axis.lo) * rect.height;
    Line(canvas, {double(rect.br().x), v}, {rect.br().x + 4.0, v}, kAxisColour);
    PutText(canvas,
            FormatTick(t, axis.step),
            cv::Point(rect.br().x + 7, static_cast<int>(std::lround(v))),
            Align::kLeft,
            kSmallTextScale);
  }
  PutText(canvas, label, cv::Point(rect.x, rect.y - 20), Align::kLeft);
}

// Fills the pixels of `mask` (within `rect` of the canvas) with the grey,
// diagonally hatched style of "no value".
void FillHatched(cv::Mat* canvas, const cv::Rect& rect, const cv::Mat& mask) {
  for (int v = 0; v < rect.height; ++v) {
    for (int u = 0; u < rect.width; ++u) {
      if (!mask.empty() && !mask.at<uchar>(v, u)) continue;
      const bool hatch = (u + v) % 8 < 2;
      const cv::Scalar& c = hatch ? kNanHatch : kNanGrey;
      canvas->at<cv::Vec3b>(rect.y + v, rect.x + u) =
          cv::Vec3b(c[0], c[1], c[2]);
    }
  }
}

// A swatch and its text, for legends.
void LegendDot(cv::Mat* canvas,
               const cv::Point& at,
               const cv::Scalar& colour,
               const std::string& text) {
  cv::circle(*canvas, at, 4, colour, cv::FILLED, cv::LINE_AA);
  PutText(canvas, text, cv::Point(at.x + 12, at.y), Align::kLeft);
}

// A small white dot with a dark rim: visible on every viridis colour.
void OverlayDot(cv::Mat* canvas, const cv::Point2d& at) {
  Circle(canvas, at, 2.5, cv::Scalar(40, 40, 40), cv::FILLED);
  Circle(canvas, at, 1.5, kWhite, cv::FILLED);
}

// The plot rectangle for a picture over an image of `width` x `height` px:
// the image's aspect, as large as fits left of the colour bar.
cv::Rect ImageArea(int width, int height) {
  constexpr int kMaxWidth = 540;
  const int max_height = kPlotBottom - kPlotTop;
  double scale = std::min(static_cast<double>(kMaxWidth) / width,
                          static_cast<double>(max_height) / height);
  const int w = std::max(1, static_cast<int>(std::lround(width * scale)));
  const int h = std::max(1, static_cast<int>(std::lround(height * scale)));
  return cv::Rect(kPlotLeft, kPlotTop, w, h);
}

// A frame in image pixel coordinates over `rect`: the image spans
// [-0.5, width - 0.5] (pixel edges), ticks at round pixel numbers.
Frame ImageFrame(const cv::Rect& rect, int width, int height) {
  Frame frame;
  frame.rect = rect;
  frame.y_down = true;
  frame.x = {-0.5, width - 0.5, NiceStep(width, std::max(2, rect.width / 60))};
  frame.y = {
      -0.5, height - 0.5, NiceStep(height, std::max(2, rect.height / 60))};
  return frame;
}

// `image_size` when it is positive and sane, otherwise 640x480 (with a note).
Eigen::Vector2i UsableImageSize(const Eigen::Vector2i& image_size,
                                bool* known) {
  *known = image_size.x() > 0 && image_size.y() > 0 &&
           image_size.x() <= 1 << 16 && image_size.y() <= 1 << 16;
  return *known ? image_size : Eigen::Vector2i(640, 480);
}

bool IsFinite(const Eigen::Vector2d& v) { return v.allFinite(); }

// `image` as 8-bit BGR: gray and BGRA converted, other depths stretched from
// their min..max to 0..255.
cv::Mat ToBgr8(const cv::Mat& image) {
  cv::Mat eight_bit;
  if (image.depth() == CV_8U) {
    eight_bit = image;
  } else {
    cv::Mat finite;
    image.convertTo(finite, CV_32F);
    cv::patchNaNs(finite, 0.0);
    cv::normalize(finite, eight_bit, 0, 255, cv::NORM_MINMAX, CV_8U);
  }
  cv::Mat bgr;
  switch (eight_bit.channels()) {
    case 1:
      cv::cvtColor(eight_bit, bgr, cv::COLOR_GRAY2BGR);
      break;
    case 3:
      bgr = eight_bit.clone();
      break;
    case 4:
      cv::cvtColor(eight_bit, bgr, cv::COLOR_BGRA2BGR);
      break;
    default: {
      cv::Mat first;
      cv::extractChannel(eight_bit, first, 0);
      cv::cvtColor(first, bgr, cv::COLOR_GRAY2BGR);
    }
  }
  return bgr;
}

std::string FormatMagnification(double magnification) {
  char buffer[64];
  if (std::abs(magnification - std::round(magnification)) < 1e-9 &&
      magnification < 1e9) {
    std::snprintf(buffer, sizeof(buffer), "%.0f", magnification);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%.3g", magnification);
  }
  return buffer;
}

}  // namespace

cv::Mat DrawViewResiduals(const cv::Mat& image,
                          const Eigen::Vector2i& image_size,
                          const std::vector<Eigen::Vector2d>& observed,
                          const std::vector<Eigen::Vector2d>& residuals,
                          const std::vector<bool>& outlier,
                          double magnification,
                          const std::string& title) {
  return Guarded("DrawViewResiduals", title, [&]() {
    cv::Mat picture;
    if (image.empty()) {
      bool known = false;
      const Eigen::Vector2i size = UsableImageSize(image_size, &known);
      picture = cv::Mat(size.y(), size.x(), CV_8UC3, kWhite);
    } else {
      picture = ToBgr8(image);
    }
    const double scale = std::min(1.0,
                                  static_cast<double>(kMaxImageSide) /
                                      std::max(picture.cols, picture.rows));
    if (scale < 1.0) {
      cv::Mat small;
      cv::resize(picture, small, cv::Size(), scale, scale, cv::INTER_AREA);
      picture = small;
    }
    // Lightened towards white so green and red marks stand out on dark
    // squares as well as on light ones.
    picture.convertTo(picture, CV_8UC3, 0.8, 0.2 * 255);

    const double mag = std::isfinite(magnification) && magnification > 0.0
                           ? magnification
                           : 1.0;
    const size_t n = std::min(observed.size(), residuals.size());
    for (size_t pass = 0; pass < 2; ++pass) {
      // Inliers first, so outliers are drawn on top.
      for (size_t i = 0; i < observed.size(); ++i) {
        const bool is_outlier = i < outlier.size() && outlier[i];
        if (is_outlier != (pass == 1) || !IsFinite(observed[i])) continue;
        // Pixel centres: x in the image is at (x + 0.5) * scale - 0.5 here.
        const cv::Point2d corner((observed[i].x() + 0.5) * scale - 0.5,
                                 (observed[i].y() + 0.5) * scale - 0.5);
        const cv::Scalar& colour = is_outlier ? kOutlierRed : kInlierGreen;
        Circle(&picture,
               corner,
               is_outlier ? 5.0 : 3.5,
               colour,
               is_outlier ? 2 : 1);
        if (i >= n || !IsFinite(residuals[i])) continue;
        const Eigen::Vector2d d = residuals[i] * mag * scale;
        const double length = d.norm();
        if (!std::isfinite(length) || length < 1.5) continue;
        // Tips of about 6 px whatever the length (arrowedLine's tip is a
        // fraction of it).
        cv::arrowedLine(picture,
                        Fixed(corner),
                        Fixed(corner + cv::Point2d(d.x(), d.y())),
                        colour,
                        is_outlier ? 2 : 1,
                        cv::LINE_AA,
                        kShift,
                        std::min(0.4, 6.0 / length));
      }
    }

    // The band above: title left, legend right (or on a second line when
    // they do not fit side by side).
    const int width = std::max(picture.cols, kMinViewWidth);
    const std::string shown_title = FitText(title, kTitleScale, width - 20);
    const std::string legend = "residuals x" + FormatMagnification(mag);
    const int legend_width = TextSize(legend, kTextScale).width + 190;
    const bool one_line =
        TextSize(shown_title, kTitleScale).width + legend_width + 40 <= width;
    const int band = one_line ? 36 : 62;
    cv::Mat result(picture.rows + band, width, CV_8UC3, kWhite);
    picture.copyTo(result(cv::Rect(0, band, picture.cols, picture.rows)));
    PutText(&result,
            shown_title,
            cv::Point(10, 18),
            Align::kLeft,
            kTitleScale,
            cv::Scalar(0, 0, 0));
    const int legend_y = one_line ? 18 : 46;
    int x = width - legend_width;
    Line(&result,
         {double(x), double(legend_y)},
         {x + 18.0, double(legend_y)},
         kTextColour);
    PutText(&result, legend, cv::Point(x + 24, legend_y), Align::kLeft);
    x += TextSize(legend, kTextScale).width + 40;
    Circle(&result, {x + 4.0, double(legend_y)}, 3.5, kInlierGreen);
    PutText(&result, "inlier", cv::Point(x + 14, legend_y), Align::kLeft);
    x += 70;
    Circle(&result, {x + 4.0, double(legend_y)}, 5.0, kOutlierRed, 2);
    PutText(&result, "outlier", cv::Point(x + 16, legend_y), Align::kLeft);
    cv::line(result,
             cv::Point(0, band - 1),
             cv::Point(width - 1, band - 1),
             kGridColour);
    return result;
  });
}

cv::Mat PlotResidualScatter(const std::vector<Eigen::Vector2d>& residuals,
                            const std::vector<bool>& outlier,
                            double circle_radius_px,
                            const std::string& circle_label,
                            const std::string& title) {
  return Guarded("PlotResidualScatter", title, [&]() {
    cv::Mat chart = WhiteChart();
    DrawTitle(&chart, title);
    auto is_outlier = [&](size_t i) {
      return i < outlier.size() && outlier[i];
    };
    double inlier_extent = 0.0;
    double all_extent = 0.0;
    int inliers = 0;
    int outliers = 0;
    for (size_t i = 0; i < residuals.size(); ++i) {
      if (!IsFinite(residuals[i])) continue;
      const double extent = residuals[i].cwiseAbs().maxCoeff();
      all_extent = std::max(all_extent, extent);
      if (is_outlier(i)) {
        ++outliers;
      } else {
        ++inliers;
        inlier_extent = std::max(inlier_extent, extent);
      }
    }
    const bool has_circle =
        std::isfinite(circle_radius_px) && circle_radius_px > 0.0;
    double extent = inliers > 0 ? inlier_extent : all_extent;
    if (has_circle) extent = std::max(extent, circle_radius_px);
    if (!(extent > 0.0)) extent = 1.0;
    // Symmetric axes with a little room beyond the farthest point.
    const double step = NiceStep(2.2 * extent, 8);
    const double range = std::ceil(1.1 * extent / step - 1e-9) * step;

    Frame frame;
    const int side = kPlotBottom - kPlotTop;
    frame.rect = cv::Rect(kPlotLeft, kPlotTop, side, side);
    frame.x = {-range, range, step};
    frame.y = {-range, range, step};
    frame.y_down = true;
    DrawGrid(&chart, frame, true, true);
    Line(&chart,
         frame.ToCanvas(-range, 0),
         frame.ToCanvas(range, 0),
         cv::Scalar(160, 160, 160));
    Line(&chart,
         frame.ToCanvas(0, -range),
         frame.ToCanvas(0, range),
         cv::Scalar(160, 160, 160));
    const double px_per_unit = frame.rect.width / (2.0 * range);
    if (has_circle) {
      Circle(&chart,
             frame.ToCanvas(0, 0),
             circle_radius_px * px_per_unit,
             cv::Scalar(60, 60, 60));
    }

    bool clipped = false;
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t i = 0; i < residuals.size(); ++i) {
        if (!IsFinite(residuals[i]) || is_outlier(i) != (pass == 1)) continue;
        const Eigen::Vector2d& r = residuals[i];
        const cv::Scalar& colour = pass == 1 ? kOutlierRed : kInlierBlue;
        const double far = r.cwiseAbs().maxCoeff();
        if (far < 0.98 * range) {
          Circle(&chart,
                 frame.ToCanvas(r.x(), r.y()),
                 pass == 1 ? 3.0 : 2.2,
                 colour,
                 cv::FILLED);
          continue;
        }
        // Beyond the axes: a triangle with its tip on the border, pointing
        // the residual's way.
        clipped = true;
        const Eigen::Vector2d direction = r / r.norm();
        const Eigen::Vector2d tip_value = r * (range / far);
        const cv::Point2d tip = frame.ToCanvas(tip_value.x(), tip_value.y());
        const cv::Point2d back(-direction.x() * 11.0, -direction.y() * 11.0);
        const cv::Point2d across(-direction.y() * 5.0, direction.x() * 5.0);
        const std::vector<cv::Point> triangle = {
            Fixed(tip), Fixed(tip + back + across), Fixed(tip + back - across)};
        cv::fillConvexPoly(chart, triangle, colour, cv::LINE_AA, kShift);
      }
    }
    if (has_circle && !circle_label.empty()) {
      // Label the circle where it crosses the upper-right diagonal.
      const double a = circle_radius_px * px_per_unit / std::sqrt(2.0);
      const cv::Point2d at = frame.ToCanvas(0, 0) + cv::Point2d(a + 4, -a - 8);
      const std::string text = Shorten(circle_label, 30);
      const bool fits =
          at.x + TextSize(text, kSmallTextScale).width < frame.rect.br().x - 4;
      PutBoxedText(&chart,
                   text,
                   cv::Point(static_cast<int>(at.x), static_cast<int>(at.y)),
                   fits ? Align::kLeft : Align::kRight);
    }
    DrawFrame(&chart, frame, "dx (px)", "dy (px, down)", true);

    // Legend right of the square.
    const int legend_x = frame.rect.br().x + 36;
    int y = kPlotTop + 12;
    LegendDot(&chart,
              cv::Point(legend_x, y),
              kInlierBlue,
              "inliers: " + std::to_string(inliers));
    y += 26;
    LegendDot(&chart,
              cv::Point(legend_x, y),
              kOutlierRed,
              "outliers: " + std::to_string(outliers));
    if (has_circle) {
      y += 26;
      cv::circle(chart,
                 cv::Point(legend_x, y),
                 6,
                 cv::Scalar(60, 60, 60),
                 1,
                 cv::LINE_AA);
      PutText(&chart,
              Shorten(circle_label, 26) + " (" + FormatValue(circle_radius_px) +
                  " px)",
              cv::Point(legend_x + 12, y),
              Align::kLeft);
    }
    if (clipped) {
      y += 26;
      const std::vector<cv::Point> triangle = {cv::Point(legend_x + 5, y),
                                               cv::Point(legend_x - 5, y - 5),
                                               cv::Point(legend_x - 5, y + 5)};
      cv::fillConvexPoly(chart, triangle, kOutlierRed, cv::LINE_AA);
      PutText(
          &chart, "beyond the axes", cv::Point(legend_x + 12, y), Align::kLeft);
    }
    if (inliers + outliers == 0) {
      PutBoxedText(&chart,
                   "no residuals",
                   frame.ToCanvas(0, 0),
                   Align::kCenter,
                   kTextScale);
    }
    return chart;
  });
}

cv::Mat PlotBars(const std::vector<std::string>& labels,
                 const std::vector<double>& values,
                 const std::string& value_unit,
                 std::optional<double> reference,
                 const std::string& reference_label,
                 std::optional<double> highlight_above,
                 const std::string& title) {
  return Guarded("PlotBars", title, [&]() {
    cv::Mat chart = WhiteChart();
    DrawTitle(&chart, title);
    const size_t n = std::max(labels.size(), values.size());
    const bool has_reference =
        reference.has_value() && std::isfinite(*reference);
    const bool has_highlight =
        highlight_above.has_value() && std::isfinite(*highlight_above);
    double lo = 0.0;
    double hi = 0.0;
    for (double v : values) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (has_reference) {
      lo = std::min(lo, *reference);
      hi = std::max(hi, *reference);
    }

    // How the labels go under the bars: written across when they fit,
    // rotated (cut to 16 characters) when a bar is still at least a line of
    // text wide, otherwise indices at round steps.
    constexpr int kPlotRight = kChartWidth - 30;
    const int plot_width = kPlotRight - kPlotLeft;
    const double slot =
        n > 0 ? static_cast<double>(plot_width) / n : plot_width;
    int widest_label = 0;
    int widest_rotated = 0;
    for (const std::string& label : labels) {
      widest_label =
          std::max(widest_label, TextSize(label, kSmallTextScale).width);
      widest_rotated = std::max(
          widest_rotated, TextSize(Shorten(label, 16), kSmallTextScale).width);
    }
    enum class LabelMode { kAcross, kRotated, kIndices };
    const LabelMode mode = widest_label + 6 <= slot ? LabelMode::kAcross
                           : slot >= 14.0           ? LabelMode::kRotated
                                                    : LabelMode::kIndices;
    const int bottom = mode == LabelMode::kRotated
                           ? kChartHeight - 26 - widest_rotated - 12
                           : kPlotBottom;

    Frame frame;
    frame.rect = cv::Rect(kPlotLeft, kPlotTop, plot_width, bottom - kPlotTop);
    frame.x = {0.0, static_cast<double>(std::max<size_t>(n, 1)), 1.0};
    frame.y = MakeAxis(lo, hi, std::max(2, frame.rect.height / 50), true);
    DrawGrid(&chart, frame, false, true);

    const double bar_width = std::max(1.0, slot * 0.7);
    const bool value_labels =
        n > 0 && n <= 30 &&
        slot >= TextSize("0.000", kSmallTextScale).width + 4;
    std::vector<std::pair<std::string, cv::Point>> value_texts;
    for (size_t i = 0; i < values.size(); ++i) {
      const double v = values[i];
      if (!std::isfinite(v)) continue;
      const bool red = has_highlight && v > *highlight_above;
      const double centre = frame.U(i + 0.5);
      const cv::Point2d top_left(centre - bar_width / 2,
                                 frame.V(std::max(v, 0.0)));
      const cv::Point2d bottom_right(centre + bar_width / 2,
                                     frame.V(std::min(v, 0.0)));
      cv::rectangle(chart,
                    Fixed(top_left),
                    Fixed(bottom_right),
                    red ? kOutlierRed : kInlierBlue,
                    cv::FILLED,
                    cv::LINE_AA,
                    kShift);
      if (value_labels) {
        value_texts.emplace_back(
            FormatValue(v),
            cv::Point(static_cast<int>(centre),
                      static_cast<int>(frame.V(std::max(v, 0.0))) - 10));
      }
    }
    if (lo < 0.0) {
      Line(&chart,
           frame.ToCanvas(0, 0),
           frame.ToCanvas(frame.x.hi, 0),
           kAxisColour);
    }

    // Labels under the bars.
    const int label_y = frame.rect.br().y + 14;
    if (mode == LabelMode::kAcross) {
      for (size_t i = 0; i < labels.size(); ++i) {
        PutText(&chart,
                labels[i],
                cv::Point(static_cast<int>(frame.U(i + 0.5)), label_y),
                Align::kCenter,
                kSmallTextScale);
      }
    } else if (mode == LabelMode::kRotated) {
      for (size_t i = 0; i < labels.size(); ++i) {
        // Right-to-left rotated text: its end (the top) just under the axis.
        int baseline = 0;
        const std::string text = Shorten(labels[i], 16);
        const cv::Size size =
            cv::getTextSize(text, kFont, kSmallTextScale, 1, &baseline);
        PutVerticalText(
            &chart,
            text,
            cv::Point(static_cast<int>(frame.U(i + 0.5)),
                      frame.rect.br().y + 6 + widest_rotated - size.width),
            true,
            kSmallTextScale);
      }
    } else {
      const double step = NiceStep(static_cast<double>(n), plot_width / 50);
      for (double t : Ticks(0.0, n - 1.0, std::max(1.0, step))) {
        const double u = frame.U(t + 0.5);
        Line(&chart,
             {u, double(frame.rect.br().y)},
             {u, frame.rect.br().y + 5.0},
             kAxisColour);
        PutText(&chart,
                FormatTick(t, 1.0),
                cv::Point(static_cast<int>(u), label_y + 2),
                Align::kCenter);
      }
    }

    if (has_reference) {
      // Dashed, 8 px on and 5 off.
      const double v = frame.V(*reference);
      for (double u = frame.rect.x; u < frame.rect.br().x; u += 13.0) {
        Line(&chart,
             {u, v},
             {std::min(u + 8.0, double(frame.rect.br().x)), v},
             kReferenceColour,
             2);
      }
    }
    // Values over bars, on top of the reference line.
    for (const auto& [text, at] : value_texts) {
      PutBoxedText(&chart, text, at, Align::kCenter);
    }
    // The legend row above the plot, right-aligned: the highlight rule, then
    // the reference line to its left.
    int legend_right = kPlotRight;
    if (has_highlight) {
      const std::string text = "above " + FormatValue(*highlight_above) +
                               (value_unit.empty() ? "" : " " + value_unit);
      const int x = legend_right - TextSize(text, kTextScale).width;
      cv::rectangle(
          chart, cv::Rect(x - 18, 36, 12, 12), kOutlierRed, cv::FILLED);
      PutText(&chart, text, cv::Point(x, 42), Align::kLeft);
      legend_right = x - 36;
    }
    if (has_reference) {
      std::string text =
          reference_label.empty() ? "reference" : reference_label;
      text = Shorten(text, 40) + " " + FormatValue(*reference) +
             (value_unit.empty() ? "" : " " + value_unit);
      const int x = legend_right - TextSize(text, kTextScale).width;
      Line(&chart, {x - 30.0, 42.0}, {x - 22.0, 42.0}, kReferenceColour, 2);
      Line(&chart, {x - 17.0, 42.0}, {x - 9.0, 42.0}, kReferenceColour, 2);
      PutText(&chart, text, cv::Point(x, 42), Align::kLeft);
    }
    DrawFrame(&chart,
              frame,
              mode == LabelMode::kIndices ? "index" : "",
              value_unit,
              false);
    if (n == 0) {
      PutCentredText(&chart, "no values", frame.rect);
    }
    return chart;
  });
}

cv::Mat PlotCoverage(const Eigen::Vector2i& image_size,
                     const std::vector<Eigen::Vector2d>& points,
                     int cell_px,
                     const std::string& title) {
  return Guarded("PlotCoverage", title, [&]() {
    cv::Mat chart = WhiteChart();
    DrawTitle(&chart, title);
    bool known = false;
    const Eigen::Vector2i size = UsableImageSize(image_size, &known);
    const int width = size.x();
    const int height = size.y();
    int cell =
        cell_px > 0 ? cell_px : std::max(1, std::min(width, height) / 10);
    while ((width + cell - 1) / cell > 256 ||
           (height + cell - 1) / cell > 256) {
      cell *= 2;
    }
    const int cols = (width + cell - 1) / cell;
    const int rows = (height + cell - 1) / cell;

    // A pixel covers [x - 0.5, x + 0.5): cell j holds pixels j * cell ...
    // (j + 1) * cell - 1.
    cv::Mat counts(rows, cols, CV_32SC1, cv::Scalar(0));
    int counted = 0;
    for (const Eigen::Vector2d& p : points) {
      if (!IsFinite(p) || p.x() < -0.5 || p.y() < -0.5 ||
          p.x() >= width - 0.5 || p.y() >= height - 0.5) {
        continue;
      }
      const int j = std::min(cols - 1, static_cast<int>((p.x() + 0.5) / cell));
      const int i = std::min(rows - 1, static_cast<int>((p.y() + 0.5) / cell));
      ++counts.at<int>(i, j);
      ++counted;
    }
    double max_count = 0.0;
    cv::minMaxLoc(counts, nullptr, &max_count);
    const int covered = cv::countNonZero(counts);

    const cv::Rect area = ImageArea(width, height);
    const Frame frame = ImageFrame(area, width, height);
    // Colours from 1 point (dark) to the largest count (yellow).
    const Axis bar_axis = {
        1.0,
        std::max(2.0, max_count),
        std::max(1.0, NiceStep(std::max(2.0, max_count) - 1.0, 6))};
    const double u_per_px = static_cast<double>(area.width) / width;
    const double v_per_px = static_cast<double>(area.height) / height;
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        const int count = counts.at<int>(i, j);
        if (count == 0) continue;
        const cv::Vec3b c =
            ColourAt((count - bar_axis.lo) / (bar_axis.hi - bar_axis.lo));
        const int u0 =
            area.x + static_cast<int>(std::lround(j * cell * u_per_px));
        const int u1 =
            area.x + static_cast<int>(std::lround(
                         std::min(width, (j + 1) * cell) * u_per_px));
        const int v0 =
            area.y + static_cast<int>(std::lround(i * cell * v_per_px));
        const int v1 =
            area.y + static_cast<int>(std::lround(
                         std::min(height, (i + 1) * cell) * v_per_px));
        cv::rectangle(chart,
                      cv::Point(u0, v0),
                      cv::Point(std::max(u0, u1 - 1), std::max(v0, v1 - 1)),
                      cv::Scalar(c[0], c[1], c[2]),
                      cv::FILLED);
      }
    }
    // The cell grid, where the cells are large enough on screen.
    if (cell * std::min(u_per_px, v_per_px) >= 6.0) {
      for (int j = 1; j < cols; ++j) {
        const int u =
            area.x + static_cast<int>(std::lround(j * cell * u_per_px));
        cv::line(chart,
                 cv::Point(u, area.y),
                 cv::Point(u, area.br().y - 1),
                 kGridColour);
      }
      for (int i = 1; i < rows; ++i) {
        const int v =
            area.y + static_cast<int>(std::lround(i * cell * v_per_px));
        cv::line(chart,
                 cv::Point(area.x, v),
                 cv::Point(area.br().x - 1, v),
                 kGridColour);
      }
    }
    for (const Eigen::Vector2d& p : points) {
      if (!IsFinite(p)) continue;
      if (p.x() < -0.5 || p.y() < -0.5 || p.x() >= width - 0.5 ||
          p.y() >= height - 0.5) {
        continue;
      }
      OverlayDot(&chart, frame.ToCanvas(p.x(), p.y()));
    }
    DrawFrame(&chart, frame, "x (px)", "y (px)", true);

    const int bar_x = area.br().x + 32;
    const cv::Rect bar(bar_x, kPlotTop + 26, 18, 220);
    DrawColourBar(&chart, bar, bar_axis, "points / cell");
    int y = bar.br().y + 26;
    cv::rectangle(chart, cv::Rect(bar_x, y - 7, 18, 14), kWhite, cv::FILLED);
    cv::rectangle(chart, cv::Rect(bar_x, y - 7, 18, 14), kAxisColour, 1);
    PutText(&chart,
            "0 (empty)",
            cv::Point(bar_x + 26, y),
            Align::kLeft,
            kSmallTextScale);
    y += 30;
    PutText(&chart,
            std::to_string(counted) + " points",
            cv::Point(bar_x, y),
            Align::kLeft,
            kSmallTextScale);
    y += 20;
    PutText(&chart,
            "cells: " + std::to_string(covered) + " of " +
                std::to_string(rows * cols),
            cv::Point(bar_x, y),
            Align::kLeft,
            kSmallTextScale);
    y += 20;
    char buffer[64];
    std::snprintf(buffer,
                  sizeof(buffer),
                  "covered: %.0f%%",
                  100.0 * covered / (rows * cols));
    PutText(&chart, buffer, cv::Point(bar_x, y), Align::kLeft, kSmallTextScale);
    y += 20;
    PutText(&chart,
            "cell " + std::to_string(cell) + " px",
            cv::Point(bar_x, y),
            Align::kLeft,
            kSmallTextScale);
    if (!known) {
      PutBoxedText(&chart,
                   "image size unknown",
                   cv::Point(area.x + area.width / 2, area.y + area.height / 2),
                   Align::kCenter,
                   kTextScale);
    } else if (counted == 0) {
      PutBoxedText(&chart,
                   "no points",
                   cv::Point(area.x + area.width / 2, area.y + area.height / 2),
                   Align::kCenter,
                   kTextScale);
    }
    return chart;
  });
}

cv::Mat PlotScalarField(const Eigen::Vector2i& image_size,
                        const Eigen::MatrixXd& values,
                        const std::string& unit,
                        const std::string& title,
                        const std::string& nan_label,
                        const std::vector<Eigen::Vector2d>& overlay_points) {
  return Guarded("PlotScalarField", title, [&]() {
    cv::Mat chart = WhiteChart();
    DrawTitle(&chart, title);
    bool known = false;
    const Eigen::Vector2i size = UsableImageSize(image_size, &known);
    const int width = size.x();
    const int height = size.y();
    const cv::Rect area = ImageArea(width, height);
    const Frame frame = ImageFrame(area, width, height);
    const Eigen::Index rows = values.rows();
    const Eigen::Index cols = values.cols();

    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    bool any_nan = false;
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (Eigen::Index j = 0; j < cols; ++j) {
        const double v = values(i, j);
        if (std::isfinite(v)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        } else {
          any_nan = true;
        }
      }
    }
    const bool has_data = lo <= hi;

    // The field on the plot area's pixels: bilinear between the samples
    // around each pixel, over its finite ones; NaN where the nearest sample
    // is not finite, so a NaN region has the shape of its samples' cells.
    cv::Mat field(area.height,
                  area.width,
                  CV_64FC1,
                  cv::Scalar(std::numeric_limits<double>::quiet_NaN()));
    if (has_data) {
      // The samples around plot pixel `p` of `area_px` along an image axis of
      // `image_px` pixels and `samples` samples: the lower and upper sample
      // indices and the fraction between them.
      const auto around = [](int p,
                             int area_px,
                             int image_px,
                             Eigen::Index samples,
                             Eigen::Index* lower,
                             Eigen::Index* upper) {
        const double x = std::clamp(
            (p + 0.5) * image_px / area_px - 0.5, 0.0, image_px - 1.0);
        const double g = samples > 1 && image_px > 1
                             ? x * (samples - 1) / (image_px - 1)
                             : 0.0;
        *lower = static_cast<Eigen::Index>(std::floor(g));
        *upper = std::min<Eigen::Index>(*lower + 1, samples - 1);
        return g - *lower;
      };
      for (int v = 0; v < area.height; ++v) {
        Eigen::Index i0, i1;
        const double fy = around(v, area.height, height, rows, &i0, &i1);
        for (int u = 0; u < area.width; ++u) {
          Eigen::Index j0, j1;
          const double fx = around(u, area.width, width, cols, &j0, &j1);
          const double nearest = values(fy < 0.5 ? i0 : i1, fx < 0.5 ? j0 : j1);
          if (!std::isfinite(nearest)) continue;
          const double corner_values[4] = {
              values(i0, j0), values(i0, j1), values(i1, j0), values(i1, j1)};
          const double weights[4] = {
              (1 - fy) * (1 - fx), (1 - fy) * fx, fy * (1 - fx), fy * fx};
          double sum = 0.0;
          double weight = 0.0;
          for (int k = 0; k < 4; ++k) {
            if (!std::isfinite(corner_values[k])) continue;
            sum += weights[k] * corner_values[k];
            weight += weights[k];
          }
          if (weight > 0.0) field.at<double>(v, u) = sum / weight;
        }
      }
    }

    const Axis colour_axis = MakeAxis(lo, hi, 6, false);
    const double span = colour_axis.hi - colour_axis.lo;
    cv::Mat nan_mask(area.height, area.width, CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < area.height; ++v) {
      for (int u = 0; u < area.width; ++u) {
        const double value = field.at<double>(v, u);
        if (std::isnan(value)) {
          nan_mask.at<uchar>(v, u) = 255;
          continue;
        }
        chart.at<cv::Vec3b>(area.y + v, area.x + u) =
            ColourAt((value - colour_axis.lo) / span);
      }
    }
    if (has_data) FillHatched(&chart, area, nan_mask);

    // Contours at round levels strictly inside the range: the boundary of
    // "field >= level", without the parts along the plot border or next to
    // a NaN pixel (those are not level lines). White under black, so they
    // show on dark and light colours.
    if (has_data && span > 0.0) {
      const double step = NiceStep(hi - lo, 6);
      cv::Mat finite_mask = ~nan_mask;
      cv::Mat near_nan;
      cv::dilate(nan_mask, near_nan, cv::Mat::ones(3, 3, CV_8UC1));
      for (double level : Ticks(lo, hi, step)) {
        if (level <= lo + step * 1e-3 || level >= hi - step * 1e-3) continue;
        cv::Mat above = (field >= level) & finite_mask;
        std::vector<std::vector<cv::Point>> contours;
        cv::findContours(above, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
        std::vector<std::vector<cv::Point>> runs;
        for (const auto& contour : contours) {
          std::vector<cv::Point> run;
          for (const cv::Point& p : contour) {
            const bool inside = p.x > 0 && p.y > 0 && p.x < area.width - 1 &&
                                p.y < area.height - 1 && !near_nan.at<uchar>(p);
            if (inside) {
              run.push_back(p + area.tl());
            } else if (!run.empty()) {
              runs.push_back(std::move(run));
              run.clear();
            }
          }
          if (!run.empty()) runs.push_back(std::move(run));
        }
        const std::vector<cv::Point>* longest = nullptr;
        for (const auto& run : runs) {
          if (run.size() < 3) continue;
          cv::polylines(chart, run, false, kWhite, 3, cv::LINE_AA);
          cv::polylines(
              chart, run, false, cv::Scalar(25, 25, 25), 1, cv::LINE_AA);
          if (longest == nullptr || run.size() > longest->size())
            longest = &run;
        }
        if (longest != nullptr && longest->size() >= 30) {
          // At the middle of the longest piece, kept inside the plot.
          const std::string text = FormatTick(level, step);
          const cv::Size size = TextSize(text, kSmallTextScale);
          cv::Point at = (*longest)[longest->size() / 2];
          at.x = std::clamp(at.x,
                            area.x + size.width / 2 + 4,
                            std::max(area.x, area.br().x - size.width / 2 - 4));
          at.y =
              std::clamp(at.y,
                         area.y + size.height / 2 + 5,
                         std::max(area.y, area.br().y - size.height / 2 - 5));
          PutBoxedText(&chart, text, at, Align::kCenter);
        }
      }
    }
    for (const Eigen::Vector2d& p : overlay_points) {
      if (!IsFinite(p) || p.x() < -0.5 || p.y() < -0.5 || p.x() > width - 0.5 ||
          p.y() > height - 0.5) {
        continue;
      }
      OverlayDot(&chart, frame.ToCanvas(p.x(), p.y()));
    }
    DrawFrame(&chart, frame, "x (px)", "y (px)", true);

    const int bar_x = area.br().x + 32;
    const cv::Rect bar(bar_x, kPlotTop + 26, 18, 220);
    if (has_data) {
      DrawColourBar(&chart, bar, colour_axis, unit);
    } else {
      PutBoxedText(&chart,
                   known ? "no values" : "image size unknown",
                   cv::Point(area.x + area.width / 2, area.y + area.height / 2),
                   Align::kCenter,
                   kTextScale);
    }
    if (any_nan && has_data) {
      const int y = bar.br().y + 26;
      FillHatched(&chart, cv::Rect(bar_x, y - 8, 18, 16), cv::Mat());
      cv::rectangle(chart, cv::Rect(bar_x, y - 8, 18, 16), kAxisColour, 1);
      // Right of the swatch when it fits, else on the line below.
      const std::string text =
          Shorten(nan_label.empty() ? "not invertible" : nan_label, 18);
      const bool fits =
          bar_x + 26 + TextSize(text, kSmallTextScale).width < kChartWidth - 4;
      PutText(&chart,
              text,
              fits ? cv::Point(bar_x + 26, y) : cv::Point(bar_x - 8, y + 22),
              Align::kLeft,
              kSmallTextScale);
    }
    return chart;
  });
}

}  // namespace calib
