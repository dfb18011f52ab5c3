// The drawing primitives, axes and labels shared by the plots
// (plot_canvas.h), and EncodePng.

#include "core/report/plot_canvas.h"

#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

namespace calib {
namespace plot_internal {

cv::Point Fixed(const cv::Point2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x * kShiftScale)),
                   static_cast<int>(std::lround(p.y * kShiftScale)));
}

void Line(cv::Mat* canvas,
          const cv::Point2d& a,
          const cv::Point2d& b,
          const cv::Scalar& colour,
          int thickness) {
  cv::line(*canvas, Fixed(a), Fixed(b), colour, thickness, cv::LINE_AA, kShift);
}

void Circle(cv::Mat* canvas,
            const cv::Point2d& centre,
            double radius,
            const cv::Scalar& colour,
            int thickness) {
  cv::circle(*canvas,
             Fixed(centre),
             static_cast<int>(std::lround(radius * kShiftScale)),
             colour,
             thickness,
             cv::LINE_AA,
             kShift);
}

namespace {

// The left end of a text `width` px wide whose `align` end is at `anchor_x`.
int LeftEdge(int anchor_x, int width, Align align) {
  if (align == Align::kCenter) return anchor_x - width / 2;
  if (align == Align::kRight) return anchor_x - width;
  return anchor_x;
}

}  // namespace

cv::Size TextSize(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, 1, &baseline);
}

// Writes `text` with its capital letters vertically centred on `anchor.y` and
// its left end, centre or right end at `anchor.x`.
void PutText(cv::Mat* canvas,
             const std::string& text,
             const cv::Point& anchor,
             Align align,
             double scale,
             const cv::Scalar& colour) {
  const cv::Size size = TextSize(text, scale);
  const int x = LeftEdge(anchor.x, size.width, align);
  cv::putText(*canvas,
              text,
              cv::Point(x, anchor.y + size.height / 2),
              kFont,
              scale,
              colour,
              1,
              cv::LINE_AA);
}

void PutCentredText(cv::Mat* canvas,
                    const std::string& text,
                    const cv::Rect& rect) {
  PutText(canvas,
          text,
          cv::Point(rect.x + rect.width / 2, rect.y + rect.height / 2),
          Align::kCenter);
}

// As PutText, on a white box with a 2 px margin (labels drawn over data).
void PutBoxedText(cv::Mat* canvas,
                  const std::string& text,
                  const cv::Point& anchor,
                  Align align,
                  double scale,
                  const cv::Scalar& colour) {
  const cv::Size size = TextSize(text, scale);
  const int x = LeftEdge(anchor.x, size.width, align);
  cv::rectangle(*canvas,
                cv::Rect(x - 3,
                         anchor.y - size.height / 2 - 4,
                         size.width + 6,
                         size.height + 8),
                kWhite,
                cv::FILLED);
  PutText(canvas, text, anchor, align, scale, colour);
}

