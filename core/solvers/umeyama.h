#pragma once

#include "core/geometry/rigid3.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// The least-squares similarity (or rigid transform) that maps `source` onto
// `target`: argmin sum_i |s R source_i + t - target_i|^2.
//
// Arun, Huang & Blostein, "Least-squares fitting of two 3-D point sets", PAMI
// 1987, with the reflection fix and scale of Umeyama, "Least-squares estimation
// of transformation parameters between two point patterns", PAMI 1991, eqs.
// (38)-(42): with centroids mu_s, mu_t and the cross-covariance Sigma = 1/n sum
// (t_i - mu_t)(s_i - mu_s)^T = U D V^T,
//   R = U S V^T, S = diag(1, 1, det(U) det(V)),  s = tr(D S) / sigma_s^2,  t =
//   mu_t - s R mu_s.
// Returns std::nullopt, with the reason in *why (when not null), on degenerate
// input (CheckPointSet on both sets). `scale` receives s (1 unless with_scale);
// it may be null when !with_scale.
std::optional<Rigid3> SeedTargetFromSource(
    const std::vector<Eigen::Vector3d>& source,
    const std::vector<Eigen::Vector3d>& target,
    bool with_scale,
    double* scale,
    std::string* why);

// Whether a point set can fix a rigid transform: at least 3 points, not all
// coincident (spread > 1e-9 m), not collinear (second singular value of the
// centred points above 1e-6 of the first). False with the reason naming `name`
// ("camera points are collinear ...").
bool CheckPointSet(const std::vector<Eigen::Vector3d>& points,
                   const std::string& name,
                   std::string* why);

// The RMS spread of `points` about their centroid along each of their principal
// axes, largest first (m): the square roots of the eigenvalues of the scatter
// matrix CheckPointSet tests, over the number of points. A line has the last
// two near 0, a plane the last one. Zero for an empty set.
Eigen::Vector3d PrincipalSpreads(const std::vector<Eigen::Vector3d>& points);

// Leave-one-out prediction errors: for each i in `subset` (indices into
// source/target), the closed form on subset \ {i} predicts target_i from
// source_i; returns |prediction - target_i| (m). Pairs outside `subset` are
// predicted by the closed form on the whole subset. O(N) in total: sums are
// downdated, one 3x3 SVD per pair. NaN where subset \ {i} is degenerate.
std::vector<double> LeaveOneOutErrors(
    const std::vector<Eigen::Vector3d>& source,
    const std::vector<Eigen::Vector3d>& target,
    const std::vector<bool>& in_subset,
    bool with_scale);

}  // namespace calib
