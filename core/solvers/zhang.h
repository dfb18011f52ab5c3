#pragma once

#include "core/geometry/rigid3.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace calib {

// Zhang's closed-form camera calibration from views of a planar board:
// Z. Zhang, "A flexible new technique for camera calibration", IEEE PAMI
// 22(11), 2000 (below "Zhang"). docs/intrinsics_seed.md derives every step.
//
// Conventions: the board frame has the board in its z = 0 plane (metres); a
// homography maps board (x, y, 1) to pixels (u, v, 1), H = lambda K [r1 r2 t]
// (Zhang eq. (2)) for camera_from_board = [R | t]; pixels have (0, 0) at the
// centre of the top-left pixel (docs/conventions.md). K = [fx 0 cx; 0 fy cy; 0
// 0 1] (px): zero skew throughout. `image_size` is (width, height) in px and is
// used to precondition the linear systems (the pixels are moved to the image
// centre and scaled by 2 / (width + height) before B is estimated; K is then
// mapped back), which keeps B's entries of one order of magnitude instead of
// the 1e-6 .. 1 of raw pixels.

// K from >= 3 homographies, skew fixed at zero.
//
// Zhang sec. 3.1: with B = K^-T K^-1 (eq. (5)) each view gives the two linear
// constraints of eq. (3)-(4), h1^T B h2 = 0 and h1^T B h1 = h2^T B h2, written
// v_12^T b = 0 and (v_11 - v_22)^T b = 0 (eqs. (7)-(8)). Zero skew is B12 = 0,
// imposed exactly by dropping that unknown (the skew-free variant noted after
// eq. (9)): b = [B11, B22, B13, B23, B33] is the right singular vector of the
// smallest singular value of the stacked 2n x 5 system V b = 0 (eq. (9)). With
// B12 = 0 the formulas of Zhang's appendix B reduce to
//   cx = -B13 / B11,  cy = -B23 / B22,
//   lambda = B33 - B13^2 / B11 - B23^2 / B22,
//   fx = sqrt(lambda / B11),  fy = sqrt(lambda / B22).
// Two views are the minimal case (4 equations, 4 unknowns up to scale) and give
// no redundancy, so 3 are required; use the fixed principal point variant
// for 2. Each homography is scaled to unit Frobenius norm (after
// preconditioning) so that every view weighs the same.
//
// Returns std::nullopt with the reason in *why (when not null) when: fewer than
// 3 homographies or one is not finite; the system has a null space of dimension
// > 1 (Zhang sec. 5 "degenerate configurations": e.g. all boards parallel to
// the image plane, or all parallel to each other); B (with the sign making B11
// > 0) is not positive definite (B22 <= 0 or lambda <= 0: the views fit no real
// camera, e.g. wrong correspondences); or the board normals implied by K all
// lie within 2 degrees of each other (nearly parallel boards: K is then
// determined by noise).
std::optional<Eigen::Matrix3d> IntrinsicsFromHomographies(
    const std::vector<Eigen::Matrix3d>& homographies,
    const Eigen::Vector2i& image_size,
    std::string* why);

// K from >= 2 homographies with the principal point fixed at `principal_point`
// (px; the image centre ((width - 1) / 2, (height - 1) / 2) when nothing better
// is known), skew zero: only fx, fy are estimated.
//
// After moving the principal point to the origin B = diag(1/fx^2, 1/fy^2, 1) up
// to scale, and the constraints of Zhang eqs. (3)-(4) are linear in b = [B11,
// B22, B33] (the same V b = 0 of eq. (9) with three columns). One view is the
// minimal case, so 2 are required. (cv::initCameraMatrix2D solves the same
// constraints in the form B33 = 1, with the orthogonality of the diagonals h1
// +/- h2 instead of the equal norms, on normalized columns, and without a check
// of positive definiteness.)
//
// Fails like IntrinsicsFromHomographies (fewer than 2 views, rank, B11 or B22
// not of B33's sign, nearly parallel boards).
std::optional<Eigen::Matrix3d> IntrinsicsFromHomographiesFixedPrincipalPoint(
    const std::vector<Eigen::Matrix3d>& homographies,
    const Eigen::Vector2d& principal_point,
    const Eigen::Vector2i& image_size,
    std::string* why);

// camera_from_board from one homography and K (Zhang sec. 3.1, after eq. (10)):
//   r1 = lambda K^-1 h1, r2 = lambda K^-1 h2, r3 = r1 x r2, t = lambda K^-1 h3,
// with lambda = 2 / (|K^-1 h1| + |K^-1 h2|) (Zhang takes 1/|K^-1 h1|; the mean
// is symmetric in the two columns) and its sign chosen so that t_z > 0 (the
// board in front of the camera); then Q = [r1 r2 r3] is replaced by the nearest
// rotation in the Frobenius norm, R = U V^T for Q = U S V^T (Zhang appendix C).
// Returns std::nullopt with a reason when H or K is not finite, K^-1 h1 or
// K^-1 h2 vanishes, or the board origin is in the camera's z = 0 plane.
std::optional<Rigid3> PoseFromHomography(const Eigen::Matrix3d& camera_matrix,
                                         const Eigen::Matrix3d& homography,
                                         std::string* why);

