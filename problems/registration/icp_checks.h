#pragma once

// The ICP input checks that need the clouds as used (after down-sampling):
// enough points left by the voxel grid, and a source cloud whose shape can fix
// a rigid transform. Part of RegisterIcp (icp.h); separate so that icp.cc stays
// within the file size limit.

#include "core/geometry/point_cloud.h"
#include "problems/registration/icp_types.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace calib::registration {

// A correspondence set needs more pairs than the 6 unknowns; so does a cloud.
inline constexpr int kIcpMinCorrespondences = 6;

// Below this ratio of its second to its first principal spread the source
// cloud is a line to rounding (rank < 2): a rotation about the line is not
// determined at all, and ICP fails.
inline constexpr double kCollinearSourceRatio = 1e-3;

// False with *message when the voxel grid of `voxel_m` (> 0: down-sampled)
// leaves fewer than `min_points` in either cloud: "the voxel size 10 m leaves
// 1 source point (of 2000) and 1 target point (of 2000), fewer than the 6 ICP
// needs: give a smaller voxel size (the target spans 0.62 m)". The message
// names the voxel, not the initial guess, which is not at fault.
bool CheckDownSampledCounts(int num_source_used,
                            int num_target_used,
                            int num_source,
                            int num_target,
                            double voxel_m,
                            double target_diagonal_m,
                            int min_points,
                            std::string* message);

// The shape of the source cloud as used, from its principal spreads
// (PrincipalSpreads, core/solvers/umeyama.h), `name` naming it ("the source
// cloud a.ply"). A line (second spread below kCollinearSourceRatio of the
// first): false with *message. Nearly a line (below kNearlyCollinearRatio):
// a warning, the rotation about it is weak. Planar under kPointToPoint (third
// spread below kNearlyCollinearRatio of the first): a warning, the matches can
// slide within the plane (point-to-plane constrains only the target's normal
// directions, which the target's own constraint check covers). Warnings are
// appended to *warnings.
bool CheckSourceShape(const std::vector<Eigen::Vector3d>& source,
                      const std::string& name,
                      IcpMetric metric,
                      std::vector<std::string>* warnings,
                      std::string* message);

// CheckPointSet (core/solvers/umeyama.h) on the target, then the source cloud:
// false with *message naming the cloud by its path, with the principal spreads
// of a line ("the source points are collinear: ... (line.xyz: principal
// spreads 0.0577, 0, 0 m)").
bool CheckPointSets(const PointCloud& source,
                    const PointCloud& target,
                    std::string* message);

// After a failed fine run on clouds down-sampled by a voxel larger than the
// run's starting cut-off `cutoff_m`: result->message says so and how many
// points the voxel left, instead of suggesting --init ("ICP failed: 5
// correspondences within 0.079 m (need 6): the voxel size 10 m is larger than
// the 0.079 m matching distance and leaves 7 source points (of 500) and 8
// target points (of 500): give a smaller voxel size"). No change otherwise.
void BlameCoarseVoxel(double cutoff_m, IcpResult* result);

// Both checks on the clouds of RegisterIcp: `source_used` is the source as
// down-sampled, result's counts and voxel size are filled. False with
// result->message; warnings go to result->warnings.
bool CheckCloudsAsUsed(const PointCloud& source,
                       const PointCloud& target,
                       const std::vector<Eigen::Vector3d>& source_used,
                       const IcpOptions& options,
                       IcpResult* result);

}  // namespace calib::registration
