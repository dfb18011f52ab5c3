#pragma once

#include "core/geometry/point_pairs.h"
#include "problems/registration/registration_types.h"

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

}  // namespace calib::registration
