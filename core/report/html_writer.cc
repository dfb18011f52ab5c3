#include "core/optim/robust_scale.h"
#include "core/report/number_format.h"
#include "core/report/report_format.h"
#include "core/report/report_writers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace calib {
namespace {

using report_internal::FormatCell;
using report_internal::FormatGeneral;
using report_internal::FormatNumber;
using report_internal::FormatSigma;
using report_internal::TableCell;
using report_internal::TableFlagged;
using report_internal::TableLabel;
using report_internal::TableRows;

// At most this many rows of a residual table (or outliers) go into the page,
// fewer when the caller's bound is smaller; report.json holds more.
constexpr size_t kMaxHtmlTableRows = 500;
// Tables with more rows than this scroll inside a box of about that height.
constexpr size_t kMaxUnscrolledRows = 40;
// Above this many rows a bar per row is thinner than half a pixel and the page
// grows by ~100 bytes per row: the chart becomes a histogram of the column
// instead.
constexpr size_t kMaxBarChartRows = 2000;
constexpr int kHistogramBins = 60;

// Chart geometry in SVG user units (the SVG scales to the page width).
constexpr double kChartWidth = 960.0;
constexpr double kChartHeight = 300.0;
constexpr double kPlotLeft = 72.0;
// The right margin holds the median's label, clear of the bars.
constexpr double kPlotRight = 872.0;
constexpr double kPlotTop = 24.0;
constexpr double kPlotBottom = 246.0;

// Text escaped for HTML element content and double- or single-quoted attribute
// values.
std::string Escape(const std::string& text) {
  std::string result;
  result.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        result += "&amp;";
        break;
      case '<':
        result += "&lt;";
        break;
      case '>':
        result += "&gt;";
        break;
      case '"':
        result += "&quot;";
        break;
      case '\'':
        result += "&#39;";
        break;
      default:
        result += c;
    }
  }
  return result;
}

// An id attribute value from a table name: letters, digits, '-' and '_' kept,
// the rest '-'.
std::string IdFromName(const std::string& name) {
  std::string id;
  for (unsigned char c : name) {
    id += std::isalnum(c) || c == '-' || c == '_' ? static_cast<char>(c) : '-';
  }
  return id;
}

// RFC 4648 base64 with padding.
std::string Base64Encode(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string result;
  result.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned int chunk = (static_cast<unsigned char>(bytes[i]) << 16) |
                               (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                               static_cast<unsigned char>(bytes[i + 2]);
    result += kAlphabet[(chunk >> 18) & 0x3F];
    result += kAlphabet[(chunk >> 12) & 0x3F];
    result += kAlphabet[(chunk >> 6) & 0x3F];
    result += kAlphabet[chunk & 0x3F];
  }
  const size_t rest = bytes.size() - i;
  if (rest > 0) {
    unsigned int chunk = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) chunk |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    result += kAlphabet[(chunk >> 18) & 0x3F];
    result += kAlphabet[(chunk >> 12) & 0x3F];
    result += rest == 2 ? kAlphabet[(chunk >> 6) & 0x3F] : '=';
    result += '=';
  }
  return result;
}

std::optional<std::string> ReadFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return std::nullopt;
  std::string content((std::istreambuf_iterator<char>(file)),
                      std::istreambuf_iterator<char>());
  if (file.bad()) return std::nullopt;
  return content;
}

// The MIME type of an image from its extension; PNG when unknown (the report
// writes PNGs).
std::string ImageMimeType(const std::string& path) {
  std::string extension;
  const size_t dot = path.rfind('.');
  if (dot != std::string::npos) extension = path.substr(dot + 1);
  for (char& c : extension)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == "jpg" || extension == "jpeg") return "image/jpeg";
  if (extension == "gif") return "image/gif";
  if (extension == "svg") return "image/svg+xml";
  if (extension == "webp") return "image/webp";
  return "image/png";
}

// An SVG coordinate: one decimal is finer than a device pixel at any sensible
// zoom and keeps a chart with thousands of bars small.
std::string Coord(double value) { return FormatFixed(value, 1); }

// "Nice" tick positions (1, 2 or 5 times a power of ten) covering [lo, hi] with
// about `target` intervals; the returned range [*nice_lo, *nice_hi] is the
// ticks' extent.
std::vector<double> NiceTicks(
    double lo, double hi, int target, double* nice_lo, double* nice_hi) {
  if (!(hi > lo)) {
    const double pad = lo == 0.0 ? 1.0 : std::abs(lo) * 0.5;
    lo -= pad;
    hi += pad;
  }
  const double raw_step = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw_step)));
  const double fraction = raw_step / magnitude;
  const double step = (fraction <= 1.0   ? 1.0
                       : fraction <= 2.0 ? 2.0
                       : fraction <= 5.0 ? 5.0
                                         : 10.0) *
                      magnitude;
  *nice_lo = std::floor(lo / step + 1e-9) * step;
  *nice_hi = std::ceil(hi / step - 1e-9) * step;
  std::vector<double> ticks;
  for (double tick = *nice_lo; tick <= *nice_hi + 0.5 * step; tick += step) {
    ticks.push_back(std::abs(tick) < 1e-12 * step ? 0.0 : tick);
  }
  return ticks;
}

std::string Truncate(const std::string& text, size_t max_chars) {
  if (text.size() <= max_chars) return text;
  return text.substr(0, max_chars - 1) + "\xE2\x80\xA6";  // U+2026 ellipsis
}

