#pragma once
// Closed-form hand-eye solvers (no Ceres). docs/handeye_poses.md is the math.
//
// Every station i satisfies   A_i X = Y C_i   with A_i = base_from_gripper_i and
//   eye_in_hand: X = gripper_from_camera, Y = base_from_target, C_i = target_from_camera_i
//   eye_to_hand: X = gripper_from_target, Y = base_from_camera, C_i = camera_from_target_i
// so one set of solvers serves both setups. Two stations i, j give the motion pair
//   A_ij X = X B_ij,   A_ij = A_j^-1 A_i,   B_ij = C_j^-1 C_i          (AX = XB).
#include "core/geometry/rigid3.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace calib {

// Where the camera is.
enum class HandEyeSetup {
  kEyeInHand,  // camera on the gripper, target fixed in the world
  kEyeToHand,  // camera fixed in the world, target on the gripper
};
// "eye_in_hand" / "eye_to_hand"; nullopt for anything else.
std::optional<HandEyeSetup> HandEyeSetupFromName(const std::string& name);
std::string HandEyeSetupName(HandEyeSetup setup);

// C_i of the relation above from a measured camera_from_target_i: its inverse for
// eye_in_hand, itself for eye_to_hand.
Rigid3 StationC(HandEyeSetup setup, const Rigid3& camera_from_target);

// One relative motion of two stations.
struct MotionPair {
  int i = 0;
  int j = 0;
  Rigid3 a;  // A_ij = A_j^-1 A_i
  Rigid3 b;  // B_ij = C_j^-1 C_i
};

struct MotionPairOptions {
  // A pair whose robot rotation angle |A_ij| or camera rotation angle |B_ij| is below this is
  // skipped: its rotation axis is mostly noise.
  double min_rotation_deg = 5.0;
  // All M (M - 1) / 2 pairs are used while M <= max_stations_all_pairs. Above, each station is
  // paired with pairs_per_station others at fixed strides of an order that depends only on the
  // data (stations sorted by their A_i translation, then rotation), so the cost stays linear in
  // M and shuffling the stations does not change the result.
  int max_stations_all_pairs = 200;
  int pairs_per_station = 40;
};

// The motion pairs of stations (a[k], c[k]) (same size, CHECK), by the rules above. The
// result does not depend on the order of the stations (it is sorted by (i, j) of the
// canonical order, with i, j the indices into the input). *num_skipped (may be null) counts
// the pairs left out for too little rotation.
std::vector<MotionPair> SelectMotionPairs(const std::vector<Rigid3>& a,
                                          const std::vector<Rigid3>& c,
                                          const MotionPairOptions& options,
                                          int* num_skipped);

enum class AxxbMethod { kParkMartin, kTsaiLenz, kDaniilidis };
// "park", "tsai", "daniilidis".
std::string AxxbMethodName(AxxbMethod method);

// X of A_k X = X B_k over the pairs, by the named method:
//   Park & Martin 1994: R_X from the SVD of M = sum beta_k alpha_k^T (alpha, beta the log
//     maps of R_A, R_B): R_X = (M^T M)^-1/2 M^T; t_X by linear least squares on
//     (R_A - I) t_X = R_X t_B - t_A;
//   Tsai & Lenz 1989: modified Rodrigues vectors, skew(p_A + p_B) p' = p_B - p_A by least
//     squares, then the same translation step;
//     It solves for p' = tan(theta_X / 2) axis_X, so it loses accuracy when R_X is within
//     ~1 deg of a half turn (measured: 1-10 deg error at 179.9 deg with 0.1 deg noise);
//   Daniilidis 1999: unit dual quaternions, the null space of the stacked 6x8 constraints (as
//     the eigenvectors of the 8x8 normal matrix), the two-vector combination that is a unit
//     dual quaternion; of the two roots the one whose unit combination has the larger real
//     part (the paper's "larger |s u1 + u2|^2" depends on the parametrisation and picked the
//     wrong root on 1 of 200 noisy data sets).
// Quaternion signs are made consistent per pair (the scalar parts of q_A and q_B same sign,
// w >= 0). Sums run in the order of `pairs` (SelectMotionPairs' canonical order).
// nullopt with *why (may be null) on fewer than 2 pairs, or rotation axes all parallel (the
// rotation or the translation along the common axis is then not determined).
std::optional<Rigid3> SolveAxxb(AxxbMethod method,
                                const std::vector<MotionPair>& pairs,
                                std::string* why);

// Y of A_i X = Y C_i given X: rotation the chordal mean of R_{A_i} R_X R_{C_i}^T, translation
// the mean of the stations' A_i X C_i^-1 translations. Summed in the canonical station order
// (SelectMotionPairs), so the result does not depend on the order of the stations. CHECKs
// that a and c have the same, non-zero size.
Rigid3 SolveYGivenX(const std::vector<Rigid3>& a,
                    const std::vector<Rigid3>& c,
                    const Rigid3& x);

// X and Y of A_i X = Y C_i at once (Shah 2013): vec(R_X), vec(R_Y) from the null vector of the
// stacked Kronecker constraints [I (x) R_A, -(R_C^T (x) I)], each scaled to det +1 and
// projected onto SO(3); then t_X, t_Y by linear least squares on R_A t_X - t_Y = R_Y t_C - t_A.
// The blocks are orthogonal, so that null vector is (v, u) / sqrt(2) of the largest singular
// pair (u, v) of the 9x9 K = sum R_C (x) R_A (Shah's own formulation, and OpenCV's): K's SVD
// is what is computed. Summed in the canonical station order. nullopt with *why on fewer
// than 3 stations or degenerate rotations (relative rotations all about one axis, or none).
std::optional<std::pair<Rigid3, Rigid3>> SolveAxybShah(
    const std::vector<Rigid3>& a,
    const std::vector<Rigid3>& c,
    std::string* why);

}  // namespace calib
