#include "core/report/plots.h"

#include "core/geometry/point_cloud.h"

#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace calib {
namespace {

constexpr int kChartWidth = 800;
constexpr int kChartHeight = 500;
// Pictures of a view are scaled down to at most this many pixels on their
// longer side.
constexpr int kMaxImageSide = 1280;
// A view picture is at least this wide, so its title band has room.
constexpr int kMinViewWidth = 480;

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.5;
constexpr double kSmallTextScale = 0.45;
constexpr double kTitleScale = 0.65;

// Chart frame margins (the right margin depends on the chart).
constexpr int kPlotLeft = 84;
constexpr int kPlotTop = 58;
constexpr int kPlotBottom = 436;  // leaves room for tick labels and x label

// Fractional bits of the coordinates given to OpenCV's drawing functions, so
// anti-aliased lines and circles sit at sub-pixel positions.
constexpr int kShift = 4;
constexpr double kShiftScale = 1 << kShift;

const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kTextColour(30, 30, 30);
const cv::Scalar kAxisColour(70, 70, 70);
const cv::Scalar kGridColour(228, 228, 228);
const cv::Scalar kInlierBlue(190, 110, 30);
const cv::Scalar kOutlierRed(30, 30, 215);
const cv::Scalar kInlierGreen(0, 185, 0);
const cv::Scalar kReferenceColour(0, 120, 235);
const cv::Scalar kNanGrey(205, 205, 205);
const cv::Scalar kNanHatch(150, 150, 150);

enum class Align { kLeft, kCenter, kRight };

cv::Point Fixed(const cv::Point2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x * kShiftScale)),
                   static_cast<int>(std::lround(p.y * kShiftScale)));
}

void Line(cv::Mat* canvas,
          const cv::Point2d& a,
          const cv::Point2d& b,
          const cv::Scalar& colour,
          int thickness = 1) {
  cv::line(*canvas, Fixed(a), Fixed(b), colour, thickness, cv::LINE_AA, kShift);
}

void Circle(cv::Mat* canvas,
            const cv::Point2d& centre,
            double radius,
            const cv::Scalar& colour,
            int thickness = 1) {
  cv::circle(*canvas,
             Fixed(centre),
             static_cast<int>(std::lround(radius * kShiftScale)),
             colour,
             thickness,
             cv::LINE_AA,
             kShift);
}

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
             double scale = kTextScale,
             const cv::Scalar& colour = kTextColour) {
  const cv::Size size = TextSize(text, scale);
  int x = anchor.x;
  if (align == Align::kCenter) x -= size.width / 2;
  if (align == Align::kRight) x -= size.width;
  cv::putText(*canvas,
              text,
              cv::Point(x, anchor.y + size.height / 2),
              kFont,
              scale,
              colour,
              1,
              cv::LINE_AA);
}

