// PlotFrames3d: coordinate frames in an oblique and a top view.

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
using plot_internal::Circle;
using plot_internal::DashedLine;
using plot_internal::DrawScaleBar;
using plot_internal::FitProjectors;
using plot_internal::FitText;
using plot_internal::FittingCaption;
using plot_internal::Guarded;
using plot_internal::kAxisColour;
using plot_internal::kDefaultExtent;
using plot_internal::kFont;
using plot_internal::kHighlightOrange;
using plot_internal::kOutlierRed;
using plot_internal::kPanelBorder;
using plot_internal::kSmallTextScale;
using plot_internal::kTextColour;
using plot_internal::kTextScale;
using plot_internal::kTitleScale;
using plot_internal::kWhite;
using plot_internal::Line;
using plot_internal::Projector;
using plot_internal::PutText;
using plot_internal::ScaleBarLength;
using plot_internal::Shorten;
using plot_internal::TextSize;
using plot_internal::View3d;

namespace {

const cv::Scalar kAxisRed(30, 30, 215);
const cv::Scalar kAxisGreen(0, 165, 0);
const cv::Scalar kAxisBlue(220, 80, 0);
const cv::Scalar kHighlightText(0, 95, 200);
const cv::Scalar kSegmentGrey(140, 140, 140);
const cv::Scalar kOriginDark(50, 50, 50);

constexpr double kDefaultAxisLength = 0.05;
constexpr double kDegree = 3.14159265358979323846 / 180.0;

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

// The legend row of PlotFrames3d over its panels: the axis colours, the
// highlight ring (when any frame is highlighted), the skipped inputs, and the
// scale bar of `px_per_m` at the right (when it fits).
void DrawFramesLegend(cv::Mat* canvas,
                      double px_per_m,
                      bool any_highlight,
                      int skipped_frames,
                      int skipped_segments) {
  const int width = canvas->cols;
  // The legend row: axis colours, highlight, skipped inputs; the scale bar
  // at the right.
  const int legend_y = 50;
  int x = 16;
  const std::pair<const char*, cv::Scalar> axis_entries[3] = {
      {"x", kAxisRed}, {"y", kAxisGreen}, {"z", kAxisBlue}};
  PutText(canvas, "axes:", cv::Point(x, legend_y), Align::kLeft);
  x += TextSize("axes:", kTextScale).width + 10;
  for (const auto& [name, colour] : axis_entries) {
    Line(canvas,
         cv::Point2d(x, legend_y),
         cv::Point2d(x + 20, legend_y),
         colour,
         2);
    PutText(canvas, name, cv::Point(x + 25, legend_y), Align::kLeft);
    x += 25 + TextSize(name, kTextScale).width + 14;
  }
  if (any_highlight) {
    x += 8;
    cv::circle(*canvas,
               cv::Point(x + 8, legend_y),
               8,
               kHighlightOrange,
               2,
               cv::LINE_AA);
    PutText(canvas, "highlighted", cv::Point(x + 22, legend_y), Align::kLeft);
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
    PutText(canvas,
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
    DrawScaleBar(canvas, bar_left, bar_right, legend_y, scale_text);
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
    for (int v = 0; v < 2; ++v) projectors[v].view = &views[v];
    double px_per_m = FitProjectors(
        [&](const auto& visit) {
          for (const Eigen::Vector3d& point : points) visit(point);
        },
        area_width,
        area_height,
        /*margin=*/1.0,
        /*min_extent_m=*/1e-9,
        2,
        projectors);
    // Not closer than the default extent (a lone frame stays small).
    px_per_m =
        std::min(px_per_m, std::min(area_width, area_height) / kDefaultExtent);

    for (int v = 0; v < 2; ++v) {
      Projector& p = projectors[v];
      p.px_per_m = px_per_m;
      p.centre_px = cv::Point2d(area_left + area_width / 2.0,
                                area_top + area_height / 2.0);
      cv::Mat panel = canvas(panels[v]);
      const std::string& caption = FittingCaption(views[v], panel_width - 16);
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

    DrawFramesLegend(
        &canvas, px_per_m, any_highlight, skipped_frames, skipped_segments);
    return canvas;
  });
}

}  // namespace calib