// Axes, gridlines, tick labels and axis titles shared by both charts.
// `y_to_svg` maps a data value on the y axis to an SVG coordinate.
template <typename YToSvg>
void WriteYAxis(const std::vector<double>& y_ticks,
                const YToSvg& y_to_svg,
                const std::string& y_title,
                std::ostringstream* svg) {
  for (double tick : y_ticks) {
    const std::string y = Coord(y_to_svg(tick));
    *svg << "<line class=\"grid\" x1=\"" << Coord(kPlotLeft) << "\" x2=\""
         << Coord(kPlotRight) << "\" y1=\"" << y << "\" y2=\"" << y << "\"/>"
         << "<text class=\"tick\" x=\"" << Coord(kPlotLeft - 6) << "\" y=\""
         << y << "\" dy=\"0.32em\" text-anchor=\"end\">"
         << Escape(FormatGeneral(tick)) << "</text>\n";
  }
  const double middle = 0.5 * (kPlotTop + kPlotBottom);
  *svg << "<text class=\"axis-title\" transform=\"translate(16,"
       << Coord(middle) << ") rotate(-90)\" text-anchor=\"middle\">"
       << Escape(y_title) << "</text>\n";
}

void WriteXTitle(const std::string& x_title, std::ostringstream* svg) {
  *svg << "<text class=\"axis-title\" x=\""
       << Coord(0.5 * (kPlotLeft + kPlotRight)) << "\" y=\""
       << Coord(kChartHeight - 8) << "\" text-anchor=\"middle\">"
       << Escape(x_title) << "</text>\n";
}

void OpenSvg(const std::string& aria_label, std::ostringstream* svg) {
  *svg << "<svg class=\"chart\" viewBox=\"0 0 " << Coord(kChartWidth) << " "
       << Coord(kChartHeight) << "\" role=\"img\" aria-label=\""
       << Escape(aria_label) << "\" xmlns=\"http://www.w3.org/2000/svg\">\n";
}

// One bar per row of column 0, flagged rows red, a dashed line at the median.
std::string BarChart(const ReportTable& table,
                     const report_internal::ColumnFormat& format,
                     double median) {
  const size_t num_rows = TableRows(table);
  const std::string& column = table.columns[0];
  const std::string& unit = format.unit;
  double lo = 0.0;
  double hi = 0.0;
  for (size_t i = 0; i < num_rows; ++i) {
    const double value = TableCell(table, i, 0);
    if (!std::isfinite(value)) continue;
    lo = std::min(lo, value);
    hi = std::max(hi, value);
  }
  double y_lo = 0.0;
  double y_hi = 0.0;
  const std::vector<double> y_ticks = NiceTicks(lo, hi, 5, &y_lo, &y_hi);
  const auto y_to_svg = [&](double value) {
    return kPlotBottom -
           (value - y_lo) / (y_hi - y_lo) * (kPlotBottom - kPlotTop);
  };

  std::ostringstream svg;
  OpenSvg("bar chart of " + column + " per " + table.label_column, &svg);
  WriteYAxis(y_ticks, y_to_svg, column, &svg);

  const double slot = (kPlotRight - kPlotLeft) / static_cast<double>(num_rows);
  // A gap between bars while they are wide enough to show one; touching bars
  // below that.
  const double bar_width = slot >= 4.0 ? std::min(slot * 0.75, 48.0) : slot;
  const double zero_y = y_to_svg(0.0);
  // Flagged rows last, so a thin red bar is drawn over its neighbours, and at
  // least 1.5 units wide, so it stays visible among thousands of bars.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < num_rows; ++i) {
      const bool flagged = TableFlagged(table, i);
      if (flagged != (pass == 1)) continue;
      const double value = TableCell(table, i, 0);
      if (!std::isfinite(value)) continue;
      const double width = flagged ? std::max(bar_width, 1.5) : bar_width;
      const double x =
          kPlotLeft + slot * (static_cast<double>(i) + 0.5) - 0.5 * width;
      const double y_value = y_to_svg(value);
      // A bar of at least one unit, so a zero residual is still seen to exist.
      double top = std::min(y_value, zero_y);
      double height = std::abs(y_value - zero_y);
      if (height < 1.0) {
        height = 1.0;
        if (value >= 0) top = zero_y - 1.0;
      }
      svg << "<rect class=\"" << (flagged ? "bar flagged" : "bar") << "\" x=\""
          << Coord(x) << "\" y=\"" << Coord(top) << "\" width=\""
          << Coord(width) << "\" height=\"" << Coord(height) << "\"><title>"
          << Escape(TableLabel(table, i)) << ": "
          << Escape(FormatCell(format, value))
          << (unit.empty() ? "" : " " + Escape(unit))
          << (flagged ? " (flagged)" : "") << "</title></rect>";
      if (flagged) {
        // A marker under the axis too: a flagged row is found even when its bar
        // is tiny.
        svg << "<path class=\"marker\" d=\"M" << Coord(x + 0.5 * width) << " "
            << Coord(kPlotBottom + 3) << "l-4 7h8z\"/>";
      }
    }
  }
  svg << "\n<line class=\"axis\" x1=\"" << Coord(kPlotLeft) << "\" x2=\""
      << Coord(kPlotRight) << "\" y1=\"" << Coord(zero_y) << "\" y2=\""
      << Coord(zero_y) << "\"/>\n";
  if (std::isfinite(median)) {
    const std::string y = Coord(y_to_svg(median));
    svg << "<line class=\"median\" x1=\"" << Coord(kPlotLeft) << "\" x2=\""
        << Coord(kPlotRight) << "\" y1=\"" << y << "\" y2=\"" << y << "\"/>"
        << "<text class=\"median-label\" x=\"" << Coord(kPlotRight + 6)
        << "\" y=\"" << y << "\" dy=\"-0.2em\">median<tspan x=\""
        << Coord(kPlotRight + 6) << "\" dy=\"1.2em\">"
        << Escape(FormatCell(format, median)) << "</tspan></text>\n";
  }
  // About eight row labels under the axis, evenly spaced.
  const size_t label_step = std::max<size_t>(1, (num_rows + 7) / 8);
  const size_t max_label_chars = num_rows <= 4 ? 28 : 16;
  for (size_t i = 0; i < num_rows; i += label_step) {
    const double x = kPlotLeft + slot * (static_cast<double>(i) + 0.5);
    svg << "<text class=\"tick\" x=\"" << Coord(x) << "\" y=\""
        << Coord(kPlotBottom + 24) << "\" text-anchor=\"middle\">"
        << Escape(Truncate(TableLabel(table, i), max_label_chars)) << "</text>";
  }
  svg << "\n";
  WriteXTitle(table.label_column.empty() ? "row" : table.label_column, &svg);
  svg << "</svg>\n";
  return svg.str();
}