// As PutText, on a white box with a 2 px margin (labels drawn over data).
void PutBoxedText(cv::Mat* canvas,
                  const std::string& text,
                  const cv::Point& anchor,
                  Align align,
                  double scale = kSmallTextScale,
                  const cv::Scalar& colour = kTextColour) {
  const cv::Size size = TextSize(text, scale);
  int x = anchor.x;
  if (align == Align::kCenter) x -= size.width / 2;
  if (align == Align::kRight) x -= size.width;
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
                     double scale = kTextScale) {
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

// One axis: the data range [lo, hi] and its tick step.
struct Axis {
  double lo = 0.0;
  double hi = 1.0;
  double step = 0.2;
};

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
               int x_label_dy = 40) {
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
      PutText(&chart,
              "no values",
              cv::Point(frame.rect.x + frame.rect.width / 2,
                        frame.rect.y + frame.rect.height / 2),
              Align::kCenter);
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
      for (int v = 0; v < area.height; ++v) {
        const double y = std::clamp(
            (v + 0.5) * height / area.height - 0.5, 0.0, height - 1.0);
        const double gy =
            rows > 1 && height > 1 ? y * (rows - 1) / (height - 1) : 0.0;
        const Eigen::Index i0 = static_cast<Eigen::Index>(std::floor(gy));
        const Eigen::Index i1 = std::min<Eigen::Index>(i0 + 1, rows - 1);
        const double fy = gy - i0;
        for (int u = 0; u < area.width; ++u) {
          const double x = std::clamp(
              (u + 0.5) * width / area.width - 0.5, 0.0, width - 1.0);
          const double gx =
              cols > 1 && width > 1 ? x * (cols - 1) / (width - 1) : 0.0;
          const Eigen::Index j0 = static_cast<Eigen::Index>(std::floor(gx));
          const Eigen::Index j1 = std::min<Eigen::Index>(j0 + 1, cols - 1);
          const double fx = gx - j0;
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

namespace {

const cv::Scalar kAxisRed(30, 30, 215);
const cv::Scalar kAxisGreen(0, 165, 0);
const cv::Scalar kAxisBlue(220, 80, 0);
const cv::Scalar kHighlightOrange(0, 130, 245);
const cv::Scalar kHighlightText(0, 95, 200);
const cv::Scalar kSegmentGrey(140, 140, 140);
const cv::Scalar kPanelBorder(200, 200, 200);
const cv::Scalar kOriginDark(50, 50, 50);

constexpr double kDefaultAxisLength = 0.05;
constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr double kDefaultExtent = 0.2;  // metres, when there is nothing to fit

// An orthographic view: picture right, picture up and towards the viewer.
struct View3d {
  Eigen::Vector3d right;
  Eigen::Vector3d up;
  Eigen::Vector3d toward_viewer;
  std::string caption;
  std::string short_caption;  // when `caption` does not fit
};

// The viewer at `azimuth_deg` from -y towards +x and `elevation_deg` above the
// xy plane, looking at the origin.
View3d ObliqueView(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * kDegree;
  const double el = elevation_deg * kDegree;
  View3d view;
  view.toward_viewer = Eigen::Vector3d(
      std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el));
  view.right = Eigen::Vector3d(std::cos(az), std::sin(az), 0.0);
  view.up = view.toward_viewer.cross(view.right);
  return view;
}

// A frame ready to draw: its origin and axis tips in world coordinates.
struct FrameToDraw {
  Eigen::Vector3d origin;
  Eigen::Vector3d tips[3];
  const PlotFrame* frame = nullptr;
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

// One view of the frames and segments into `panel` (a part of the canvas, so
// nothing spills into the other view).
void DrawFramesView(cv::Mat* panel,
                    const Projector& project,
                    const std::vector<FrameToDraw>& frames,
                    const std::vector<const PlotSegment*>& segments) {
  const View3d& view = *project.view;
  for (const PlotSegment* s : segments) {
    const cv::Point2d a = project(s->a);
    const cv::Point2d b = project(s->b);
    if (s->dashed) {
      DashedLine(panel, a, b, kSegmentGrey, 1);
    } else {
      Line(panel, a, b, kSegmentGrey, 1);
    }
  }
  // Far frames first, and within a frame the far axes first.
  std::vector<const FrameToDraw*> order;
  for (const FrameToDraw& f : frames) order.push_back(&f);
  const std::vector<const FrameToDraw*> frames_in_order = order;
  std::stable_sort(order.begin(),
                   order.end(),
                   [&](const FrameToDraw* a, const FrameToDraw* b) {
                     return a->origin.dot(view.toward_viewer) <
                            b->origin.dot(view.toward_viewer);
                   });
  const cv::Scalar axis_colours[3] = {kAxisRed, kAxisGreen, kAxisBlue};
  for (const FrameToDraw* f : order) {
    const bool highlight = f->frame->highlight;
    const cv::Point2d origin = project(f->origin);
    int axes[3] = {0, 1, 2};
    std::sort(axes, axes + 3, [&](int a, int b) {
      return f->tips[a].dot(view.toward_viewer) <
             f->tips[b].dot(view.toward_viewer);
    });
    for (int k : axes) {
      Line(panel,
           origin,
           project(f->tips[k]),
           axis_colours[k],
           highlight ? 4 : 2);
    }
    Circle(panel, origin, 2.5, kOriginDark, cv::FILLED);
  }
  // Highlight rings over all axes.
  for (const FrameToDraw* f : order) {
    if (f->frame->highlight) {
      Circle(panel, project(f->origin), 10.0, kHighlightOrange, 2);
    }
  }
  // Labels over everything, in input order, each at the first place around its
  // origin (upper right, upper left, lower right, lower left, right, left,
  // above, below; then the same farther out) that is inside the panel and
  // clear of the labels already placed, else where it overlaps them least.
  // The white halos go first, so overlapping labels both stay legible.
  std::vector<cv::Rect> placed;
  std::vector<std::pair<std::string, cv::Point>> texts;
  std::vector<cv::Scalar> colours;
  const cv::Rect inside(2, 2, panel->cols - 4, panel->rows - 4);
  for (const FrameToDraw* f : frames_in_order) {
    if (f->frame->label.empty()) continue;
    const std::string text = Shorten(f->frame->label, 24);
    int baseline = 0;
    const cv::Size size =
        cv::getTextSize(text, kFont, kSmallTextScale, 1, &baseline);
    const cv::Point2d origin = project(f->origin);
    const int ox = static_cast<int>(std::lround(origin.x));
    const int oy = static_cast<int>(std::lround(origin.y));
    auto box = [&](const cv::Point& at) {  // at: the text's baseline left
      return cv::Rect(at.x - 2,
                      at.y - size.height - 2,
                      size.width + 4,
                      size.height + baseline + 4);
    };
    cv::Point best(ox + 7, oy - 7);
    int best_overlap = std::numeric_limits<int>::max();
    for (int d : {7, 16}) {
      const cv::Point candidates[8] = {
          {ox + d, oy - d},
          {ox - d - size.width, oy - d},
          {ox + d, oy + d + size.height},
          {ox - d - size.width, oy + d + size.height},
          {ox + d + 3, oy + size.height / 2},
          {ox - d - 3 - size.width, oy + size.height / 2},
          {ox - size.width / 2, oy - d - 3},
          {ox - size.width / 2, oy + d + 3 + size.height}};
      for (const cv::Point& at : candidates) {
        const cv::Rect b = box(at);
        if ((b & inside) != b) continue;
        int overlap = 0;
        for (const cv::Rect& other : placed) overlap += (b & other).area();
        if (overlap < best_overlap) {
          best_overlap = overlap;
          best = at;
        }
        if (overlap == 0) break;
      }
      if (best_overlap == 0) break;
    }
    placed.push_back(box(best));
    texts.emplace_back(text, best);
    colours.push_back(f->frame->highlight ? kHighlightText : kTextColour);
  }
  for (const auto& [text, at] : texts) {
    cv::putText(
        *panel, text, at, kFont, kSmallTextScale, kWhite, 4, cv::LINE_AA);
  }
  for (size_t i = 0; i < texts.size(); ++i) {
    cv::putText(*panel,
                texts[i].first,
                texts[i].second,
                kFont,
                kSmallTextScale,
                colours[i],
                1,
                cv::LINE_AA);
  }
}

// The world axes, small and grey, in the panel's bottom-left corner, so the
// oblique view can be read.
void DrawWorldTriad(cv::Mat* panel, const View3d& view) {
  const cv::Point2d at(34.0, panel->rows - 34.0);
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k);
    const cv::Point2d d(axis.dot(view.right), -axis.dot(view.up));
    if (std::hypot(d.x, d.y) < 0.2) {
      // Towards the viewer (z in the top view): a ring.
      Circle(panel, at, 4.0, kAxisColour, 1);
      PutText(panel,
              std::string(names[k]),
              cv::Point(at.x + 7, at.y + 9),
              Align::kLeft,
              kSmallTextScale,
              kAxisColour);
      continue;
    }
    Line(panel, at, at + d * 22.0, kAxisColour, 1);
    PutText(panel,
            names[k],
            cv::Point(static_cast<int>(at.x + d.x * 30.0),
                      static_cast<int>(at.y + d.y * 30.0)),
            Align::kCenter,
            kSmallTextScale,
            kAxisColour);
  }
}

}  // namespace

cv::Mat PlotFrames3d(const std::vector<PlotFrame>& frames,
                     const std::vector<PlotSegment>& segments,
                     const std::string& title,
                     int width,
                     int height) {
  return Guarded("PlotFrames3d", title, [&]() {
    width = std::clamp(width, 400, 4000);
    height = std::clamp(height, 400, 4000);
    cv::Mat canvas(height, width, CV_8UC3, kWhite);
    PutText(&canvas,
            FitText(title, kTitleScale, width - 32),
            cv::Point(16, 24),
            Align::kLeft,
            kTitleScale,
            cv::Scalar(0, 0, 0));

    // The drawable frames and segments.
    std::vector<FrameToDraw> to_draw;
    int skipped_frames = 0;
    bool any_highlight = false;
    for (const PlotFrame& frame : frames) {
      const Eigen::Quaterniond& q = frame.world_from_frame.rotation;
      const Eigen::Vector3d& t = frame.world_from_frame.translation;
      const double norm = q.norm();
      if (!q.coeffs().allFinite() || !t.allFinite() || !(norm > 1e-12) ||
          !std::isfinite(norm)) {
        ++skipped_frames;
        continue;
      }
      const Eigen::Matrix3d rotation =
          Eigen::Quaterniond(Eigen::Vector4d(q.coeffs() / norm))
              .toRotationMatrix();
      const double length =
          std::isfinite(frame.axis_length_m) && frame.axis_length_m > 0.0
              ? frame.axis_length_m
              : kDefaultAxisLength;
      FrameToDraw f;
      f.frame = &frame;
      f.origin = t;
      bool finite = true;
      for (int k = 0; k < 3; ++k) {
        f.tips[k] = t + length * rotation.col(k);
        finite = finite && f.tips[k].allFinite();
      }
      if (!finite) {
        ++skipped_frames;
        continue;
      }
      any_highlight = any_highlight || frame.highlight;
      to_draw.push_back(f);
    }
    std::vector<const PlotSegment*> segments_to_draw;
    int skipped_segments = 0;
    for (const PlotSegment& s : segments) {
      if (s.a.allFinite() && s.b.allFinite()) {
        segments_to_draw.push_back(&s);
      } else {
        ++skipped_segments;
      }
    }
    std::vector<Eigen::Vector3d> points;
    for (const FrameToDraw& f : to_draw) {
      points.push_back(f.origin);
      for (const Eigen::Vector3d& tip : f.tips) points.push_back(tip);
    }
    for (const PlotSegment* s : segments_to_draw) {
      points.push_back(s->a);
      points.push_back(s->b);
    }

    // Two panels side by side under the legend row.
    constexpr int kPanelTop = 68;
    constexpr int kGap = 12;
    const int panel_width = (width - 32 - kGap) / 2;
    const cv::Rect panels[2] = {
        cv::Rect(16, kPanelTop, panel_width, height - 16 - kPanelTop),
        cv::Rect(16 + panel_width + kGap,
                 kPanelTop,
                 panel_width,
                 height - 16 - kPanelTop)};
    View3d views[2] = {ObliqueView(35.0, 25.0),
                       {Eigen::Vector3d::UnitX(),
                        Eigen::Vector3d::UnitY(),
                        Eigen::Vector3d::UnitZ(),
                        "top view (x right, y up)",
                        "top (x right, y up)"}};
    views[0].caption = "oblique view (azimuth 35, elevation 25 deg)";
    views[0].short_caption = "oblique (az 35, el 25 deg)";
    // The area the points are fitted into: below the caption, with room for
    // the labels to the right of the origins.
    const int area_left = 36;
    const int area_right = 36;
    const int area_top = 40;
    const int area_bottom = 28;
    const double area_width = panel_width - area_left - area_right;
    const double area_height = panels[0].height - area_top - area_bottom;

    Projector projectors[2];
    double px_per_m = std::numeric_limits<double>::infinity();
    for (int v = 0; v < 2; ++v) {
      Projector& p = projectors[v];
      p.view = &views[v];
      Eigen::Vector2d lo =
          Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector2d hi = -lo;
      for (const Eigen::Vector3d& point : points) {
        const Eigen::Vector2d q = p.Plane(point);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
      if (points.empty()) lo = hi = Eigen::Vector2d::Zero();
      p.centre_m = 0.5 * (lo + hi);
      const Eigen::Vector2d extent = hi - lo;
      if (!p.centre_m.allFinite() || !extent.allFinite()) {
        p.centre_m.setZero();
        continue;
      }
      if (extent.x() > 1e-9) {
        px_per_m = std::min(px_per_m, area_width / extent.x());
      }
      if (extent.y() > 1e-9) {
        px_per_m = std::min(px_per_m, area_height / extent.y());
      }
    }
    if (!std::isfinite(px_per_m) || !(px_per_m > 0.0)) {
      px_per_m = std::min(area_width, area_height) / kDefaultExtent;
    }
    // Not closer than the default extent (a lone frame stays small).
    px_per_m =
        std::min(px_per_m, std::min(area_width, area_height) / kDefaultExtent);

    for (int v = 0; v < 2; ++v) {
      Projector& p = projectors[v];
      p.px_per_m = px_per_m;
      p.centre_px = cv::Point2d(area_left + area_width / 2.0,
                                area_top + area_height / 2.0);
      cv::Mat panel = canvas(panels[v]);
      const std::string& caption =
          TextSize(views[v].caption, kTextScale).width <= panel_width - 16
              ? views[v].caption
              : views[v].short_caption;
      PutText(&panel,
              FitText(caption, kTextScale, panel_width - 16),
              cv::Point(10, 16),
              Align::kLeft);
      DrawWorldTriad(&panel, views[v]);
      DrawFramesView(&panel, p, to_draw, segments_to_draw);
      if (to_draw.empty() && segments_to_draw.empty()) {
        PutText(&panel,
                "no frames",
                cv::Point(panel.cols / 2, panel.rows / 2),
                Align::kCenter);
      }
      cv::rectangle(canvas, panels[v], kPanelBorder, 1);
    }

    // The legend row: axis colours, highlight, skipped inputs; the scale bar
    // at the right.
    const int legend_y = 50;
    int x = 16;
    const std::pair<const char*, cv::Scalar> axis_entries[3] = {
        {"x", kAxisRed}, {"y", kAxisGreen}, {"z", kAxisBlue}};
    PutText(&canvas, "axes:", cv::Point(x, legend_y), Align::kLeft);
    x += TextSize("axes:", kTextScale).width + 10;
    for (const auto& [name, colour] : axis_entries) {
      Line(&canvas,
           cv::Point2d(x, legend_y),
           cv::Point2d(x + 20, legend_y),
           colour,
           2);
      PutText(&canvas, name, cv::Point(x + 25, legend_y), Align::kLeft);
      x += 25 + TextSize(name, kTextScale).width + 14;
    }
    if (any_highlight) {
      x += 8;
      cv::circle(canvas,
                 cv::Point(x + 8, legend_y),
                 8,
                 kHighlightOrange,
                 2,
                 cv::LINE_AA);
      PutText(
          &canvas, "highlighted", cv::Point(x + 22, legend_y), Align::kLeft);
      x += 22 + TextSize("highlighted", kTextScale).width + 14;
    }
    if (skipped_frames + skipped_segments > 0) {
      x += 8;
      std::string note = "skipped (not finite):";
      if (skipped_frames > 0) {
        note += " " + std::to_string(skipped_frames) + " frame" +
                (skipped_frames == 1 ? "" : "s");
      }
      if (skipped_segments > 0) {
        note += " " + std::to_string(skipped_segments) + " segment" +
                (skipped_segments == 1 ? "" : "s");
      }
      PutText(&canvas,
              note,
              cv::Point(x, legend_y),
              Align::kLeft,
              kTextScale,
              kOutlierRed);
      x += TextSize(note, kTextScale).width + 14;
    }
    const auto [bar_m, bar_label] = ScaleBarLength(px_per_m, 120.0);
    const double bar_px = bar_m * px_per_m;
    const std::string scale_text = bar_label + " (both views)";
    const double bar_right = width - 16.0;
    const double bar_left = bar_right - bar_px;
    if (std::isfinite(bar_px) &&
        bar_left - TextSize(scale_text, kTextScale).width - 8 > x) {
      Line(&canvas,
           {bar_left, legend_y + 0.0},
           {bar_right, legend_y + 0.0},
           kTextColour,
           2);
      Line(&canvas,
           {bar_left, legend_y - 5.0},
           {bar_left, legend_y + 5.0},
           kTextColour,
           1);
      Line(&canvas,
           {bar_right, legend_y - 5.0},
           {bar_right, legend_y + 5.0},
           kTextColour,
           1);
      PutText(&canvas,
              scale_text,
              cv::Point(static_cast<int>(bar_left) - 8, legend_y),
              Align::kRight);
    }
    return canvas;
  });
}

namespace {

const cv::Scalar kOverflowRed(60, 60, 225);
// The clouds: the report's blue, and the highlight orange.
const cv::Scalar& kCloudBlue = kInlierBlue;
const cv::Scalar& kCloudOrange = kHighlightOrange;

// The count axis of a histogram: from 0, whole-number steps.
Axis CountAxis(double max_count, int max_ticks) {
  Axis axis = MakeAxis(0.0, std::max(1.0, max_count), max_ticks, true);
  if (axis.step < 1.0) {
    axis.step = 1.0;
    axis.hi = std::max(1.0, std::ceil(axis.hi - 1e-9));
  }
  return axis;
}

// Legend entries in a row, right-aligned at `right`: a swatch (filled square,
// or none when `swatch` is false) and its text each.
struct LegendEntry {
  std::string text;
  cv::Scalar colour;
  bool swatch = true;
  cv::Scalar text_colour = kTextColour;
};

void DrawLegendRow(cv::Mat* canvas,
                   const std::vector<LegendEntry>& entries,
                   int right,
                   int y) {
  // In the small font when the row would not fit between the left margin and
  // `right`; left-aligned at the margin when it still does not.
  auto row_width = [&](double scale) {
    int width = -22;
    for (const LegendEntry& e : entries) {
      width += (e.swatch ? 18 : 0) + TextSize(e.text, scale).width + 22;
    }
    return width;
  };
  const double scale =
      right - row_width(kTextScale) >= 16 ? kTextScale : kSmallTextScale;
  int x = std::max(16, right - row_width(scale));
  for (const LegendEntry& e : entries) {
    if (e.swatch) {
      cv::rectangle(*canvas, cv::Rect(x, y - 6, 12, 12), e.colour, cv::FILLED);
      x += 18;
    }
    PutText(
        canvas, e.text, cv::Point(x, y), Align::kLeft, scale, e.text_colour);
    x += TextSize(e.text, scale).width + 22;
  }
}

}  // namespace

cv::Mat PlotHistogram(const std::vector<double>& values,
                      int bins,
                      double range_max,
                      const std::string& unit,
                      std::optional<double> marker,
                      const std::string& marker_label,
                      const std::string& title) {
  return Guarded("PlotHistogram", title, [&]() {
    cv::Mat chart = WhiteChart();
    DrawTitle(&chart, title);
    bins = std::clamp(bins, 1, 200);
    std::vector<double> finite;
    finite.reserve(values.size());
    for (double v : values) {
      if (std::isfinite(v)) finite.push_back(v);
    }
    const int skipped = static_cast<int>(values.size() - finite.size());
    const std::string unit_suffix = unit.empty() ? "" : " " + unit;

    // The binned range: [0, range_max], or [min(0, lowest), highest] widened
    // when it has no size, and kept to a span that does not overflow.
    const bool fixed_range = std::isfinite(range_max) && range_max > 0.0;
    double lo = 0.0;
    double hi = fixed_range ? range_max : 0.0;
    if (!fixed_range) {
      for (double v : finite) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      if (hi - lo <= std::max(std::abs(hi), std::abs(lo)) * 1e-12) {
        hi = lo + (lo == 0.0 ? 1.0 : std::abs(lo) * 0.1);
      }
    }
    lo = std::max(lo, -1e307);
    hi = std::min(hi, 1e307);
    const double span = hi - lo;

    // In-range counts per bin; values beyond the range (only with range_max)
    // go to the last bin's overflow, values below it to the first bin.
    std::vector<int> counts(bins, 0);
    int overflow = 0;
    for (double v : finite) {
      if (fixed_range && v > hi) {
        ++overflow;
        continue;
      }
      const double t = (v - lo) / span;
      const int bin = static_cast<int>(
          std::clamp(std::floor(t * bins), 0.0, static_cast<double>(bins - 1)));
      ++counts[bin];
    }
    int max_count = overflow + counts.back();
    for (int c : counts) max_count = std::max(max_count, c);

    Frame frame;
    constexpr int kPlotRight = kChartWidth - 30;
    frame.rect = cv::Rect(
        kPlotLeft, kPlotTop, kPlotRight - kPlotLeft, kPlotBottom - kPlotTop);
    frame.x = MakeAxis(lo, hi, std::max(2, frame.rect.width / 80), false);
    frame.y = CountAxis(max_count, std::max(2, frame.rect.height / 50));
    DrawGrid(&chart, frame, false, true);

    // Crisp bars on whole pixels, with a white column between them when a
    // bar is at least 4 px wide; a bin with values is at least 2 px high, so
    // a lone outlier shows. The overflow goes on top of the last one, in red.
    const double slot = static_cast<double>(frame.rect.width) / bins;
    const int gap = slot >= 4.0 ? 1 : 0;
    const int base = frame.rect.br().y;  // the x axis line
    auto row_of = [&](int count) {
      return count <= 0
                 ? base
                 : std::min(base - 2,
                            static_cast<int>(std::lround(frame.V(count))));
    };
    auto bar = [&](int bin, int from, int to, const cv::Scalar& colour) {
      if (to <= from) return;
      const int left = frame.rect.x + static_cast<int>(std::lround(bin * slot));
      const int right =
          frame.rect.x + static_cast<int>(std::lround((bin + 1) * slot)) - gap;
      int top = row_of(to);
      const int bottom = row_of(from);
      top = std::min(top, bottom - 1);
      if (right <= left) return;
      cv::rectangle(chart,
                    cv::Rect(left, top, right - left, bottom - top),
                    colour,
                    cv::FILLED);
    };
    for (int i = 0; i < bins; ++i) bar(i, 0, counts[i], kInlierBlue);
    bar(bins - 1, counts.back(), counts.back() + overflow, kOverflowRed);

    // Labels over the data: the overflow bar's "> range_max" just above it,
    // the marker's next to its line at the top (below the overflow label when
    // they would meet).
    std::vector<cv::Rect> taken;
    auto text_box =
        [](const std::string& text, const cv::Point& anchor, Align align) {
          const cv::Size size = TextSize(text, kSmallTextScale);
          int x = anchor.x;
          if (align == Align::kCenter) x -= size.width / 2;
          if (align == Align::kRight) x -= size.width;
          return cv::Rect(x - 3,
                          anchor.y - size.height / 2 - 4,
                          size.width + 6,
                          size.height + 8);
        };
    if (overflow > 0) {
      const std::string text = "> " + FormatValue(hi);
      const cv::Point at(
          frame.rect.br().x - 2,
          std::max(frame.rect.y + 10,
                   static_cast<int>(frame.V(counts.back() + overflow)) - 12));
      PutBoxedText(
          &chart, text, at, Align::kRight, kSmallTextScale, kOverflowRed);
      taken.push_back(text_box(text, at, Align::kRight));
    }
    const bool has_marker = marker.has_value() && std::isfinite(*marker);
    if (has_marker) {
      const std::string text =
          Shorten(marker_label.empty() ? "marker" : marker_label, 40) + " " +
          FormatValue(*marker) + unit_suffix;
      const double u = frame.U(*marker);
      cv::Point at;
      Align align = Align::kLeft;
      std::string shown = text;
      if (*marker < lo || *marker > hi) {
        // Off the axis: the label at that end, pointing out.
        const bool right = *marker > hi;
        shown = right ? text + " >" : "< " + text;
        align = right ? Align::kRight : Align::kLeft;
        at = cv::Point(right ? frame.rect.br().x - 6 : frame.rect.x + 6,
                       frame.rect.y + 14);
      } else {
        DashedLine(&chart,
                   {u, static_cast<double>(frame.rect.y)},
                   {u, static_cast<double>(frame.rect.br().y)},
                   kReferenceColour,
                   2);
        const bool fits = u + 6 + TextSize(text, kSmallTextScale).width <
                          frame.rect.br().x - 4;
        align = fits ? Align::kLeft : Align::kRight;
        at = cv::Point(static_cast<int>(std::lround(u)) + (fits ? 6 : -6),
                       frame.rect.y + 14);
      }
      for (const cv::Rect& other : taken) {
        if ((text_box(shown, at, align) & other).area() > 0) {
          at.y = other.br().y + 12;
        }
      }
      PutBoxedText(&chart, shown, at, align, kSmallTextScale, kReferenceColour);
    }
    DrawFrame(&chart, frame, unit, "count", true);

    // The legend row between the title and the plot.
    std::vector<LegendEntry> legend;
    if (!finite.empty()) {
      std::vector<double> sorted = finite;
      const size_t middle = sorted.size() / 2;
      std::nth_element(sorted.begin(), sorted.begin() + middle, sorted.end());
      double median = sorted[middle];
      if (sorted.size() % 2 == 0) {
        median = 0.5 * (median + *std::max_element(sorted.begin(),
                                                   sorted.begin() + middle));
      }
      double sum_squares = 0.0;
      for (double v : finite) sum_squares += v * v;
      const double rms = std::sqrt(sum_squares / finite.size());
      legend.push_back({std::to_string(finite.size()) + " values, median " +
                            FormatValue(median) + unit_suffix + ", RMS " +
                            FormatValue(rms) + unit_suffix,
                        kInlierBlue});
    }
    if (overflow > 0) {
      legend.push_back({std::to_string(overflow) + " beyond " +
                            FormatValue(hi) + unit_suffix + " (last bar)",
                        kOverflowRed});
    }
    if (skipped > 0) {
      legend.push_back({std::to_string(skipped) + " not finite",
                        kOutlierRed,
                        false,
                        kOutlierRed});
    }
    DrawLegendRow(&chart, legend, kPlotRight, 44);
    if (finite.empty()) {
      PutText(&chart,
              "no values",
              cv::Point(frame.rect.x + frame.rect.width / 2,
                        frame.rect.y + frame.rect.height / 2),
              Align::kCenter);
    }
    return chart;
  });
}

namespace {

// At most `max_points` of `points` (all of them when max_points <= 0), picked
// by a partial Fisher-Yates shuffle from a fixed seed: the same input gives the
// same subset on every run and platform (std::mt19937's output is specified,
// unlike std::shuffle's and the distributions').
std::vector<Eigen::Vector3d> Thin(const std::vector<Eigen::Vector3d>& points,
                                  int max_points) {
  if (max_points <= 0 || points.size() <= static_cast<size_t>(max_points)) {
    return points;
  }
  std::vector<size_t> order(points.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::mt19937 random(20240611u);
  const size_t n = order.size();
  for (size_t i = 0; i < static_cast<size_t>(max_points); ++i) {
    // Modulo bias is at most n / 2^32: irrelevant for a picture.
    const size_t j = i + static_cast<size_t>(random()) % (n - i);
    std::swap(order[i], order[j]);
  }
  order.resize(max_points);
  std::sort(order.begin(), order.end());
  std::vector<Eigen::Vector3d> thinned;
  thinned.reserve(order.size());
  for (size_t i : order) thinned.push_back(points[i]);
  return thinned;
}

// `text` cut in the middle ("scan_20..source.ply") until it is at most
// `max_width` px wide: names of clouds (often file names) differ at their ends
// as often as at their starts.
std::string FitMiddle(const std::string& text, double scale, int max_width) {
  std::string fitted = text;
  for (size_t keep = text.size();
       keep > 4 && TextSize(fitted, scale).width > max_width;
       --keep) {
    const size_t head = (keep - 1) * 2 / 5;
    const size_t tail = keep - 1 - head;
    fitted = text.substr(0, head) + ".." + text.substr(text.size() - tail);
  }
  return fitted;
}

// Blends a round dot of `radius` px centred at `centre` into `panel`:
// `colour` over each pixel by `alpha` times the share of the pixel the dot
// covers (anti-aliased edges), so overlapping dots build up and dense parts
// of a cloud look darker than sparse ones.
void BlendDot(cv::Mat* panel,
              const cv::Point2d& centre,
              double radius,
              double alpha,
              const cv::Scalar& colour) {
  const int reach = static_cast<int>(std::ceil(radius + 0.5));
  const int cu = static_cast<int>(std::lround(centre.x));
  const int cv_ = static_cast<int>(std::lround(centre.y));
  for (int v = std::max(0, cv_ - reach);
       v <= std::min(panel->rows - 1, cv_ + reach);
       ++v) {
    cv::Vec3b* row = panel->ptr<cv::Vec3b>(v);
    for (int u = std::max(0, cu - reach);
         u <= std::min(panel->cols - 1, cu + reach);
         ++u) {
      const double d = std::hypot(u - centre.x, v - centre.y);
      const double a = std::clamp(radius + 0.5 - d, 0.0, 1.0) * alpha;
      if (a <= 0.0) continue;
      for (int k = 0; k < 3; ++k) {
        row[u][k] =
            cv::saturate_cast<uchar>(row[u][k] * (1.0 - a) + colour[k] * a);
      }
    }
  }
}

// The two picture axes of a cloud view, in the panel's bottom-left corner:
// `right_name` pointing right, `up_name` up.
void DrawViewAxes(cv::Mat* panel,
                  const std::string& right_name,
                  const std::string& up_name) {
  const cv::Point2d at(22.0, panel->rows - 22.0);
  const cv::Scalar& colour = kAxisColour;
  const std::vector<cv::Point> right_tip = {Fixed(at + cv::Point2d(34, 0)),
                                            Fixed(at + cv::Point2d(27, -4)),
                                            Fixed(at + cv::Point2d(27, 4))};
  const std::vector<cv::Point> up_tip = {Fixed(at + cv::Point2d(0, -34)),
                                         Fixed(at + cv::Point2d(-4, -27)),
                                         Fixed(at + cv::Point2d(4, -27))};
  Line(panel, at, at + cv::Point2d(30, 0), colour, 1);
  Line(panel, at, at + cv::Point2d(0, -30), colour, 1);
  cv::fillConvexPoly(*panel, right_tip, colour, cv::LINE_AA, kShift);
  cv::fillConvexPoly(*panel, up_tip, colour, cv::LINE_AA, kShift);
  PutText(panel,
          right_name,
          cv::Point(static_cast<int>(at.x) + 40, static_cast<int>(at.y)),
          Align::kLeft,
          kSmallTextScale,
          colour);
  PutText(panel,
          up_name,
          cv::Point(static_cast<int>(at.x), static_cast<int>(at.y) - 44),
          Align::kCenter,
          kSmallTextScale,
          colour);
}

}  // namespace

cv::Mat PlotCloudViews(const std::vector<Eigen::Vector3d>& first,
                       const std::vector<Eigen::Vector3d>& second,
                       const std::string& first_label,
                       const std::string& second_label,
                       const std::string& title,
                       int max_points) {
  return Guarded("PlotCloudViews", title, [&]() {
    constexpr int kWidth = 1200;
    constexpr int kHeight = 460;
    cv::Mat canvas(kHeight, kWidth, CV_8UC3, kWhite);
    PutText(&canvas,
            FitText(title, kTitleScale, kWidth - 32),
            cv::Point(16, 24),
            Align::kLeft,
            kTitleScale,
            cv::Scalar(0, 0, 0));

    const std::vector<Eigen::Vector3d>* inputs[2] = {&first, &second};
    std::vector<Eigen::Vector3d> clouds[2];
    int skipped = 0;
    for (int c = 0; c < 2; ++c) {
      clouds[c].reserve(inputs[c]->size());
      for (const Eigen::Vector3d& p : *inputs[c]) {
        if (p.allFinite()) {
          clouds[c].push_back(p);
        } else {
          ++skipped;
        }
      }
    }
    // The views' axes: the first cloud's principal axes (the second's when
    // the first is empty, so a lone second cloud is still seen flat on).
    PrincipalAxes pca =
        ComputePrincipalAxes(clouds[0].empty() ? clouds[1] : clouds[0]);
    if (!pca.axes.allFinite() || !pca.centroid.allFinite()) {
      pca = PrincipalAxes();
    }
    const Eigen::Vector3d pc1 = pca.axes.col(0);
    const Eigen::Vector3d pc2 = pca.axes.col(1);
    const Eigen::Vector3d pc3 = pca.axes.col(2);
    // Right-handed views (right x up = toward the viewer), so no view is a
    // mirror image of the cloud.
    const View3d views[3] = {
        {pc1, pc2, pc3, "along pc3 (least variance)", "along pc3"},
        {pc1, pc3, -pc2, "along pc2", "along pc2"},
        {pc2, pc3, pc1, "along pc1 (most variance)", "along pc1"}};
    const char* axis_names[3][2] = {
        {"pc1", "pc2"}, {"pc1", "pc3"}, {"pc2", "pc3"}};

    // Three panels under the legend row, one scale fitted to both clouds.
    constexpr int kPanelTop = 68;
    constexpr int kGap = 12;
    const int panel_width = (kWidth - 32 - 2 * kGap) / 3;
    const int panel_height = kHeight - 12 - kPanelTop;
    const int area_left = 14;
    const int area_right = 14;
    const int area_top = 30;
    const int area_bottom = 14;
    const double area_width = panel_width - area_left - area_right;
    const double area_height = panel_height - area_top - area_bottom;
    Projector projectors[3];
    double px_per_m = std::numeric_limits<double>::infinity();
    for (int v = 0; v < 3; ++v) {
      Projector& p = projectors[v];
      p.view = &views[v];
      Eigen::Vector2d lo =
          Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector2d hi = -lo;
      for (const auto& cloud : clouds) {
        for (const Eigen::Vector3d& point : cloud) {
          const Eigen::Vector2d q = p.Plane(point - pca.centroid);
          lo = lo.cwiseMin(q);
          hi = hi.cwiseMax(q);
        }
      }
      if (clouds[0].empty() && clouds[1].empty()) {
        lo = hi = Eigen::Vector2d::Zero();
      }
      p.centre_m = 0.5 * (lo + hi);
      const Eigen::Vector2d extent = hi - lo;
      if (!p.centre_m.allFinite() || !extent.allFinite()) {
        p.centre_m.setZero();
        continue;
      }
      if (extent.x() > 1e-12) {
        px_per_m = std::min(px_per_m, area_width / (1.04 * extent.x()));
      }
      if (extent.y() > 1e-12) {
        px_per_m = std::min(px_per_m, area_height / (1.04 * extent.y()));
      }
    }
    if (!std::isfinite(px_per_m) || !(px_per_m > 0.0)) {
      px_per_m = std::min(area_width, area_height) / kDefaultExtent;
    }

    // The dots of both clouds in one shuffled order (from a fixed seed), so
    // neither hides the other where they overlap: dense overlapping parts
    // are speckled with both colours. The second's dots are smaller, so the
    // first shows around them.
    const std::vector<Eigen::Vector3d> shown[2] = {Thin(clouds[0], max_points),
                                                   Thin(clouds[1], max_points)};
    std::vector<std::pair<int, const Eigen::Vector3d*>> dots;
    dots.reserve(shown[0].size() + shown[1].size());
    for (int c = 0; c < 2; ++c) {
      for (const Eigen::Vector3d& point : shown[c]) {
        dots.emplace_back(c, &point);
      }
    }
    std::mt19937 random(20240612u);
    for (size_t i = dots.size(); i > 1; --i) {
      std::swap(dots[i - 1], dots[static_cast<size_t>(random()) % i]);
    }
    constexpr double kRadius[2] = {1.6, 1.1};
    constexpr double kAlpha[2] = {0.75, 0.8};
    const cv::Scalar colours[2] = {kCloudBlue, kCloudOrange};
    for (int v = 0; v < 3; ++v) {
      Projector& p = projectors[v];
      p.px_per_m = px_per_m;
      p.centre_px = cv::Point2d(area_left + area_width / 2.0,
                                area_top + area_height / 2.0);
      const cv::Rect rect(
          16 + v * (panel_width + kGap), kPanelTop, panel_width, panel_height);
      cv::Mat panel = canvas(rect);
      for (const auto& [c, point] : dots) {
        const cv::Point2d q = p(*point - pca.centroid);
        if (q.x < -4 || q.y < -4 || q.x > panel.cols + 4 ||
            q.y > panel.rows + 4) {
          continue;
        }
        BlendDot(&panel, q, kRadius[c], kAlpha[c], colours[c]);
      }
      const std::string& caption =
          TextSize(views[v].caption, kTextScale).width <= panel_width - 16
              ? views[v].caption
              : views[v].short_caption;
      PutText(&panel, caption, cv::Point(10, 16), Align::kLeft);
      DrawViewAxes(&panel, axis_names[v][0], axis_names[v][1]);
      if (clouds[0].empty() && clouds[1].empty()) {
        PutText(&panel,
                "no points",
                cv::Point(panel.cols / 2, panel.rows / 2),
                Align::kCenter);
      }
      cv::rectangle(canvas, rect, kPanelBorder, 1);
    }

    // The legend row: the clouds and their counts, skipped points; the scale
    // bar at the right. When that does not fit, the scale text loses its
    // "(all views)", then the counts their "points", then the cloud labels
    // are cut in the middle.
    const int legend_y = 50;
    const auto [bar_m, bar_label] = ScaleBarLength(px_per_m, 120.0);
    const double bar_px = bar_m * px_per_m;
    const double bar_right = kWidth - 16.0;
    const double bar_left = bar_right - bar_px;
    const bool draw_bar = (!clouds[0].empty() || !clouds[1].empty()) &&
                          std::isfinite(bar_px) && bar_px > 0.0 &&
                          bar_px < kWidth;
    const std::string labels[2] = {
        first_label.empty() ? "first" : first_label,
        second_label.empty() ? "second" : second_label};
    auto counts_text = [&](int c, bool with_word) {
      std::string counts = ": " + std::to_string(clouds[c].size()) +
                           (with_word ? " points" : "");
      if (shown[c].size() < clouds[c].size()) {
        counts += " (" + std::to_string(shown[c].size()) + " shown)";
      }
      return counts;
    };
    auto scale_text = [&](bool long_text) {
      return long_text ? bar_label + " (all views)" : bar_label;
    };
    auto scale_width = [&](bool long_text) {
      return draw_bar
                 ? static_cast<int>(bar_px) + 8 +
                       TextSize(scale_text(long_text), kTextScale).width + 24
                 : 0;
    };
    auto entries_width = [&](bool with_word) {
      int width = 0;
      for (int c = 0; c < 2; ++c) {
        width +=
            16 +
            TextSize(labels[c] + counts_text(c, with_word), kTextScale).width +
            24;
      }
      return width;
    };
    const std::string note =
        skipped > 0 ? "skipped (not finite): " + std::to_string(skipped) : "";
    const int note_width =
        skipped > 0 ? TextSize(note, kTextScale).width + 24 : 0;
    const int available = kWidth - 32 - note_width;
    const bool long_scale =
        entries_width(true) + scale_width(true) <= available;
    const bool with_word =
        long_scale || entries_width(true) + scale_width(false) <= available;
    const int entry_budget = (available - scale_width(long_scale)) / 2 - 40;
    int x = 16;
    for (int c = 0; c < 2; ++c) {
      const std::string counts = counts_text(c, with_word);
      const std::string text =
          FitMiddle(
              labels[c],
              kTextScale,
              std::max(60, entry_budget - TextSize(counts, kTextScale).width)) +
          counts;
      cv::circle(canvas,
                 cv::Point(x + 5, legend_y),
                 5,
                 colours[c],
                 cv::FILLED,
                 cv::LINE_AA);
      PutText(&canvas, text, cv::Point(x + 16, legend_y), Align::kLeft);
      x += 16 + TextSize(text, kTextScale).width + 24;
    }
    if (skipped > 0) {
      PutText(&canvas,
              note,
              cv::Point(x, legend_y),
              Align::kLeft,
              kTextScale,
              kOutlierRed);
      x += note_width;
    }
    if (draw_bar && kWidth - 16 - scale_width(long_scale) + 24 > x) {
      Line(&canvas,
           {bar_left, legend_y + 0.0},
           {bar_right, legend_y + 0.0},
           kTextColour,
           2);
      Line(&canvas,
           {bar_left, legend_y - 5.0},
           {bar_left, legend_y + 5.0},
           kTextColour,
           1);
      Line(&canvas,
           {bar_right, legend_y - 5.0},
           {bar_right, legend_y + 5.0},
           kTextColour,
           1);
      PutText(&canvas,
              scale_text(long_scale),
              cv::Point(static_cast<int>(bar_left) - 8, legend_y),
              Align::kRight);
    }
    return canvas;
  });
}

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
