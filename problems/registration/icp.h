#pragma once

#include "core/geometry/point_cloud.h"
#include "problems/registration/icp_types.h"

namespace calib::registration {

// target_from_source between two clouds by ICP (docs/register.md):
//   1. voxel down-sampling (options.voxel_size_m), target normals estimated
//      when absent (point-to-plane, and always for the constraint check);
//   2. the initial guess (options.init, else the best candidate);
//   3. iterations: nearest target point of each transformed source point (k-d
//      tree, multithreaded), the cut-off and trimming, one step; until a
//      convergence criterion holds;
//   4. the robust Ceres refinement, covariance of both estimates, the
//      constraint check.
// Never throws; ok == false with the reason when the clouds cannot be
// registered (too few points, no correspondence within the cut-off).
IcpResult RegisterIcp(const PointCloud& source,
                      const PointCloud& target,
                      const IcpOptions& options);

}  // namespace calib::registration
