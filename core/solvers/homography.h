#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// The homography H that maps points of a plane to pixels:
//   [u_i, v_i, 1]^T ~ H [x_i, y_i, 1]^T,
// from N >= 4 correspondences p_on_plane[i] = (x_i, y_i) (any planar frame, for
// a board its z = 0 plane in metres) and pixels[i] = (u_i, v_i) (px).
//
// Normalized DLT, Hartley & Zisserman, "Multiple View Geometry", 2nd ed.,
// Algorithm 4.2: each set is translated to its centroid and scaled
// isotropically so that its mean distance to the origin is sqrt(2)
// (similarities T, T'); the 2N x 9 system A h = 0 of eq. (4.1)/(4.3) on the
// normalized points is solved by the right singular vector of its smallest
// singular value (Algorithm 4.1), and H = T'^-1 H_normalized T (step (iii)).
// This minimizes the algebraic error, not the reprojection error: on noise-free
// data the two agree (exact), on noisy data it differs from the geometric
// optimum by a fraction of the noise (OpenCV's findHomography(method 0) adds a
// Levenberg-Marquardt polish of the reprojection error; our intrinsics
// refinement does that job later).
//
// Scale: H has unit Frobenius norm and its sign makes the homogeneous third
// coordinate w_i = (H [x_i, y_i, 1]^T)(2) positive at every point. For a board
// seen by a camera H = lambda K [r1 r2 t] with lambda > 0, so w_i is lambda
// times the depth of point i, and the pose extraction of core/solvers/zhang.h
// needs no sign guess. (Not H(2,2) = 1: that is undefined when the plane origin
// maps to the line at infinity.)
//
// Returns std::nullopt, with the reason in *why (when not null), when: the
// sizes differ or N < 4; a coordinate is not finite; either point set is
// coincident or collinear (second singular value of the centred points <= 1e-6
// of the first); the system does not fix H up to scale (its two smallest
// singular values both vanish, e.g. 3 of 4 points on a line); or the points lie
// on both sides of the plane's line at infinity (mixed signs of w_i: no camera
// sees them so).
std::optional<Eigen::Matrix3d> EstimateHomography(
    const std::vector<Eigen::Vector2d>& p_on_plane,
    const std::vector<Eigen::Vector2d>& pixels,
    std::string* why);

}  // namespace calib
