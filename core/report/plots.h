#pragma once

#include "core/geometry/rigid3.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// PNG pictures for the calibration reports, drawn with OpenCV. Every function
// returns an 8-bit BGR image (CV_8UC3), never throws and never rejects its
// input: empty inputs give an empty chart that still has its title and axes,
// non-finite numbers are skipped, and vectors that differ in length are read up
// to the shortest (a missing `outlier` entry means inlier). Should drawing fail
// anyway (OpenCV out of memory), the result is a white chart with a note.
//
// Charts are 800x500 px, with a title line, axis labels with units and tick
// labels at round numbers (1, 2 or 5 times a power of ten); text is OpenCV's
// Hershey simplex at scale >= 0.45 and lines are anti-aliased, so a chart reads
// at 100% zoom. Pixel coordinates follow docs/conventions.md: (0, 0) is the
// centre of the top-left pixel, x right, y down; charts over the image keep y
// pointing down. Colour maps are OpenCV's COLORMAP_VIRIDIS (dark purple = low,
// yellow = high).

// One view: the image (gray or BGR, any depth; an empty image gives a white
// canvas of `image_size`, or 640x480 when that is not positive), lightened a
// little so the marks stand out and scaled by s = min(1, 1280 / max(width,
// height)). Each observed corner is a small ring (green; red and thicker for
// outliers) and its residual (projected - observed) is an arrow from the corner
// to observed + `magnification` * residual (a non-positive or non-finite
// magnification counts as 1). The image fills the bottom-left of the result;
// above it is a white band with `title` (e.g. "left02.jpg: RMS 0.31 px") and a
// legend "residuals x<magnification>", inlier, outlier. The result is at least
// 480 px wide (white to the right of a narrower image).
cv::Mat DrawViewResiduals(const cv::Mat& image,
                          const Eigen::Vector2i& image_size,
                          const std::vector<Eigen::Vector2d>& observed,
                          const std::vector<Eigen::Vector2d>& residuals,
                          const std::vector<bool>& outlier,
                          double magnification,
                          const std::string& title);

// All residuals (dx, dy) in px as a scatter: inliers blue, outliers red, equal
// axes centred on 0 (dy down, as in the image). The axis range is chosen from
// the inliers (from all points when there is no inlier) and the circle, so the
// inliers stay readable; a point beyond the range is drawn as a red triangle on
// the border, pointing its way. The circle of `circle_radius_px` (e.g. 3 sigma;
// none when not positive) is labelled `circle_label`. The legend at the right
// gives the counts.
cv::Mat PlotResidualScatter(const std::vector<Eigen::Vector2d>& residuals,
                            const std::vector<bool>& outlier,
                            double circle_radius_px,
                            const std::string& circle_label,
                            const std::string& title);

// One bar per label (values in `value_unit`, the y axis label), from 0 (or the
// lowest negative value). The labels are written under the bars when they fit,
// rotated by 90 degrees (cut to ~16 characters) when there are up to ~50 of
// them, and replaced by their 0-based indices at round steps beyond that (the x
// axis then reads "index"). `reference` (e.g. the overall RMS) is a dashed
// horizontal line labelled "<reference_label> <value> <unit>"; bars above
// `highlight_above` are red (the others blue) and the legend says so.
// Non-finite values get no bar.
cv::Mat PlotBars(const std::vector<std::string>& labels,
                 const std::vector<double>& values,
                 const std::string& value_unit,
                 std::optional<double> reference,
                 const std::string& reference_label,
                 std::optional<double> highlight_above,
                 const std::string& title);

// Coverage of the image by `points`: the image (its aspect kept, axes in px) is
// cut into square cells of `cell_px` (a non-positive size means a tenth of the
// shorter side; raised when needed so there are at most 256 x 256 cells); a
// cell's colour is its count of points (viridis, with a colour bar from 1), an
// empty cell is white with the light grey cell grid, so the regions without
// points are obvious. The points are overlaid as small white dots; points
// outside the image are not counted. The legend gives the points and the
// covered cells.
cv::Mat PlotCoverage(const Eigen::Vector2i& image_size,
                     const std::vector<Eigen::Vector2d>& points,
                     int cell_px,
                     const std::string& title);

