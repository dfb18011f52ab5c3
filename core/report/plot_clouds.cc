// PlotCloudViews: two point clouds in three principal-axis views.

#include "core/geometry/point_cloud.h"
#include "core/report/plot_canvas.h"
#include "core/report/plots.h"

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace calib {

using plot_internal::Align;
using plot_internal::DrawScaleBar;
using plot_internal::FitProjectors;
using plot_internal::FitText;
using plot_internal::FittingCaption;
using plot_internal::Fixed;
using plot_internal::Guarded;
using plot_internal::kAxisColour;
using plot_internal::kHighlightOrange;
using plot_internal::kInlierBlue;
using plot_internal::kOutlierRed;
using plot_internal::kPanelBorder;
using plot_internal::kShift;
using plot_internal::kSmallTextScale;
using plot_internal::kTextColour;
using plot_internal::kTextScale;
using plot_internal::kTitleScale;
using plot_internal::kWhite;
using plot_internal::Line;
using plot_internal::Projector;
using plot_internal::PutText;
using plot_internal::ScaleBarLength;
using plot_internal::TextSize;
using plot_internal::View3d;

namespace {

// The clouds: the report's blue, and the highlight orange.
const cv::Scalar& kCloudBlue = kInlierBlue;
const cv::Scalar& kCloudOrange = kHighlightOrange;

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

// The legend row of PlotCloudViews over its panels: each cloud's swatch,
// label and `num_points` (with `num_shown` when thinned), the skipped
// points, and the scale bar of `px_per_m` at the right; shortened as said
// inside when the row does not fit.
void DrawCloudsLegend(cv::Mat* canvas,
                      const std::string& first_label,
                      const std::string& second_label,
                      const size_t (&num_points)[2],
                      const size_t (&num_shown)[2],
                      int skipped,
                      double px_per_m) {
  const int canvas_width = canvas->cols;
  const cv::Scalar colours[2] = {kCloudBlue, kCloudOrange};
  // The legend row: the clouds and their counts, skipped points; the scale
  // bar at the right. When that does not fit, the scale text loses its
  // "(all views)", then the counts their "points", then the cloud labels
  // are cut in the middle.
  const int legend_y = 50;
  const auto [bar_m, bar_label] = ScaleBarLength(px_per_m, 120.0);
  const double bar_px = bar_m * px_per_m;
  const double bar_right = canvas_width - 16.0;
  const double bar_left = bar_right - bar_px;
  const bool draw_bar = (num_points[0] > 0 || num_points[1] > 0) &&
                        std::isfinite(bar_px) && bar_px > 0.0 &&
                        bar_px < canvas_width;
  const std::string labels[2] = {
      first_label.empty() ? "first" : first_label,
      second_label.empty() ? "second" : second_label};
  auto counts_text = [&](int c, bool with_word) {
    std::string counts =
        ": " + std::to_string(num_points[c]) + (with_word ? " points" : "");
    if (num_shown[c] < num_points[c]) {
      counts += " (" + std::to_string(num_shown[c]) + " shown)";
    }
    return counts;
  };
  auto scale_text = [&](bool long_text) {
    return long_text ? bar_label + " (all views)" : bar_label;
  };
  auto scale_width = [&](bool long_text) {
    return draw_bar ? static_cast<int>(bar_px) + 8 +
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
  const int available = canvas_width - 32 - note_width;
  const bool long_scale = entries_width(true) + scale_width(true) <= available;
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
    cv::circle(*canvas,
               cv::Point(x + 5, legend_y),
               5,
               colours[c],
               cv::FILLED,
               cv::LINE_AA);
    PutText(canvas, text, cv::Point(x + 16, legend_y), Align::kLeft);
    x += 16 + TextSize(text, kTextScale).width + 24;
  }
  if (skipped > 0) {
    PutText(canvas,
            note,
            cv::Point(x, legend_y),
            Align::kLeft,
            kTextScale,
            kOutlierRed);
    x += note_width;
  }
  if (draw_bar && canvas_width - 16 - scale_width(long_scale) + 24 > x) {
    DrawScaleBar(canvas, bar_left, bar_right, legend_y, scale_text(long_scale));
  }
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
    for (int v = 0; v < 3; ++v) projectors[v].view = &views[v];
    const double px_per_m = FitProjectors(
        [&](const auto& visit) {
          for (const auto& cloud : clouds) {
            for (const Eigen::Vector3d& point : cloud) {
              visit(point - pca.centroid);
            }
          }
        },
        area_width,
        area_height,
        /*margin=*/1.04,
        /*min_extent_m=*/1e-12,
        3,
        projectors);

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
      const std::string& caption = FittingCaption(views[v], panel_width - 16);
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

    const size_t num_points[2] = {clouds[0].size(), clouds[1].size()};
    const size_t num_shown[2] = {shown[0].size(), shown[1].size()};
    DrawCloudsLegend(&canvas,
                     first_label,
                     second_label,
                     num_points,
                     num_shown,
                     skipped,
                     px_per_m);
    return canvas;
  });
}

}  // namespace calib
