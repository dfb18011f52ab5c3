#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// Choosing calibration frames from a video, the way ROS camera_calibration
// does (calibrator.py: get_parameters, is_good_sample, is_slow_moving), plus a
// blur test; docs/detection.md, "Frame selection from video".

// Where a board view lies in the space of views, each in [0, 1]:
//   x, y  the mean of the corners, in an image shrunk on each side by half the
//         board's size b = sqrt(area): x = clamp((mean_x - b / 2) / (width -
//         b), 0, 1) (and y with the height), so that a large board, which
//         cannot move far, still spans [0, 1] (ROS's border handling);
//   size  sqrt(area of the outer quadrilateral / image area);
//   skew  2 |pi / 2 - angle| at the outer quadrilateral's top-right corner
//         (between the first row and the last column), clipped to 1: 0 for a
//         fronto-parallel board, 1 from 30 degrees of shear on.
// The outer quadrilateral joins corners (0, 0), (0, cols - 1), (rows - 1,
// cols - 1), (rows - 1, 0) (row, column) as ROS's _get_outside_corners.
struct BoardCoverage {
  double x = 0.0;
  double y = 0.0;
  double size = 0.0;
  double skew = 0.0;
};

// The coverage of one detection: `corners` are cols * rows entries by board
// position (row-major, as BoardDetection::corners), pixels, std::nullopt for
// corners not seen; `image_size` is (width, height) in pixels. For a partial
// (ChArUco) detection the outer quadrilateral is that of the detected corners'
// extremes on the board: the smallest and largest detected row and column;
// each of its four corners is the detected corner there or, when that corner
// was not seen, the board-to-image homography fitted to all detected corners
// evaluated there (a least-squares DLT). x and y are the mean of the detected
// corners. std::nullopt when the detected corners do not span two rows and two
// columns (fewer than 4 corners, or all on one line), or the homography is
// degenerate. CHECKs that corners has cols * rows entries and image_size is
// positive.
std::optional<BoardCoverage> ComputeBoardCoverage(
    int cols,
    int rows,
    const std::vector<std::optional<Eigen::Vector2d>>& corners,
    const Eigen::Vector2i& image_size);

// ROS's parameter distance: the sum of absolute differences of x, y, size and
// skew.
double CoverageDistance(const BoardCoverage& a, const BoardCoverage& b);

// An estimate of the blur of the board's edges in `gray` (8-bit, 1 channel),
// as the sigma (px) of a Gaussian blur: C / (sqrt(2 pi) g), where C is the
// contrast (95th minus 5th percentile of the grey levels) and g the 99th
// percentile of the gradient magnitude (Sobel), both over the bounding box of
// the detected corners; a blurred step of height C has that largest slope.
// Unlike the variance of the Laplacian it depends neither on the contrast nor
// on the board's size in the image, and little on noise (docs/detection.md,
// "Frame selection from video", has the measurements). A perfectly sharp edge
// reads ~0.8 px (the discrete gradient of a step is at most C / 2 per px), a
// blurred one about sqrt(sigma^2 + 0.8^2). std::nullopt for an empty image,
// a box smaller than 8 px on a side or a contrast below 10 grey levels. CHECKs
// that corners has cols * rows entries and that gray is CV_8UC1 when not empty.
std::optional<double> EstimateBoardBlur(
    const cv::Mat& gray,
    int cols,
    int rows,
    const std::vector<std::optional<Eigen::Vector2d>>& corners);

