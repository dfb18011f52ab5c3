#pragma once

#include "core/geometry/point_cloud.h"
#include "core/report/report.h"
#include "problems/registration/icp_types.h"
#include "problems/registration/registration_report.h"

namespace calib::registration {

// The ICP estimates presented per `options` (frame names, --invert).
PresentedTransform PresentIcpRefined(const IcpResult& result,
                                     const ReportOptions& options);
PresentedTransform PresentIcpClosedForm(const IcpResult& result,
                                        const ReportOptions& options);

// The report of a RegisterIcp run: both estimates side by side with their
// 1-sigma (AddTransformSection), fitness, inlier RMSE, correspondences,
// iterations and the criterion that stopped them, the constraint eigenvalues,
// the starting guesses tried, one row per iteration, warnings, and three
// pictures (PNG bytes in ReportImage::bytes, for the caller to write):
//   residual_histogram.png  distances of the source points to the target
//                           under the refined result, with the cut-off;
//   clouds_before.png       target and source under `before` (identity or
//                           --init: the input as given);
//   clouds_after.png        target and source under the refined result.
// `source` and `target` are the clouds as read (before down-sampling).
Report MakeIcpReport(const PointCloud& source,
                     const PointCloud& target,
                     const Rigid3& before,
                     const IcpResult& result,
                     const IcpOptions& icp_options,
                     const ReportOptions& options);

}  // namespace calib::registration