// A histogram of column 0: unflagged counts blue, flagged counts stacked in
// red, a dashed vertical line at the median.
std::string Histogram(const ReportTable& table,
                      const report_internal::ColumnFormat& format,
                      double median) {
  const size_t num_rows = TableRows(table);
  const std::string& column = table.columns[0];
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < num_rows; ++i) {
    const double value = TableCell(table, i, 0);
    if (!std::isfinite(value)) continue;
    lo = std::min(lo, value);
    hi = std::max(hi, value);
  }
  if (!(lo <= hi)) return "";
  double x_lo = 0.0;
  double x_hi = 0.0;
  const std::vector<double> x_ticks = NiceTicks(lo, hi, 8, &x_lo, &x_hi);
  const double bin_width = (x_hi - x_lo) / kHistogramBins;
  std::vector<size_t> plain(kHistogramBins, 0);
  std::vector<size_t> flagged(kHistogramBins, 0);
  for (size_t i = 0; i < num_rows; ++i) {
    const double value = TableCell(table, i, 0);
    if (!std::isfinite(value)) continue;
    const int bin = std::clamp(
        static_cast<int>((value - x_lo) / bin_width), 0, kHistogramBins - 1);
    (TableFlagged(table, i) ? flagged : plain)[bin]++;
  }
  size_t max_count = 1;
  for (int b = 0; b < kHistogramBins; ++b) {
    max_count = std::max(max_count, plain[b] + flagged[b]);
  }
  double y_lo = 0.0;
  double y_hi = 0.0;
  const std::vector<double> y_ticks =
      NiceTicks(0.0, static_cast<double>(max_count), 5, &y_lo, &y_hi);
  const auto y_to_svg = [&](double count) {
    return kPlotBottom -
           (count - y_lo) / (y_hi - y_lo) * (kPlotBottom - kPlotTop);
  };
  const auto x_to_svg = [&](double value) {
    return kPlotLeft +
           (value - x_lo) / (x_hi - x_lo) * (kPlotRight - kPlotLeft);
  };

  std::ostringstream svg;
  OpenSvg("histogram of " + column, &svg);
  WriteYAxis(y_ticks, y_to_svg, "rows", &svg);
  const double slot = (kPlotRight - kPlotLeft) / kHistogramBins;
  for (int b = 0; b < kHistogramBins; ++b) {
    const double bin_lo = x_lo + b * bin_width;
    const std::string tooltip =
        "[" + FormatGeneral(bin_lo) + ", " + FormatGeneral(bin_lo + bin_width) +
        "): " + std::to_string(plain[b] + flagged[b]) + " rows" +
        (flagged[b] > 0 ? ", " + std::to_string(flagged[b]) + " flagged"
                        : std::string());
    const double x = kPlotLeft + slot * b + 0.5;
    const double width = slot - 1.0;
    double base = kPlotBottom;
    // A non-empty bin is at least 2 units high, so a single flagged row among
    // 100000 shows.
    for (int part = 0; part < 2; ++part) {
      const size_t count = part == 0 ? plain[b] : flagged[b];
      if (count == 0) continue;
      const double height =
          std::max(2.0, kPlotBottom - y_to_svg(static_cast<double>(count)));
      svg << "<rect class=\"" << (part == 1 ? "bar flagged" : "bar")
          << "\" x=\"" << Coord(x) << "\" y=\"" << Coord(base - height)
          << "\" width=\"" << Coord(width) << "\" height=\"" << Coord(height)
          << "\"><title>" << Escape(tooltip) << "</title></rect>";
      base -= height;
    }
  }
  svg << "\n<line class=\"axis\" x1=\"" << Coord(kPlotLeft) << "\" x2=\""
      << Coord(kPlotRight) << "\" y1=\"" << Coord(kPlotBottom) << "\" y2=\""
      << Coord(kPlotBottom) << "\"/>\n";
  for (double tick : x_ticks) {
    svg << "<text class=\"tick\" x=\"" << Coord(x_to_svg(tick)) << "\" y=\""
        << Coord(kPlotBottom + 24) << "\" text-anchor=\"middle\">"
        << Escape(FormatGeneral(tick)) << "</text>";
  }
  svg << "\n";
  if (std::isfinite(median)) {
    const std::string x = Coord(x_to_svg(median));
    svg << "<line class=\"median\" x1=\"" << x << "\" x2=\"" << x << "\" y1=\""
        << Coord(kPlotTop) << "\" y2=\"" << Coord(kPlotBottom) << "\"/>"
        << "<text class=\"median-label\" x=\"" << x << "\" y=\""
        << Coord(kPlotTop - 8) << "\" text-anchor=\"middle\">median "
        << Escape(FormatCell(format, median)) << "</text>\n";
  }
  WriteXTitle(column, &svg);
  svg << "</svg>\n";
  return svg.str();
}