struct FrameSelectionOptions {
  // A frame is kept only when its CoverageDistance to every kept frame
  // exceeds this (ROS: 0.2, hard-coded there).
  double min_difference = 0.2;
  // Skip a frame when the mean displacement of the corners seen in both it
  // and the previous frame with a detection, divided by the number of frames
  // between the two, exceeds this (px per frame; ROS's max_chessboard_speed,
  // off by default there). A board moving 2 px per frame at 30 fps with a
  // 1/60 s exposure smears each edge by 1 px; that is the default. <= 0 turns
  // the check off.
  double max_speed_px = 2.0;
  // Skip a frame whose EstimateBoardBlur exceeds this (px). Measured on
  // rendered chessboards with 2 grey levels of noise, spacing 15-60 px,
  // contrast 50-190 levels, the estimate reads 0.81-0.86 sharp, 1.10-1.16 at a
  // Gaussian blur sigma of 0.8 px, 1.24-1.32 at 1, 1.60-1.72 at 1.5 and
  // 1.92-2.15 at 2 px. ChArUco corners are still 0.047 px RMS at 1.5 px of
  // blur (charuco.cc), so the default 1.75 keeps blur up to ~1.5 px and skips
  // 2 px and more. Motion blur smears only the edges across the motion and
  // reads lower; max_speed_px is the test for it. <= 0 turns the check off.
  double max_blur_px = 1.75;

  // Whether the options are usable (finite, min_difference >= 0); if not,
  // false with the reason in *error (when not null).
  bool Check(std::string* error) const;
};

// The coverage of the kept frames: for each parameter the smallest and largest
// value kept, and ROS's progress bar (largest - smallest) / range clipped to
// 1, with ROS's ranges x 0.7, y 0.7, size 0.4, skew 0.5.
struct CoverageSummary {
  BoardCoverage min;
  BoardCoverage max;
  BoardCoverage progress;
};

// Offers the frames of a video one by one and says which to keep. Not thread
// safe; one selector per video.
class FrameSelector {
 public:
  // CHECKs that options.Check() holds.
  explicit FrameSelector(const FrameSelectionOptions& options);

  enum class Decision {
    kKeep,     // a new view: use it
    kSimilar,  // within min_difference of a kept frame
    kMoving,   // the board moved faster than max_speed_px since the last
               // detection
    kBlurred,  // EstimateBoardBlur above max_blur_px
    kNoBoard,  // no detection, or one too small for ComputeBoardCoverage
  };

  // Decides on the next frame. `gray`: the frame, 8-bit 1 channel; its size
  // is the image size of the coverage, its pixels are only read by the blur
  // test, which runs last, on frames that passed the others;
  // `corners`: its detection, cols * rows entries by board position (empty =
  // no board). The tests run in the order no board, moving, similar, blurred.
  // Every frame with a detection becomes the reference for the next speed
  // test, whatever the decision. CHECKs that corners is empty or holds cols *
  // rows entries, that gray is not empty when there are corners, and that
  // cols and rows stay the same from frame to frame.
  Decision Offer(const cv::Mat& gray,
                 int cols,
                 int rows,
                 const std::vector<std::optional<Eigen::Vector2d>>& corners);

  // Why the last Offer decided as it did, one line, e.g. "kept (x 0.31, y
  // 0.52, size 0.40, skew 0.05)", "similar to kept frame 3 (distance 0.12 <=
  // 0.2)", "board moving 7.3 px/frame > 2.0", "blurred (edge blur 2.61 px
  // > 2.00)", "no board".
  const std::string& last_reason() const { return last_reason_; }

  int num_kept() const { return static_cast<int>(kept_frames_.size()); }
  // Indices (0-based, counting every Offer) of the kept frames, and their
  // coverage, in the order kept.
  const std::vector<int>& kept_frames() const { return kept_frames_; }
  const std::vector<BoardCoverage>& kept_coverage() const {
    return kept_coverage_;
  }
  // ROS's X / Y / Size / Skew progress over the kept frames; all zero when
  // nothing is kept.
  CoverageSummary Summary() const;

 private:
  FrameSelectionOptions options_;
  int num_offered_ = 0;
  int cols_ = 0;
  int rows_ = 0;
  // The last frame with a detection, for the speed test.
  std::vector<std::optional<Eigen::Vector2d>> previous_corners_;
  int previous_frame_ = -1;
  std::vector<int> kept_frames_;
  std::vector<BoardCoverage> kept_coverage_;
  std::string last_reason_;
};

// "keep", "similar", "moving", "blurred", "no board".
const char* DecisionName(FrameSelector::Decision decision);

}  // namespace calib
