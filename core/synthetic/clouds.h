#pragma once

#include "core/geometry/point_cloud.h"
#include "core/geometry/rigid3.h"

#include <random>
#include <vector>

namespace calib {

// Synthetic point clouds with a known transform, for ICP tests, the demo and
// the benchmark (calib_synth --kind=clouds, docs/formats.md).
//
// The shape is sampled in its own frame, which is the target frame: the target
// cloud is target samples as they are; the source cloud is source samples
// mapped by target_from_source^-1 (so target_from_source * p_in_source lies on
// the shape). Noise is added after that, outliers last.
enum class CloudShape {
  // A surface with structure in every direction and no symmetry: a 1 m x
  // 0.6 m height field (x in [-0.5, 0.5], y in [-0.3, 0.3] m) with five
  // Gaussian bumps (one of them a dent) of different sizes at asymmetric
  // places and a ridge, a box (0.16 m x 0.10 m, turned 25 deg, its top 0.15 m
  // up) standing on it and half a ball (radius 0.09 m) sunk into it; the
  // parts hidden inside another solid are not sampled. Point-to-plane ICP
  // constrains all six directions on it (the eigenvalues of
  // sum [(p x n) / r; n] [(p x n) / r; n]^T / N, p centred, r the RMS radius,
  // are about 0.07 to 0.77), and after a half turn about any principal axis
  // point-to-plane ICP ends with only about half of the points within 2 cm of
  // the surface (all of them at the truth), so a PCA start over the sign
  // ambiguities finds the right one by its fitness.
  // 0.6 m rather than 0.8 m wide so that x stays the principal axis of
  // largest variance after an overlap cut down to overlap 0.5.
  kStructured,
  // A flat 1 m x 0.8 m rectangle (z = 0): in-plane translation and rotation
  // about the normal are unconstrained (the degenerate case).
  kPlane,
  // A cylinder's side (radius 0.2 m, length 1 m, along x): translation along
  // and rotation about the axis are unconstrained.
  kCylinder,
};

// 20 deg about the axis (1, 2, 3)/|.|, translation (0.08, -0.05, 0.06) m.
Rigid3 DefaultCloudTransform();

struct SyntheticCloudsOptions {
  CloudShape shape = CloudShape::kStructured;
  // Points of each cloud on the shape before the overlap cut (so about
  // num_points * (1 + overlap) / 2 survive in each cloud for overlap < 1);
  // sampled uniformly by area.
  int num_points = 20000;
  // Scale of the shape: every length above is multiplied by it.
  double scale = 1.0;
  // Fraction of the shape's area seen by both clouds, in (0, 1]. The shape is
  // cut across its longest axis, x: the target keeps the first (1 + overlap)
  // / 2 of the area along x, the source the last (1 + overlap) / 2, so they
  // share `overlap` of it (and `2 overlap / (1 + overlap)` of each cloud's
  // points lie in the shared part). The two cut positions are the quantiles
  // of the x of both clouds' samples (uniform by area), shared by the clouds.
  double overlap = 1.0;
  // Same samples in both clouds (source[i] is target[i] before noise, the
  // `--correspondences=known` case); needs overlap == 1. Noise is still drawn
  // independently for the two clouds.
  bool paired = false;
  // 1-sigma of Gaussian noise added to every coordinate of every point (m).
  double noise_m = 0.001;
  // Fraction of each cloud replaced by gross outliers, uniform in the cloud's
  // axis-aligned bounding box (in its own frame, after the noise) enlarged on
  // each side by 20 % of its diagonal; exactly round(fraction * N) points of
  // each cloud (N its size after the cut), chosen at random, independently
  // for the two clouds (in paired mode an outlier breaks its pair).
  double outlier_fraction = 0.0;
  // The truth target_from_source.
  Rigid3 target_from_source = DefaultCloudTransform();
};

struct SyntheticClouds {
  PointCloud source;          // in the source frame, no normals
  PointCloud target;          // in the target frame, no normals
  Rigid3 target_from_source;  // the truth
  std::vector<bool> source_is_outlier;
  std::vector<bool> target_is_outlier;
  // The true (noise-free) surface normal of each point in its own cloud's frame
  // (zero for outliers), for tests of normal estimation.
  std::vector<Eigen::Vector3d> source_true_normals;
  std::vector<Eigen::Vector3d> target_true_normals;
  // The size of the shape: the diagonal of its bounding box (m).
  double size_m = 0.0;
};

// CHECKs the options (num_points >= 1, overlap in (0, 1], paired only with
// overlap 1, noise >= 0, outlier_fraction in [0, 1), scale > 0). The result
// depends only on the options and the state of *rng (the same seed gives the
// same clouds). Points come in sample order (random); each cloud's normals
// and flags are index-aligned with its points.
SyntheticClouds MakeSyntheticClouds(const SyntheticCloudsOptions& options,
                                    std::mt19937_64* rng);

}  // namespace calib