// Writes `text` turned 90 degrees counter-clockwise (read bottom to top),
// centred on `centre`, or with its end (the top) at `centre.y` when
// `top_aligned`. OpenCV cannot rotate text, so it is drawn on a white patch,
// rotated, and blended in by taking the darker pixel (the text is dark).
void PutVerticalText(cv::Mat* canvas,
                     const std::string& text,
                     const cv::Point& centre,
                     bool top_aligned,
                     double scale) {
  if (text.empty()) return;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat patch(size.height + baseline + 4, size.width + 4, CV_8UC3, kWhite);
  cv::putText(patch,
              text,
              cv::Point(2, size.height + 2),
              kFont,
              scale,
              kTextColour,
              1,
              cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(patch, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x = centre.x - rotated.cols / 2;
  const int y = top_aligned ? centre.y : centre.y - rotated.rows / 2;
  const cv::Rect target = cv::Rect(x, y, rotated.cols, rotated.rows) &
                          cv::Rect(0, 0, canvas->cols, canvas->rows);
  if (target.empty()) return;
  cv::Mat destination = (*canvas)(target);
  cv::min(destination,
          rotated(cv::Rect(
              target.x - x, target.y - y, target.width, target.height)),
          destination);
}

// `text` shortened to at most `max_chars` characters, ending in "..".
std::string Shorten(const std::string& text, size_t max_chars) {
  if (text.size() <= max_chars || max_chars < 3) return text;
  return text.substr(0, max_chars - 2) + "..";
}

// `text` shortened (Shorten) until it is at most `max_width` px wide.
std::string FitText(const std::string& text, double scale, int max_width) {
  std::string fitted = text;
  for (size_t chars = text.size();
       chars > 3 && TextSize(fitted, scale).width > max_width;
       --chars) {
    fitted = Shorten(text, chars - 1);
  }
  return fitted;
}

// A value for a label: 3 significant digits, no exponent for ordinary sizes.
std::string FormatValue(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

// The "nice number" step for about `max_ticks` ticks over `span`: 1, 2 or 5
// times a power of ten, at least span / max_ticks.
double NiceStep(double span, int max_ticks) {
  if (!std::isfinite(span) || span <= 0.0) return 1.0;
  const double raw = span / std::max(1, max_ticks);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double normalized = raw / magnitude;
  const double nice = normalized <= 1.0   ? 1.0
                      : normalized <= 2.0 ? 2.0
                      : normalized <= 5.0 ? 5.0
                                          : 10.0;
  return nice * magnitude;
}

// The multiples of `step` within [lo, hi] (at most 100 of them).
std::vector<double> Ticks(double lo, double hi, double step) {
  std::vector<double> ticks;
  if (!(step > 0.0) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double tolerance = step * 1e-6;
  for (double k = std::ceil((lo - tolerance) / step);
       k * step <= hi + tolerance && ticks.size() < 100;
       k += 1.0) {
    ticks.push_back(std::abs(k) < 0.5 ? 0.0 : k * step);
  }
  return ticks;
}

// A tick label with as many decimals as the step needs ("0.25" is not a
// possible step, so one decimal per power of ten below 1 is enough).
std::string FormatTick(double value, double step) {
  const int decimals =
      std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 10);
  if (std::abs(value) < step * 1e-6) value = 0.0;  // no "-0.0"
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

// An axis for data in [lo, hi]: with `expand`, widened to whole steps (charts
// of values); without, exactly [lo, hi] (image coordinates, colour bars). An
// empty or single-valued range is widened so it has a size.
Axis MakeAxis(double lo, double hi, int max_ticks, bool expand) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) {
    lo = 0.0;
    hi = 1.0;
  }
  if (hi - lo <= std::max(std::abs(hi), std::abs(lo)) * 1e-12) {
    const double pad = lo == 0.0 ? 1.0 : std::abs(lo) * 0.1;
    lo -= lo == 0.0 ? 0.0 : pad;
    hi += pad;
  }
  Axis axis;
  axis.step = NiceStep(hi - lo, max_ticks);
  axis.lo = expand ? std::floor(lo / axis.step + 1e-9) * axis.step : lo;
  axis.hi = expand ? std::ceil(hi / axis.step - 1e-9) * axis.step : hi;
  return axis;
}

cv::Mat WhiteChart() {
  return cv::Mat(kChartHeight, kChartWidth, CV_8UC3, kWhite);
}

void DrawTitle(cv::Mat* canvas, const std::string& title) {
  PutText(canvas,
          FitText(title, kTitleScale, kChartWidth - 32),
          cv::Point(16, 24),
          Align::kLeft,
          kTitleScale,
          cv::Scalar(0, 0, 0));
}

// Light grid lines at the ticks, drawn under the data.
void DrawGrid(cv::Mat* canvas, const Frame& frame, bool x_grid, bool y_grid) {
  if (x_grid) {
    for (double t : Ticks(frame.x.lo, frame.x.hi, frame.x.step)) {
      Line(canvas,
           {frame.U(t), static_cast<double>(frame.rect.y)},
           {frame.U(t), static_cast<double>(frame.rect.br().y)},
           kGridColour);
    }
  }
  if (y_grid) {
    for (double t : Ticks(frame.y.lo, frame.y.hi, frame.y.step)) {
      Line(canvas,
           {static_cast<double>(frame.rect.x), frame.V(t)},
           {static_cast<double>(frame.rect.br().x), frame.V(t)},
           kGridColour);
    }
  }
}

// The frame, tick marks and labels, and axis labels, drawn over the data. The
// y label is vertical, left of the widest tick label.
void DrawFrame(cv::Mat* canvas,
               const Frame& frame,
               const std::string& x_label,
               const std::string& y_label,
               bool x_ticks,
               int x_label_dy) {
  const cv::Rect& r = frame.rect;
  cv::rectangle(*canvas, r.tl(), r.br(), kAxisColour, 1, cv::LINE_AA);
  if (x_ticks) {
    for (double t : Ticks(frame.x.lo, frame.x.hi, frame.x.step)) {
      const double u = frame.U(t);
      Line(canvas, {u, double(r.br().y)}, {u, r.br().y + 5.0}, kAxisColour);
      PutText(canvas,
              FormatTick(t, frame.x.step),
              cv::Point(static_cast<int>(std::lround(u)), r.br().y + 16),
              Align::kCenter);
    }
  }
  if (!x_label.empty()) {
    PutText(canvas,
            x_label,
            cv::Point(r.x + r.width / 2, r.br().y + x_label_dy),
            Align::kCenter);
  }
  int widest = 0;
  for (double t : Ticks(frame.y.lo, frame.y.hi, frame.y.step)) {
    const double v = frame.V(t);
    const std::string label = FormatTick(t, frame.y.step);
    widest = std::max(widest, TextSize(label, kTextScale).width);
    Line(canvas, {double(r.x), v}, {r.x - 5.0, v}, kAxisColour);
    PutText(canvas,
            label,
            cv::Point(r.x - 8, static_cast<int>(std::lround(v))),
            Align::kRight);
  }
  PutVerticalText(
      canvas,
      y_label,
      cv::Point(std::max(10, r.x - 8 - widest - 14), r.y + r.height / 2),
      false);
}

void DashedLine(cv::Mat* canvas,
                const cv::Point2d& a,
                const cv::Point2d& b,
                const cv::Scalar& colour,
                int thickness) {
  const cv::Point2d d = b - a;
  const double length = std::hypot(d.x, d.y);
  if (!(length > 0.0) || length > 1e5) {
    Line(canvas, a, b, colour, thickness);
    return;
  }
  // 7 px on, 5 px off.
  for (double s = 0.0; s < length; s += 12.0) {
    const double e = std::min(s + 7.0, length);
    Line(canvas, a + d * (s / length), a + d * (e / length), colour, thickness);
  }
}

// The round length (1, 2 or 5 times a power of ten, metres) closest below
// `max_px` on the picture, and its label in mm or m.
const std::string& FittingCaption(const View3d& view, int max_width) {
  return TextSize(view.caption, kTextScale).width <= max_width
             ? view.caption
             : view.short_caption;
}

std::pair<double, std::string> ScaleBarLength(double px_per_m, double max_px) {
  const double max_m = max_px / px_per_m;
  const double magnitude = std::pow(10.0, std::floor(std::log10(max_m)));
  double length = magnitude;
  for (double f : {2.0, 5.0}) {
    if (f * magnitude <= max_m) length = f * magnitude;
  }
  char buffer[64];
  if (length < 0.9999) {
    std::snprintf(buffer, sizeof(buffer), "%g mm", length * 1000.0);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%g m", length);
  }
  return {length, buffer};
}

void DrawScaleBar(cv::Mat* canvas,
                  double left,
                  double right,
                  int y,
                  const std::string& label) {
  Line(canvas, {left, y + 0.0}, {right, y + 0.0}, kTextColour, 2);
  Line(canvas, {left, y - 5.0}, {left, y + 5.0}, kTextColour, 1);
  Line(canvas, {right, y - 5.0}, {right, y + 5.0}, kTextColour, 1);
  PutText(
      canvas, label, cv::Point(static_cast<int>(left) - 8, y), Align::kRight);
}

}  // namespace plot_internal

std::string EncodePng(const cv::Mat& image) {
  if (image.empty()) return std::string();
  try {
    std::vector<uchar> bytes;
    if (!cv::imencode(".png", image, bytes)) return std::string();
    return std::string(bytes.begin(), bytes.end());
  } catch (const std::exception& e) {
    LOG(WARNING) << "EncodePng failed: " << e.what();
    return std::string();
  }
}

}  // namespace calib