// A scalar field over the image (distortion magnitude in px, projection
// uncertainty in px, ...) sampled on a grid: values(i, j) is the value at pixel
// (x_j, y_i) with x_j = j * (width - 1) / (cols - 1) and y_i = i * (height - 1)
// / (rows - 1) (a single column or row is constant along that axis). It is
// drawn over the image's aspect (axes in px) as a smooth colour map (bilinear
// between samples), with a colour bar in `unit` and labelled contour lines at a
// few round levels. Where the nearest sample is NaN (or infinite) the field is
// grey and hatched, with a legend `nan_label` ("not invertible" when empty).
// `overlay_points` (e.g. the corners, in px) are drawn as small white dots.
cv::Mat PlotScalarField(const Eigen::Vector2i& image_size,
                        const Eigen::MatrixXd& values,
                        const std::string& unit,
                        const std::string& title,
                        const std::string& nan_label,
                        const std::vector<Eigen::Vector2d>& overlay_points);

// One coordinate frame of PlotFrames3d.
struct PlotFrame {
  Rigid3 world_from_frame;
  std::string label;  // written next to the origin ("" = none)
  // The length of the drawn axes in metres; a non-finite or non-positive
  // length counts as 0.05.
  double axis_length_m = 0.05;
  bool highlight = false;  // thicker axes and an orange ring (an outlier)
};

// A straight line between two points in world coordinates (metres), e.g. the
// link from a gripper to the camera.
struct PlotSegment {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  bool dashed = false;
};

// A sketch of coordinate frames in 3-D (world z up), `width` x `height` px
// (each clamped to [400, 4000]; defaults 900 x 700). Below the title is a
// legend row (axis colours, the highlight ring, skipped inputs) with a scale
// bar at its right; under it are two orthographic views side by side, drawn at
// the same scale: left an oblique view (the viewer 35 degrees from -y towards
// +x and 25 degrees above the xy plane: world x points right and a little down,
// y into the picture to the upper right, z up), right the top view (x right, y
// up). Each frame is its origin (a dark dot) and its x, y and z axes drawn red,
// green and blue from the origin to the tips; far frames are drawn first.
// Segments are grey lines (dashed when asked) under the frames. Both views are
// fitted to the origins, axis tips and segment ends with a margin; when these
// all coincide (or there are none) the views span 0.2 m. Frames with a
// non-finite pose and segments with a non-finite end are skipped (the legend
// counts them). Never throws (see above).
cv::Mat PlotFrames3d(const std::vector<PlotFrame>& frames,
                     const std::vector<PlotSegment>& segments,
                     const std::string& title,
                     int width = 900,
                     int height = 700);

// A histogram of `values` (e.g. ICP residuals in mm) with `bins` bars (clamped
// to [1, 200]) over [0, range_max] when range_max > 0, else over [min(0,
// lowest), highest]; values beyond the range are counted in the last bar (its
// part for them red, the rest blue), which is then labelled "> <range_max>";
// values below 0 then count in the first bar. A bar with any value is at least
// 2 px high, so a lone outlier shows. The y axis is the count. `marker` (e.g.
// the distance cut-off) is a dashed vertical line labelled "<marker_label>
// <value> <unit>" (at the end of the axis, with an arrow, when it is off the
// range). The legend gives the number of values, their median and RMS in
// `unit`. Non-finite values are skipped (and counted in the legend).
cv::Mat PlotHistogram(const std::vector<double>& values,
                      int bins,
                      double range_max,
                      const std::string& unit,
                      std::optional<double> marker,
                      const std::string& marker_label,
                      const std::string& title);

// Two point clouds in one frame (metres), drawn as three orthographic views
// side by side, each a projection along one principal axis of `first` (PCA,
// core/geometry/point_cloud.h; of `second` when `first` is empty; views along
// the smallest-variance axis, then the middle, then the largest, none of them
// mirrored; the view axes are labelled "pc1", "pc2", "pc3"): `first` as small
// blue dots, `second` as smaller orange dots, each randomly (but
// deterministically: identical clouds give identical subsets) thinned to at
// most `max_points` points (all of them when max_points <= 0). The dots of both
// clouds are drawn in one shuffled order, semi-transparent, so where the clouds
// overlap (after a good alignment) both colours show, speckled. All three views
// share one scale, fitted to both clouds with a margin, and a scale bar. The
// legend names the clouds (`first_label`, `second_label`) with their point
// counts. 1200 x 460 px. Empty clouds give empty views; non-finite points are
// skipped (the legend counts them).
cv::Mat PlotCloudViews(const std::vector<Eigen::Vector3d>& first,
                       const std::vector<Eigen::Vector3d>& second,
                       const std::string& first_label,
                       const std::string& second_label,
                       const std::string& title,
                       int max_points = 20000);

// The PNG file bytes of `image` (cv::imencode), to hand to AtomicFileSet; the
// caller writes the file. Empty when the image is empty or cannot be encoded.
std::string EncodePng(const cv::Mat& image);

}  // namespace calib
