#pragma once

#include "core/geometry/point_pairs.h"
#include "problems/registration/registration_types.h"

#include <optional>
#include <string>

namespace calib::registration {

// target_from_source from point pairs with known correspondences, the
// DESIGN.md way:
//   1. closed form (SeedTargetFromSource, all pairs);
//   2. Ceres refinement, one whitened 3-D residual block per pair wrapped in
//      options.loss, re-run with the point sigma re-estimated from its
//      residuals (2 stages);
//   3. outliers flagged by the options.outlier_sigma rule; covariance of both
//      estimates;
//   4. leave-one-out errors on the inliers.
// `pairs` must have source.size() == target.size() (CHECK). Never throws; on
// degenerate data returns ok == false with the reason.
Result Register(const PointPairs& pairs, const Options& options);

// Step 1 alone: the closed form on all pairs with its least-squares covariance
// (residual variance of all pairs, or options.sigma_m when given). The point
// sets are checked first (CheckPointSet: too few, coincident, collinear,
// non-finite); std::nullopt with the reason in *why on degenerate data.
std::optional<Estimate> Seed(const PointPairs& pairs,
                             const Options& options,
                             std::string* why);

// Steps 2-4 alone, from `seed` (Seed()'s, or any guess of target_from_source
// and scale): the robust refinement, outliers, covariance and leave-one-out
// errors; Result::closed_form is `seed`. `options` must pass Check().
Result Refine(const PointPairs& pairs,
              const Estimate& seed,
              const Options& options);

}  // namespace calib::registration
