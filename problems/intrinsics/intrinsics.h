#pragma once

#include "problems/intrinsics/intrinsics_types.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace calib::intrinsics {

// Calibrates one camera from views of a planar board, the DESIGN.md way
// (docs/calib_camera.md derives each step):
//   1. seed: Zhang's closed form on every usable view (SeedIntrinsics, or
//      SeedKannalaBrandt for kKannalaBrandt4);
//   2. refinement: all intrinsics + one pose per view, one residual block per
//      corner, Ceres with a Schur solver. With a robust loss: two robust
//      solves (the loss scale re-estimated from the first one's residuals),
//      outliers flagged by the options.outlier_sigma rule, then least squares
//      on the inliers. With kNone: least squares on every corner;
//   3. covariance of the intrinsics (and of each pose) from the final stage's
//      Jacobian by the Schur complement, linear in the number of views,
//      scaled by the residual variance with m - n degrees of freedom;
//   4. metrics, checks and the image maps.
// Views with fewer than 4 corners, or whose homography fails, are skipped
// (Result::skipped_views). Never throws; ok == false with the reason when the
// data cannot be calibrated (fewer than 2 usable views, a degenerate seed, a
// failed solve).
Result Calibrate(const PlanarBoard& board,
                 const std::vector<View>& views,
                 const Eigen::Vector2i& image_size,
                 const Options& options);

// Step 1 of Calibrate alone: the usable views (Result::skipped_views says why
// the others are not; Result::view_indices lists the usable ones) and Zhang's
// closed form on them (Result::closed_form: the parameters of options.model,
// one camera_from_board per usable view, RMS). ok == false with the reason as
// Calibrate(); refined and the per-corner results are empty until Refine().
Result Seed(const PlanarBoard& board,
            const std::vector<View>& views,
            const Eigen::Vector2i& image_size,
            const Options& options);

// Steps 2-4 of Calibrate alone, from `seeded` (Seed()'s result, ok; its
// closed_form may be replaced by any start of the same model and views): the
// staged robust refinement, the covariance, the metrics and checks.
Result Refine(const PlanarBoard& board,
              const std::vector<View>& views,
              const Eigen::Vector2i& image_size,
              const Result& seeded,
              const Options& options);

// ROS cameracheck: the given intrinsics checked on views, without solving
// for them. Per view the board pose by PnP (homography of the unprojected
// corners, then Ceres with the intrinsics held), the reprojection error and
// the linearity error.
struct VerifyResult {
  bool ok = false;
  std::string message;
  std::vector<ViewStats> views;
  std::vector<std::string> skipped_views;
  std::vector<CornerResidual> corners;
  ResidualStats all;
};
VerifyResult Verify(CameraModelType model,
                    const std::vector<double>& params,
                    const PlanarBoard& board,
                    const std::vector<View>& views,
                    const SolveOptions& solve);

// ---- Metrics (docs/calib_camera.md "Metrics") ------------------------------

// ROS's linearity error of one view: the corners unprojected with the model
// and mapped back through the pinhole K (undistorted pixels); for each board
// row with at least 3 used corners, the line through its first and last
// corner; the RMS distance (px) of the row's interior corners to their lines,
// over all rows. `use` (empty = all) selects corners. NaN when no row has 3
// used corners, or a corner cannot be unprojected.
double LinearityError(CameraModelType model,
                      const std::vector<double>& params,
                      const PlanarBoard& board,
                      const View& view,
                      const std::vector<bool>& use);

// The 1-sigma pixel error (px, the larger axis of the 2x2 covariance
// J C J^T) of projecting the fixed camera-frame ray `ray` when the parameters
// have covariance C (NumParams square). NaN where the model cannot project
// the ray. Fixed rays in the camera frame: the uncertainty includes that of
// cx, cy themselves (mrcal instead fixes points in the board frame, which
// moves part of it into the poses; docs/calib_camera.md).
double ProjectionSigmaPx(CameraModelType type,
                         const std::vector<double>& params,
                         const Eigen::MatrixXd& covariance,
                         const Eigen::Vector3d& ray);

// The maps of ImageMaps on a grid of `columns` columns (rows by the aspect).
// `covariance` may be empty: projection_sigma_px is then empty.
ImageMaps ComputeImageMaps(CameraModelType model,
                           const std::vector<double>& params,
                           const Eigen::MatrixXd& covariance,
                           const Eigen::Vector2i& image_size,
                           int columns);

// Whether the radial part of the distortion is monotonic from the optical
// axis out to the image corner farthest from the principal point (the radius
// the lens must reach to cover the image): r_d(r) = r (1 + k1 r^2 + ...) for
// the perspective models (rational8: the ratio), theta_d(theta) for
// kKannalaBrandt4. False, with *message saying where it turns, otherwise.
bool RadialDistortionMonotonic(CameraModelType model,
                               const std::vector<double>& params,
                               const Eigen::Vector2i& image_size,
                               std::string* message);

}  // namespace calib::intrinsics
