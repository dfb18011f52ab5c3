#pragma once

// Thermal-to-RGB calibration: the thermal camera's intrinsics and
// thermal_from_rgb from chessboard corners seen by an RGB-D camera (lifted to
// 3-D with its depth) and by the thermal camera. docs/calib_thermal.md has
// the math; the steps are DESIGN.md's:
//
// 1. Seed. Thermal intrinsics: the guess, or Zhang's closed form on the
//    thermal views (core/solvers/zhang.h; at least 3 frames). Corner order:
//    per frame, PnP (core/solvers/pnp.h: SolvePnPBothCornerOrders, SQPnP +
//    LM on the unprojected rays) of the lifted points against the thermal
//    corners as detected and reversed (the 180-degree ambiguity of
//    a chessboard: the reversed order also fits, with a rotation near 180
//    degrees); the order whose rotation is smaller is kept (it must be under
//    90 degrees). thermal_from_rgb: a robust mean of the per-frame PnP poses.
// 2. Refine. One Ceres problem over all frames: thermal_from_rgb, the thermal
//    intrinsics when free (the `fixed` ones held by SubsetManifold), each
//    corner a thermal reprojection residual; robust loss (two solves, the
//    scale re-estimated), k-sigma outliers, then least squares on the
//    inliers. With depth_sigma_m > 0 each corner's 3-D point is a parameter
//    tied to its RGB pixel and its lifted depth.
// 3. Covariance of thermal_from_rgb and of the free intrinsics, scaled by the
//    residual variance of the final fit.

#include "problems/thermal_rgb/thermal_rgb_types.h"

#include <vector>

namespace calib::thermal_rgb {

// Calibrates from the frames' observations. Never CHECKs on the data: every
// problem with it (too few corners with depth, no seed, a failed solve) is
// ok = false with the message; frames that cannot be used are skipped and
// listed in the warnings. CHECKs nothing else than the types' sizes.
Result Calibrate(const std::vector<FrameObservations>& frames,
                 const Options& options);

// Step 1 of Calibrate alone: the usable frames (FrameResult::used), the seed
// intrinsics (the guess or Zhang), each frame's corner order and PnP pose, the
// seed thermal_from_rgb (their robust mean) and which intrinsics are refined
// (Result::free_params, intrinsics_note). Result::ok is true when a seed was
// found; the refined values, residuals and covariances are empty until
// Refine(). ok == false with the reason as Calibrate().
Result Seed(const std::vector<FrameObservations>& frames,
            const Options& options);

// Steps 2-3 of Calibrate alone, from `seeded` (Seed()'s result on the same
// frames and options; its seed_params, seed_thermal_from_rgb and free_params
// may be replaced by another start): the staged refinement, the optional
// depth-prior stage, the per-frame checks and the covariances.
Result Refine(const std::vector<FrameObservations>& frames,
              const Result& seeded,
              const Options& options);

// A robust mean of poses: iteratively reweighted (weights 1 / distance, so a
// geometric median) around the medoid, the distance being angle / 1 deg +
// translation / 10 mm. The rotation is the normalized weighted sum of the
// sign-aligned quaternions. CHECKs that poses is not empty.
Rigid3 RobustMeanPose(const std::vector<Rigid3>& poses);

}  // namespace calib::thermal_rgb
