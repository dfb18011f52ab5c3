// PlotHistogram.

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
using plot_internal::DashedLine;
using plot_internal::DrawFrame;
using plot_internal::DrawGrid;
using plot_internal::DrawTitle;
using plot_internal::FormatValue;
using plot_internal::Frame;
using plot_internal::Guarded;
using plot_internal::kChartWidth;
using plot_internal::kInlierBlue;
using plot_internal::kOutlierRed;
using plot_internal::kPlotBottom;
using plot_internal::kPlotLeft;
using plot_internal::kPlotTop;
using plot_internal::kReferenceColour;
using plot_internal::kSmallTextScale;
using plot_internal::kTextColour;
using plot_internal::kTextScale;
using plot_internal::MakeAxis;
using plot_internal::PutBoxedText;
using plot_internal::PutCentredText;
using plot_internal::PutText;
using plot_internal::Shorten;
using plot_internal::TextSize;
using plot_internal::WhiteChart;

namespace {

const cv::Scalar kOverflowRed(60, 60, 225);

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
      PutCentredText(&chart, "no values", frame.rect);
    }
    return chart;
  });
}

}  // namespace calib