// Radial distortion [k1, k2] by linear least squares (Zhang sec. 3.3, eqs.
// (11)-(13)), given K, the poses camera_from_board[v] and per view the board
// points (z = 0, metres) and the observed pixels. With the ideal normalized
// point (x, y) of the pose, r^2 = x^2 + y^2, and the ideal pixel (u, v) = K (x,
// y, 1), each observed pixel (u', v') gives the two rows of eq. (12)
//   [(u - cx) r^2, (u - cx) r^4] [k1 k2]^T = u' - u,
//   [(v - cy) r^2, (v - cy) r^4] [k1 k2]^T = v' - v,
// and k = (D^T D)^-1 D^T d (eq. (13), solved here by a QR of D). With zero skew
// this is exactly the radial part of OpenCV's / ROS plumb_bob model, x_d = x (1
// + k1 r^2 + k2 r^4), so k1, k2 seed radtan5 with p1 = p2 = k3 = 0. Returns
// std::nullopt with a reason when the sizes disagree, a point is behind the
// camera, or D does not fix both coefficients (all points near the principal
// point: the 2 x 2 normal matrix is singular to 1e-12).
std::optional<Eigen::Vector2d> RadialDistortionFromPoses(
    const Eigen::Matrix3d& camera_matrix,
    const std::vector<Rigid3>& camera_from_board,
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    std::string* why);

// Kannala-Brandt coefficients [k1, k2, k3, k4] (OpenCV fisheye, ROS
// equidistant: theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4
// theta^8), the pixel is K (theta_d / r) (x, y, 1) with theta = atan(r)) by the
// same linear least squares as Zhang eq. (13): with theta of each corner from
// the pose and the observed distance rho' = |((u' - cx) / fx, (v' - cy) / fy)|
// from the principal point, each corner gives one row
//   [theta^3, theta^5, theta^7, theta^9] k = rho' - theta.
// Fails like RadialDistortionFromPoses (the 4 x 4 normal matrix singular: the
// corners do not span enough field angles).
std::optional<Eigen::Vector4d> KannalaBrandtFromPoses(
    const Eigen::Matrix3d& camera_matrix,
    const std::vector<Rigid3>& camera_from_board,
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    std::string* why);

// The closed-form seed of a camera calibration.
struct IntrinsicsSeed {
  // K = [fx 0 cx; 0 fy cy; 0 0 1] (px).
  Eigen::Matrix3d camera_matrix = Eigen::Matrix3d::Identity();
  // Radial [k1, k2] (SeedIntrinsics) or Kannala-Brandt [k1, k2, k3, k4]
  // (SeedKannalaBrandt).
  Eigen::VectorXd distortion;
  // One pose per input view, in input order.
  std::vector<Rigid3> camera_from_board;
  // True when the principal point was fixed at the image centre (2 views).
  bool principal_point_fixed = false;
  // Rounds of Zhang's alternation that lowered the RMS (SeedIntrinsics only).
  int alternations = 0;
  // RMS over all corners and both axes of the seed's reprojection error (px).
  double rms_error_px = 0.0;
};

// One call: per view v the board points p_on_board[v] (z = 0, metres) and their
// pixels[v] (px, same order), and the image size (width, height, px).
//   1. a homography per view (EstimateHomography);
//   2. K: IntrinsicsFromHomographies with >= 3 views, with 2 views
//      IntrinsicsFromHomographiesFixedPrincipalPoint at the image centre;
//   3. a pose per view (PoseFromHomography);
//   4. [k1, k2] (RadialDistortionFromPoses);
//   5. Zhang's alternation (sec. 3.3): undistort the pixels with k, redo 1-4,
//      while the RMS reprojection error drops (by >= 1e-4 relative, <= 50
//      rounds).
// Steps 1-3 treat distorted pixels as pinhole ones, so on distorted images the
// first K, poses and k are biased (k1 may even have the wrong sign); the
// alternation removes most of that, slowly (Zhang notes the same); the joint
// refinement does the rest. Returns std::nullopt with a reason that names the
// failing view when any step fails, or with fewer than 2 views.
std::optional<IntrinsicsSeed> SeedIntrinsics(
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    const Eigen::Vector2i& image_size,
    std::string* why);

// A seed for kannala_brandt4 (OpenCV fisheye / ROS equidistant): K and the
// poses of SeedIntrinsics (steps 1-3), then [k1..k4] by KannalaBrandtFromPoses.
//
// Why this choice: near the optical axis the equidistant image r = f theta and
// the pinhole image r = f tan(theta) agree to O(theta^3) (1% at 10 deg, 4% at
// 20 deg off axis), so homographies and Zhang's K are a fair seed for lenses of
// moderate field of view, and the k's then absorb the difference (for a pinhole
// camera they approach tan's series, 1/3, 2/15, ...). Limits: with a wide field
// (beyond roughly 120 deg diagonal) boards near the edge are far from
// projective, the homographies fit badly and f comes out biased (typically
// low); boards that reach 90 deg off axis have no pinhole image at all. For
// such lenses OpenCV's fisheye::calibrate starts from f = max(width, height) /
// pi (180 deg across the image) and cx, cy at the centre, which the refinement
// also accepts. Fails like SeedIntrinsics.
std::optional<IntrinsicsSeed> SeedKannalaBrandt(
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    const Eigen::Vector2i& image_size,
    std::string* why);

}  // namespace calib