constexpr char kStyle[] = R"css(
:root {
  --text: #1f2937; --muted: #6b7280; --line: #e5e7eb; --soft: #f9fafb;
  --accent: #2563eb; --bar: #60a5fa; --red: #dc2626; --red-soft: #fef2f2;
  --amber: #b45309; --amber-soft: #fffbeb; --green: #15803d; --green-soft: #f0fdf4;
}
* { box-sizing: border-box; }
html { background: #f3f4f6; }
body {
  margin: 0 auto; max-width: 1120px; padding: 24px 32px 48px; background: #fff;
  color: var(--text); font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto,
  "Helvetica Neue", Arial, sans-serif; min-height: 100vh;
}
code, pre, .mono { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas,
  "DejaVu Sans Mono", "Liberation Mono", monospace; font-size: 13px; }
header { border-bottom: 1px solid var(--line); padding-bottom: 16px; margin-bottom: 8px; }
h1 { font-size: 26px; margin: 0 0 8px; letter-spacing: -0.01em; }
h2 { font-size: 19px; margin: 32px 0 12px; padding-bottom: 6px;
  border-bottom: 1px solid var(--line); }
h3 { font-size: 16px; margin: 24px 0 4px; }
h3 .count { color: var(--muted); font-weight: normal; font-size: 14px; }
.command { margin: 0; padding: 8px 12px; background: var(--soft); border: 1px solid var(--line);
  border-radius: 6px; white-space: pre-wrap; overflow-wrap: anywhere; }
.summary { margin: 12px 0 0; display: flex; flex-wrap: wrap; gap: 8px; }
.chip { display: inline-block; padding: 2px 10px; border-radius: 999px; font-size: 13px;
  background: var(--soft); border: 1px solid var(--line); color: var(--text);
  text-decoration: none; }
.chip.warn { background: var(--amber-soft); border-color: #fcd34d; color: var(--amber); }
.chip.bad { background: var(--red-soft); border-color: #fca5a5; color: var(--red); }
.chip.good { background: var(--green-soft); border-color: #86efac; color: var(--green); }
nav { margin-top: 12px; font-size: 14px; display: flex; flex-wrap: wrap; gap: 2px 14px; }
nav a { color: var(--accent); text-decoration: none; }
nav a:hover { text-decoration: underline; }
.caption { color: var(--muted); margin: 0 0 8px; }
ul.notes { margin: 0; padding-left: 20px; }
ul.notes li { margin: 2px 0; }
.matrices { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
.matrices figure { max-width: 100%; }
figure { margin: 0; }
figure.matrix { border: 1px solid var(--line); border-radius: 6px; padding: 10px 14px; }
figure.matrix figcaption { font-weight: 600; }
figure.matrix figcaption .dims { color: var(--muted); font-weight: normal; margin-left: 6px; }
figure.matrix .description { color: var(--muted); font-size: 13px; margin: 2px 0 6px; }
figure.matrix pre { margin: 0; overflow-x: auto; line-height: 1.45; }
.table-wrap { overflow-x: auto; }
table { border-collapse: collapse; font-size: 14px; margin: 4px 0 8px; }
th, td { padding: 4px 12px; border-bottom: 1px solid var(--line); text-align: left;
  vertical-align: top; }
thead th { background: var(--soft); font-weight: 600; border-bottom: 2px solid var(--line);
  white-space: nowrap; }
thead th.span { text-align: center; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.sigma { color: var(--muted); font-variant-numeric: tabular-nums; white-space: nowrap;
  padding-left: 0; }
td.unit { color: var(--muted); }
tr.group th { background: #fff; color: var(--accent); font-size: 12px; text-transform: uppercase;
  letter-spacing: 0.06em; padding-top: 10px; border-bottom: 1px solid var(--line); }
.table-wrap.scroll { max-height: 720px; overflow-y: auto; border: 1px solid var(--line);
  border-radius: 6px; display: inline-block; max-width: 100%; }
.table-wrap.scroll table { margin: 0; }
.table-wrap.scroll thead th { position: sticky; top: 0; z-index: 1; }
table.residuals { font-size: 13px; }
table.residuals td { padding: 2px 12px; }
tr.flagged td { background: var(--red-soft); }
tr.flagged td:first-child { box-shadow: inset 3px 0 0 var(--red); }
tr.gap td { color: var(--muted); text-align: center; background: var(--soft); font-size: 12px; }
tr.stat td { background: var(--soft); color: var(--muted); }
tr.stat.first td { border-top: 2px solid #d1d5db; }
.badge { display: inline-block; padding: 0 8px; border-radius: 999px; font-size: 12px;
  font-weight: 600; }
.badge.bad { background: var(--red); color: #fff; }
.badge.good { background: var(--green-soft); color: var(--green); border: 1px solid #86efac; }
.metrics { display: grid; grid-template-columns: repeat(auto-fill, minmax(190px, 1fr));
  gap: 12px; }
.metric { border: 1px solid var(--line); border-radius: 6px; padding: 10px 14px; }
.metric .name { font-size: 13px; color: var(--muted); overflow-wrap: anywhere; }
.metric .value { font-size: 22px; font-weight: 600; font-variant-numeric: tabular-nums; }
.metric .value .unit { font-size: 14px; color: var(--muted); font-weight: normal;
  margin-left: 4px; }
.metric .description { font-size: 13px; color: var(--muted); }
.chart-box { border: 1px solid var(--line); border-radius: 6px; padding: 8px 8px 4px;
  margin: 8px 0; }
svg.chart { display: block; width: 100%; height: auto; }
svg.chart .grid { stroke: #eef0f3; stroke-width: 1; }
svg.chart .axis { stroke: #9ca3af; stroke-width: 1; }
svg.chart .bar { fill: var(--bar); }
svg.chart .bar:hover { fill: var(--accent); }
svg.chart .bar.flagged, svg.chart .marker { fill: var(--red); }
svg.chart .median { stroke: #111827; stroke-width: 1.2; stroke-dasharray: 6 4; }
svg.chart .median-label { font-size: 12px; fill: #111827; }
svg.chart text { font-family: system-ui, -apple-system, "Segoe UI", Roboto, Arial, sans-serif; }
svg.chart .tick { font-size: 11px; fill: var(--muted); }
svg.chart .axis-title { font-size: 12px; fill: var(--text); }
.legend { font-size: 13px; color: var(--muted); margin: 2px 4px 4px; display: flex;
  flex-wrap: wrap; gap: 16px; }
.swatch { display: inline-block; width: 10px; height: 10px; margin-right: 5px;
  vertical-align: -1px; border-radius: 2px; }
.swatch.bar { background: var(--bar); }
.swatch.flagged { background: var(--red); }
.swatch.median { width: 18px; height: 0; border-top: 2px dashed #111827; border-radius: 0;
  vertical-align: 3px; }
.note { color: var(--muted); font-size: 13px; margin: 4px 0 0; }
.warnings { list-style: none; margin: 0; padding: 0; }
.warnings li { background: var(--amber-soft); border: 1px solid #fcd34d; border-left: 4px solid
  #f59e0b; border-radius: 4px; padding: 8px 12px; margin: 6px 0; color: #78350f; }
.missing { background: var(--red-soft); border: 1px dashed #fca5a5; color: var(--red);
  border-radius: 6px; padding: 16px; }
figure.image { margin: 12px 0; }
figure.image img { max-width: 100%; height: auto; border: 1px solid var(--line);
  border-radius: 4px; }
figure.image figcaption { color: var(--muted); font-size: 13px; margin-top: 4px; }
pre.brief { margin: 0; white-space: pre-wrap; font-size: 12px; color: var(--muted); }
footer { margin-top: 40px; padding-top: 12px; border-top: 1px solid var(--line);
  color: var(--muted); font-size: 12px; }
@media (max-width: 640px) { body { padding: 16px 14px 32px; } }
@media print {
  html { background: #fff; } body { padding: 0; } nav { display: none; }
  .table-wrap.scroll { max-height: none; overflow: visible; border: 0; }
}
)css";

class HtmlWriter {
 public:
  HtmlWriter(const Report& report,
             const std::string& image_folder,
             size_t max_rows)
      : report_(report),
        image_folder_(image_folder),
        max_rows_(max_rows == 0 ? kMaxHtmlTableRows
                                : std::min(max_rows, kMaxHtmlTableRows)) {}

  std::string Write() {
    const std::string title =
        report_.title.empty() ? "calib report" : report_.title;
    out_ << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta "
            "charset=\"utf-8\">\n"
         << "<meta name=\"viewport\" content=\"width=device-width, "
            "initial-scale=1\">\n"
         << "<title>" << Escape(title) << "</title>\n<style>" << kStyle
         << "</style>\n"
         << "</head>\n<body>\n";
    WriteHeader(title);
    out_ << "<main>\n";
    WriteNotes();
    WriteMatrices();
    WriteValues();
    WriteMetrics();
    WriteTables();
    WriteImages();
    WriteOutliers();
    WriteWarnings();
    WriteSolverRuns();
    WriteInputs();
    out_ << "</main>\n<footer>Written by calib &middot; report schema version "
         << Report::kSchemaVersion
         << " &middot; every row and covariance is in report.json"
         << "</footer>\n</body>\n</html>\n";
    return out_.str();
  }

 private:
  void WriteHeader(const std::string& title) {
    out_ << "<header>\n<h1>" << Escape(title) << "</h1>\n";
    if (!report_.command_line.empty()) {
      out_ << "<pre class=\"command\">" << Escape(report_.command_line)
           << "</pre>\n";
    }
    // At-a-glance chips: does the result stand, and where to look first.
    out_ << "<div class=\"summary\">";
    bool all_usable = !report_.solver_runs.empty();
    for (const ReportSolverRun& run : report_.solver_runs)
      all_usable = all_usable && run.usable;
    if (!report_.solver_runs.empty()) {
      out_
          << (all_usable
                  ? "<a class=\"chip good\" href=\"#solver\">solver: usable</a>"
                  : "<a class=\"chip bad\" href=\"#solver\">solver: NOT "
                    "usable</a>");
    }
    for (const ReportMetric& metric : report_.metrics) {
      if (metric.name.rfind("rms", 0) != 0)
        continue;  // the headline RMS figures only
      out_ << "<a class=\"chip\" href=\"#metrics\">" << Escape(metric.name)
           << " " << Escape(FormatNumber(metric.value, metric.unit)) << " "
           << Escape(metric.unit) << "</a>";
    }
    if (!report_.outliers.empty()) {
      out_ << "<a class=\"chip bad\" href=\"#outliers\">"
           << report_.outliers.size()
           << (report_.outliers.size() == 1 ? " outlier" : " outliers")
           << "</a>";
    }
    if (!report_.warnings.empty()) {
      out_ << "<a class=\"chip warn\" href=\"#warnings\">"
           << report_.warnings.size()
           << (report_.warnings.size() == 1 ? " warning" : " warnings")
           << "</a>";
    }
    out_ << "</div>\n<nav>";
    const auto link = [&](bool present, const char* id, const char* text) {
      if (present) out_ << "<a href=\"#" << id << "\">" << text << "</a>";
    };
    link(!report_.notes.empty(), "notes", "Notes");
    link(!report_.matrices.empty(), "matrices", "Matrices");
    link(!report_.values.empty(), "values", "Values");
    link(!report_.metrics.empty(), "metrics", "Metrics");
    link(!report_.tables.empty(), "residuals", "Residuals");
    link(!report_.images.empty(), "images", "Images");
    link(!report_.outliers.empty(), "outliers", "Outliers");
    link(!report_.warnings.empty(), "warnings", "Warnings");
    link(!report_.solver_runs.empty(), "solver", "Solver");
    link(!report_.inputs.empty(), "inputs", "Inputs");
    out_ << "</nav>\n</header>\n";
  }

  void WriteNotes() {
    if (report_.notes.empty()) return;
    out_ << "<section id=\"notes\">\n<h2>Notes</h2>\n<ul class=\"notes\">\n";
    for (const std::string& note : report_.notes)
      out_ << "<li>" << Escape(note) << "</li>\n";
    out_ << "</ul>\n</section>\n";
  }

  void WriteMatrices() {
    if (report_.matrices.empty()) return;
    out_ << "<section id=\"matrices\">\n<h2>Matrices</h2>\n<div "
            "class=\"matrices\">\n";
    for (const ReportMatrix& matrix : report_.matrices) {
      out_ << "<figure class=\"matrix\"><figcaption>" << Escape(matrix.name)
           << "<span class=\"dims\">" << matrix.value.rows() << "&times;"
           << matrix.value.cols() << "</span></figcaption>\n";
      if (!matrix.description.empty()) {
        out_ << "<div class=\"description\">" << Escape(matrix.description)
             << "</div>\n";
      }
      out_ << "<pre>" << Escape(FormatMatrixNumpy(matrix.value))
           << "</pre></figure>\n";
    }
    out_ << "</div>\n</section>\n";
  }

  void WriteValues() {
    if (report_.values.empty()) return;
    bool any_truth = false;
    for (const ReportValue& value : report_.values)
      any_truth = any_truth || value.truth;
    const int num_columns = any_truth ? 7 : 6;
    out_
        << "<section id=\"values\">\n<h2>Closed form vs refined</h2>\n"
        << "<p class=\"caption\">Each value with its 1&sigma; uncertainty, "
           "when known.</p>\n"
        << "<div class=\"table-wrap\"><table "
           "class=\"values\">\n<thead><tr><th>quantity</th>"
        << "<th class=\"span\" colspan=\"2\">closed form &plusmn; 1&sigma;</th>"
        << "<th class=\"span\" colspan=\"2\">refined &plusmn; 1&sigma;</th>"
        << (any_truth ? "<th class=\"num\">truth</th>" : "")
        << "<th>unit</th></tr></thead>\n"
        << "<tbody>\n";
    std::vector<std::string> groups;
    for (const ReportValue& value : report_.values) {
      if (std::find(groups.begin(), groups.end(), value.group) ==
          groups.end()) {
        groups.push_back(value.group);
      }
    }
    const bool show_groups = groups.size() > 1 || !groups[0].empty();
    const auto value_cells = [&](const std::optional<double>& value,
                                 const std::optional<double>& sigma,
                                 const std::string& unit) {
      if (!value) {
        out_ << "<td class=\"num\">&mdash;</td><td class=\"sigma\"></td>";
        return;
      }
      out_ << "<td class=\"num\">" << Escape(FormatNumber(*value, unit))
           << "</td>"
           << "<td class=\"sigma\">";
      if (sigma) out_ << "&plusmn; " << Escape(FormatSigma(*sigma, unit));
      out_ << "</td>";
    };
    for (const std::string& group : groups) {
      if (show_groups) {
        out_ << "<tr class=\"group\"><th colspan=\"" << num_columns << "\">"
             << Escape(group.empty() ? "other" : group) << "</th></tr>\n";
      }
      for (const ReportValue& value : report_.values) {
        if (value.group != group) continue;
        out_ << "<tr><td>" << Escape(value.name) << "</td>";
        value_cells(value.closed_form, value.closed_form_sigma, value.unit);
        value_cells(value.refined, value.refined_sigma, value.unit);
        if (any_truth) {
          out_ << "<td class=\"num\">"
               << (value.truth ? Escape(FormatNumber(*value.truth, value.unit))
                               : "&mdash;")
               << "</td>";
        }
        out_ << "<td class=\"unit\">" << Escape(value.unit) << "</td></tr>\n";
      }
    }
    out_ << "</tbody></table></div>\n</section>\n";
  }

  void WriteMetrics() {
    if (report_.metrics.empty()) return;
    out_ << "<section id=\"metrics\">\n<h2>Metrics</h2>\n<div "
            "class=\"metrics\">\n";
    for (const ReportMetric& metric : report_.metrics) {
      out_ << "<div class=\"metric\"><div class=\"name mono\">"
           << Escape(metric.name) << "</div><div class=\"value\">"
           << Escape(FormatNumber(metric.value, metric.unit));
      if (!metric.unit.empty())
        out_ << "<span class=\"unit\">" << Escape(metric.unit) << "</span>";
      out_ << "</div>";
      if (!metric.description.empty()) {
        out_ << "<div class=\"description\">" << Escape(metric.description)
             << "</div>";
      }
      out_ << "</div>\n";
    }
    out_ << "</div>\n</section>\n";
  }

  void WriteTables() {
    if (report_.tables.empty()) return;
    out_ << "<section id=\"residuals\">\n<h2>Residuals</h2>\n";
    for (const ReportTable& table : report_.tables) WriteTable(table);
    out_ << "</section>\n";
  }

  void WriteTable(const ReportTable& table) {
    const size_t num_rows = TableRows(table);
    const size_t num_flagged = report_internal::CountFlagged(table);
    out_ << "<section class=\"residual-table\" id=\"table-"
         << Escape(IdFromName(table.name)) << "\">\n<h3>" << Escape(table.name)
         << " <span class=\"count\">" << num_rows
         << (num_rows == 1 ? " row" : " rows");
    if (num_flagged > 0) out_ << ", " << num_flagged << " flagged";
    out_ << "</span></h3>\n";
    if (!table.caption.empty())
      out_ << "<p class=\"caption\">" << Escape(table.caption) << "</p>\n";
    if (num_rows == 0) {
      out_ << "<p class=\"note\">No rows.</p>\n</section>\n";
      return;
    }

    std::vector<report_internal::ColumnFormat> formats;
    for (size_t c = 0; c < table.columns.size(); ++c) {
      formats.push_back(report_internal::MakeColumnFormat(table, c));
    }

    if (!table.columns.empty()) WriteChart(table, num_flagged, formats[0]);

    const std::vector<size_t> shown =
        report_internal::SelectRowsToShow(table, max_rows_);
    const std::map<size_t, const ReportOutlier*> outliers =
        report_internal::OutliersByRow(report_, table);
    const report_internal::OutlierColumns outlier_columns =
        report_internal::OutlierColumnsOf(table, outliers, shown);
    const bool has_flag_column = num_flagged > 0;
    const size_t num_columns =
        1 + table.columns.size() + (has_flag_column ? 1 : 0) +
        (outlier_columns.where ? 1 : 0) + (outlier_columns.reason ? 1 : 0);
    // A long table scrolls in its own box (header kept in view), so the
    // sections after it stay a short scroll away.
    out_ << (shown.size() > kMaxUnscrolledRows
                 ? "<div class=\"table-wrap scroll\">"
                 : "<div class=\"table-wrap\">")
         << "<table class=\"residuals\">\n<thead><tr><th>"
         << Escape(table.label_column.empty() ? "row" : table.label_column)
         << "</th>";
    for (const std::string& column : table.columns) {
      out_ << "<th class=\"num\">" << Escape(column) << "</th>";
    }
    if (has_flag_column) out_ << "<th>flag</th>";
    if (outlier_columns.where) out_ << "<th>where</th>";
    if (outlier_columns.reason) out_ << "<th>reason</th>";
    out_ << "</tr></thead>\n<tbody>\n";
    const auto gap_row = [&](size_t skipped) {
      out_ << "<tr class=\"gap\"><td colspan=\"" << num_columns
           << "\">&hellip; " << skipped << (skipped == 1 ? " row" : " rows")
           << " not shown &hellip;</td></tr>\n";
    };
    size_t next = 0;  // the row after the last one written
    for (size_t row : shown) {
      if (row != next) gap_row(row - next);
      next = row + 1;
      const bool flagged = TableFlagged(table, row);
      out_ << (flagged ? "<tr class=\"flagged\">" : "<tr>") << "<td>"
           << Escape(TableLabel(table, row)) << "</td>";
      for (size_t c = 0; c < table.columns.size(); ++c) {
        out_ << "<td class=\"num\">"
             << Escape(FormatCell(formats[c], TableCell(table, row, c)))
             << "</td>";
      }
      if (has_flag_column) {
        out_ << "<td>"
             << (flagged ? "<span class=\"badge bad\">outlier</span>" : "")
             << "</td>";
      }
      const auto outlier = outliers.find(row);
      const bool is_outlier = outlier != outliers.end();
      if (outlier_columns.where) {
        out_ << "<td class=\"mono\">"
             << (is_outlier ? Escape(outlier->second->where) : "") << "</td>";
      }
      if (outlier_columns.reason) {
        out_ << "<td>" << (is_outlier ? Escape(outlier->second->reason) : "")
             << "</td>";
      }
      out_ << "</tr>\n";
    }
    if (next != num_rows) gap_row(num_rows - next);
    // Min / median / max over every row, also those not shown.
    if (!table.columns.empty()) {
      std::vector<std::vector<std::string>> stats(3);
      for (size_t c = 0; c < table.columns.size(); ++c) {
        std::vector<double> column = report_internal::FiniteColumn(table, c);
        if (column.empty()) {
          for (auto& stat : stats) stat.push_back("&mdash;");
          continue;
        }
        const auto [min, max] =
            std::minmax_element(column.begin(), column.end());
        stats[0].push_back(Escape(FormatCell(formats[c], *min)));
        stats[2].push_back(Escape(FormatCell(formats[c], *max)));
        stats[1].push_back(
            Escape(FormatCell(formats[c], MedianAveraged(std::move(column)))));
      }
      const char* const kStatNames[] = {"min", "median", "max"};
      for (int s = 0; s < 3; ++s) {
        out_ << (s == 0 ? "<tr class=\"stat first\"><td>"
                        : "<tr class=\"stat\"><td>")
             << kStatNames[s] << " (all rows)</td>";
        for (const std::string& cell : stats[s])
          out_ << "<td class=\"num\">" << cell << "</td>";
        if (has_flag_column) out_ << "<td></td>";
        for (int k = 0; k < outlier_columns.where + outlier_columns.reason; ++k)
          out_ << "<td></td>";
        out_ << "</tr>\n";
      }
    }
    out_ << "</tbody></table></div>\n";
    if (shown.size() < num_rows) {
      const size_t flagged_left_out =
          num_flagged - report_internal::CountFlagged(table, shown);
      out_ << "<p class=\"note\">Showing " << shown.size() << " of " << num_rows
           << " rows (flagged rows first): " << num_rows - shown.size()
           << " more";
      if (flagged_left_out > 0)
        out_ << ", " << flagged_left_out << " of them flagged,";
      out_ << " in report.json (up to its --max_report_rows).</p>\n";
    }
    out_ << "</section>\n";
  }

  void WriteChart(const ReportTable& table,
                  size_t num_flagged,
                  const report_internal::ColumnFormat& format) {
    const std::string& unit = format.unit;
    const size_t num_rows = TableRows(table);
    std::vector<double> column = report_internal::FiniteColumn(table, 0);
    if (column.empty()) {
      out_ << "<p class=\"note\">No finite values in "
           << Escape(table.columns[0]) << " to chart.</p>\n";
      return;
    }
    const size_t num_finite = column.size();
    const double median = MedianAveraged(std::move(column));
    const bool histogram = num_rows > kMaxBarChartRows;
    out_ << "<div class=\"chart-box\">\n"
         << (histogram ? Histogram(table, format, median)
                       : BarChart(table, format, median))
         << "<div class=\"legend\"><span><span class=\"swatch bar\"></span>"
         << (histogram ? "rows per bin of " : "") << Escape(table.columns[0])
         << (histogram ? "" : " per row") << "</span>";
    if (num_flagged > 0) {
      out_ << "<span><span class=\"swatch flagged\"></span>flagged ("
           << num_flagged << ")</span>";
    }
    out_ << "<span><span class=\"swatch median\"></span>median "
         << Escape(FormatCell(format, median))
         << (unit.empty() ? "" : " " + Escape(unit)) << "</span>";
    if (num_finite < num_rows) {
      out_ << "<span>" << num_rows - num_finite
           << " non-finite not drawn</span>";
    }
    out_ << "</div>\n</div>\n";
  }

  void WriteImages() {
    if (report_.images.empty()) return;
    out_ << "<section id=\"images\">\n<h2>Images</h2>\n";
    for (const ReportImage& image : report_.images) {
      const std::string path =
          image_folder_.empty() ? image.path : image_folder_ + "/" + image.path;
      const std::optional<std::string> bytes =
          image.bytes.empty() ? ReadFile(path)
                              : std::optional<std::string>(image.bytes);
      out_ << "<figure class=\"image\">";
      if (bytes && !bytes->empty()) {
        out_ << "<img src=\"data:" << ImageMimeType(image.path) << ";base64,"
             << Base64Encode(*bytes) << "\" alt=\""
             << Escape(image.caption.empty() ? image.path : image.caption)
             << "\">";
      } else {
        out_ << "<div class=\"missing\">Image not found or empty: <code>"
             << Escape(path) << "</code></div>";
      }
      out_ << "<figcaption>" << Escape(image.caption);
      if (!image.caption.empty()) out_ << " &middot; ";
      out_ << "<code>" << Escape(image.path)
           << "</code></figcaption></figure>\n";
    }
    out_ << "</section>\n";
  }

  // The outliers that are rows of a residual table are shown there, with their
  // reasons, and only counted here; the others are listed, at most max_rows_.
  void WriteOutliers() {
    if (report_.outliers.empty()) return;
    out_ << "<section id=\"outliers\">\n<h2>Outliers <span class=\"count\">("
         << report_.outliers.size() << ")</span></h2>\n";
    const std::vector<const ReportOutlier*> listed =
        report_internal::OutliersOutsideTables(report_);
    const size_t in_tables = report_.outliers.size() - listed.size();
    if (in_tables > 0) {
      out_ << "<p class=\"note\">" << in_tables
           << (in_tables == 1 ? " is a flagged row" : " are flagged rows")
           << " of the <a href=\"#residuals\">residual tables</a>; the rows "
              "shown there give "
           << (in_tables == 1 ? "its reason" : "their reasons") << ".</p>\n";
    }
    if (listed.empty()) {
      out_ << "</section>\n";
      return;
    }
    out_ << "<div class=\"table-wrap\"><table>\n"
         << "<thead><tr><th>where</th><th "
            "class=\"num\">value</th><th>unit</th><th>reason</th>"
         << "</tr></thead>\n<tbody>\n";
    const size_t num_shown = std::min(listed.size(), max_rows_);
    for (size_t i = 0; i < num_shown; ++i) {
      const ReportOutlier& outlier = *listed[i];
      out_ << "<tr><td class=\"mono\">" << Escape(outlier.where)
           << "</td><td class=\"num\">"
           << Escape(FormatNumber(outlier.value, outlier.unit))
           << "</td><td class=\"unit\">" << Escape(outlier.unit) << "</td><td>"
           << Escape(outlier.reason) << "</td></tr>\n";
    }
    out_ << "</tbody></table></div>\n";
    if (num_shown < listed.size()) {
      out_ << "<p class=\"note\">Showing " << num_shown << " of "
           << listed.size() << " outliers: " << listed.size() - num_shown
           << " more in report.json (up to its --max_report_rows).</p>\n";
    }
    out_ << "</section>\n";
  }

  void WriteWarnings() {
    if (report_.warnings.empty()) return;
    out_ << "<section id=\"warnings\">\n<h2>Warnings</h2>\n<ul "
            "class=\"warnings\">\n";
    for (const std::string& warning : report_.warnings) {
      out_ << "<li>" << Escape(warning) << "</li>\n";
    }
    out_ << "</ul>\n</section>\n";
  }

  void WriteSolverRuns() {
    if (report_.solver_runs.empty()) return;
    out_ << "<section id=\"solver\">\n<h2>Solver runs</h2>\n<div "
            "class=\"table-wrap\"><table>\n"
         << "<thead><tr><th>stage</th><th>termination</th><th>result</th>"
         << "<th class=\"num\">iterations</th><th class=\"num\">initial "
            "cost</th>"
         << "<th class=\"num\">final cost</th><th "
            "class=\"num\">time</th></tr></thead>\n<tbody>\n";
    for (const ReportSolverRun& run : report_.solver_runs) {
      out_ << "<tr><td>" << Escape(run.stage) << "</td><td class=\"mono\">"
           << Escape(run.termination) << "</td><td>"
           << (run.usable ? "<span class=\"badge good\">usable</span>"
                          : "<span class=\"badge bad\">not usable</span>")
           << "</td><td class=\"num\">" << run.iterations
           << "</td><td class=\"num\">"
           << Escape(FormatGeneral(run.initial_cost))
           << "</td><td class=\"num\">" << Escape(FormatGeneral(run.final_cost))
           << "</td><td class=\"num\">"
           << Escape(FormatFixedNoNegativeZero(run.time_s, 3))
           << " s</td></tr>\n";
      if (!run.brief_report.empty()) {
        out_ << "<tr><td></td><td colspan=\"6\"><pre class=\"brief\">"
             << Escape(run.brief_report) << "</pre></td></tr>\n";
      }
    }
    out_ << "</tbody></table></div>\n</section>\n";
  }

  void WriteInputs() {
    if (report_.inputs.empty()) return;
    out_ << "<section id=\"inputs\">\n<h2>Inputs</h2>\n<div "
            "class=\"table-wrap\"><table>\n"
         << "<thead><tr><th>input / "
            "option</th><th>value</th></tr></thead>\n<tbody>\n";
    for (const auto& [key, value] : report_.inputs) {
      out_ << "<tr><td>" << Escape(key) << "</td><td class=\"mono\">"
           << Escape(value) << "</td></tr>\n";
    }
    out_ << "</tbody></table></div>\n</section>\n";
  }

  const Report& report_;
  const std::string& image_folder_;
  const size_t max_rows_;  // rows per table and of outliers in the page
  std::ostringstream out_;
};

}  // namespace

std::string ReportToHtml(const Report& report,
                         const std::string& image_folder,
                         size_t max_rows) {
  return HtmlWriter(report, image_folder, max_rows).Write();
}

}  // namespace calib
