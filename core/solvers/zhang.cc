#include "core/solvers/zhang.h"

#include "core/solvers/decompositions.h"
#include "core/solvers/homography.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>

namespace calib {
namespace {

// Ratio of the second smallest to the largest singular value of the
// preconditioned V (Zhang eq. (9)) below which its null space is more than one
// vector: a degenerate set of views. Exact degeneracies give ~1e-16; real views
// of a tilted board give 1e-3 and more.
constexpr double kRankRatio = 1e-9;
// Boards whose normals all lie within this angle fix K only through noise
// (Zhang sec. 5 and fig. 9: the error grows quickly below ~5 deg of tilt
// spread); 2 deg rejects parallel boards without rejecting real, sparse data
// sets.
constexpr double kMinNormalSpreadRad = 2.0 * M_PI / 180.0;
// Smallest singular value of a distortion design matrix D, relative to its
// largest, below which the coefficients are not observable (corners all near
// the principal point). Noise-free data sets of a 640x480 camera give 1e-4 for
// 4 Kannala-Brandt columns.
constexpr double kDistortionRankRatio = 1e-8;

// Zhang sec. 3.3 alternation: at most this many rounds, stopped earlier when
// a round lowers the RMS by less than kAlternationRelDecrease (relative).
constexpr int kMaxAlternations = 50;
constexpr double kAlternationRelDecrease = 1e-4;

using MatrixX = Eigen::MatrixXd;

std::optional<Eigen::Matrix3d> Fail(const std::string& reason,
                                    std::string* why) {
  VLOG(1) << "Zhang: " << reason;
  if (why != nullptr) *why = reason;
  return std::nullopt;
}

// The pixel preconditioner: centre of the image to the origin, scale 2 / (width
// + height), so that preconditioned pixels are O(1). It keeps K upper
// triangular with zero skew: N K = [s fx, 0, s (cx - c); 0, s fy, ...].
Eigen::Matrix3d Preconditioner(const Eigen::Vector2d& centre,
                               const Eigen::Vector2i& image_size) {
  const double s = 2.0 / std::max(1, image_size.x() + image_size.y());
  Eigen::Matrix3d n;
  n << s, 0.0, -s * centre.x(), 0.0, s, -s * centre.y(), 0.0, 0.0, 1.0;
  return n;
}

Eigen::Vector2d ImageCentre(const Eigen::Vector2i& image_size) {
  // Pixel (0, 0) is the centre of the top-left pixel (docs/conventions.md).
  return Eigen::Vector2d(0.5 * (image_size.x() - 1),
                         0.5 * (image_size.y() - 1));
}

// Zhang eq. (7): v_ij with h_i^T B h_j = v_ij^T b, b = [B11, B12, B22, B13,
// B23, B33].
Eigen::Matrix<double, 6, 1> Vij(const Eigen::Matrix3d& h, int i, int j) {
  Eigen::Matrix<double, 6, 1> v;
  v << h(0, i) * h(0, j), h(0, i) * h(1, j) + h(1, i) * h(0, j),
      h(1, i) * h(1, j), h(2, i) * h(0, j) + h(0, i) * h(2, j),
      h(2, i) * h(1, j) + h(1, i) * h(2, j), h(2, i) * h(2, j);
  return v;
}

// The preconditioned, unit-norm homographies; false when one is not finite.
bool Precondition(const std::vector<Eigen::Matrix3d>& homographies,
                  const Eigen::Matrix3d& n,
                  std::vector<Eigen::Matrix3d>* result,
                  std::string* why) {
  result->clear();
  for (size_t v = 0; v < homographies.size(); ++v) {
    const Eigen::Matrix3d h = n * homographies[v];
    const double norm = h.norm();
    if (!homographies[v].allFinite() || !(norm > 0.0)) {
      *why = "homography " + std::to_string(v) + " is not finite or is zero";
      return false;
    }
    result->push_back(h / norm);
  }
  return true;
}

// The largest angle between two board normals, r3 ~ (K^-1 h1) x (K^-1 h2)
// (Zhang sec. 3.1), up to sign.
double NormalSpreadRad(const std::vector<Eigen::Matrix3d>& homographies,
                       const Eigen::Matrix3d& camera_matrix) {
  const Eigen::Matrix3d k_inv = camera_matrix.inverse();
  std::vector<Eigen::Vector3d> normals;
  for (const Eigen::Matrix3d& h : homographies) {
    normals.push_back((k_inv * h.col(0)).cross(k_inv * h.col(1)).normalized());
  }
  double min_cos = 1.0;
  for (size_t i = 0; i < normals.size(); ++i) {
    for (size_t j = i + 1; j < normals.size(); ++j) {
      min_cos = std::min(min_cos, std::abs(normals[i].dot(normals[j])));
    }
  }
  return std::acos(std::min(1.0, min_cos));
}

std::optional<Eigen::Matrix3d> CheckSpread(
    const std::vector<Eigen::Matrix3d>& homographies,
    const Eigen::Matrix3d& camera_matrix,
    std::string* why) {
  if (!camera_matrix.allFinite()) return Fail("K is not finite", why);
  const double spread = NormalSpreadRad(homographies, camera_matrix);
  if (!(spread >= kMinNormalSpreadRad)) {
    return Fail("all boards are nearly parallel (board normals within " +
                    std::to_string(spread * 180.0 / M_PI) +
                    " deg of each other): tilt the board differently in "
                    "different views",
                why);
  }
  return camera_matrix;
}

Eigen::Vector3d BoardPointInCamera(const Rigid3& camera_from_board,
                                   const Eigen::Vector2d& p_on_board) {
  return camera_from_board * Eigen::Vector3d(p_on_board.x(), p_on_board.y(), 0);
}

// Shared checks of the distortion solvers: outer and inner sizes agree.
bool CheckViews(const std::vector<Rigid3>& camera_from_board,
                const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
                const std::vector<std::vector<Eigen::Vector2d>>& pixels,
                std::string* why) {
  if (camera_from_board.size() != p_on_board.size() ||
      pixels.size() != p_on_board.size()) {
    *why = "poses, board points and pixels differ in number of views";
    return false;
  }
  for (size_t v = 0; v < pixels.size(); ++v) {
    if (pixels[v].size() != p_on_board[v].size()) {
      *why = "view " + std::to_string(v) +
             ": board points and pixels differ in number";
      return false;
    }
  }
  return true;
}

// Least squares D k = d, refused when D's singular values spread beyond
// kDistortionRankRatio.
template <int kCols>
std::optional<Eigen::Matrix<double, kCols, 1>> SolveDistortion(
    const Eigen::Matrix<double, Eigen::Dynamic, kCols>& d_matrix,
    const Eigen::VectorXd& d_vector,
    std::string* why) {
  if (d_matrix.rows() < kCols) {
    *why = "too few corners to fix the distortion";
    return std::nullopt;
  }
  // Columns scaled to unit norm first, so that the rank test sees the geometry,
  // not the units (r^4 columns are much smaller than r^2 ones).
  Eigen::Matrix<double, kCols, 1> scale;
  for (int c = 0; c < kCols; ++c) {
    const double norm = d_matrix.col(c).norm();
    scale(c) = norm > 0.0 ? 1.0 / norm : 0.0;
  }
  // A dynamic-size SVD (the one instantiation of JacobiSVD this file shares
  // with the B fit) rather than one per column count: JacobiSVD is the
  // costliest Eigen template to compile.
  const MatrixX scaled = d_matrix * scale.asDiagonal();
  const Eigen::JacobiSVD<MatrixX> svd(
      scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sigma = svd.singularValues();
  if (!(sigma(kCols - 1) > kDistortionRankRatio * sigma(0))) {
    *why =
        "the corners do not fix the distortion (they cover too small a range "
        "of distances from the principal point)";
    return std::nullopt;
  }
  const Eigen::Matrix<double, kCols, 1> k =
      scale.asDiagonal() * svd.solve(d_vector);
  if (!k.allFinite()) {
    *why = "the distortion is not finite";
    return std::nullopt;
  }
  return k;
}

// RMS over both axes of the radial model's reprojection error (px).
double RadialRmsPx(const IntrinsicsSeed& seed,
                   const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
                   const std::vector<std::vector<Eigen::Vector2d>>& pixels) {
  const Eigen::Matrix3d& km = seed.camera_matrix;
  const double k1 = seed.distortion(0), k2 = seed.distortion(1);
  double sum_squares = 0.0;
  int count = 0;
  for (size_t v = 0; v < pixels.size(); ++v) {
    for (size_t i = 0; i < pixels[v].size(); ++i) {
      const Eigen::Vector3d p =
          BoardPointInCamera(seed.camera_from_board[v], p_on_board[v][i]);
      const Eigen::Vector2d xy = p.hnormalized();
      const double r2 = xy.squaredNorm();
      const Eigen::Vector2d xd = xy * (1.0 + k1 * r2 + k2 * r2 * r2);
      const Eigen::Vector2d uv(km(0, 0) * xd.x() + km(0, 2),
                               km(1, 1) * xd.y() + km(1, 2));
      sum_squares += (uv - pixels[v][i]).squaredNorm();
      count += 2;
    }
  }
  return std::sqrt(sum_squares / std::max(1, count));
}

// The ideal pixels of observed ones under the radial model: x_d = x (1 + k1 r^2
// + k2 r^4) inverted by fixed-point iteration (converges where the model is
// monotonic, i.e. for any distortion a seed should start from).
std::vector<std::vector<Eigen::Vector2d>> UndistortRadial(
    const Eigen::Matrix3d& km,
    const Eigen::VectorXd& k,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels) {
  constexpr int kFixedPointIterations = 30;
  std::vector<std::vector<Eigen::Vector2d>> result = pixels;
  for (auto& view : result) {
    for (Eigen::Vector2d& uv : view) {
      const Eigen::Vector2d xd((uv.x() - km(0, 2)) / km(0, 0),
                               (uv.y() - km(1, 2)) / km(1, 1));
      Eigen::Vector2d x = xd;
      for (int i = 0; i < kFixedPointIterations; ++i) {
        const double r2 = x.squaredNorm();
        x = xd / (1.0 + k(0) * r2 + k(1) * r2 * r2);
      }
      uv = Eigen::Vector2d(km(0, 0) * x.x() + km(0, 2),
                           km(1, 1) * x.y() + km(1, 2));
    }
  }
  return result;
}

// Steps 1-3 of SeedIntrinsics.
// The linear least squares the distortion seeds share: checks the views,
// stacks kRowsPerCorner rows per corner (written by `fill_rows(p_in_camera,
// pixel, first_row, &d_matrix, &d_vector)`), solves. Fails (nullopt, the
// reason in *why, prefixed by `what` in the log) on inconsistent views, a
// corner behind the camera, or a rank-deficient system.
template <int kCols, int kRowsPerCorner, typename FillRows>
std::optional<Eigen::Matrix<double, kCols, 1>> DistortionFromPoses(
    const char* what,
    const std::vector<Rigid3>& camera_from_board,
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    const FillRows& fill_rows,
    std::string* why) {
  using Coefficients = Eigen::Matrix<double, kCols, 1>;
  std::string reason;
  const auto fail = [&](const std::string& r) -> std::optional<Coefficients> {
    VLOG(1) << what << ": " << r;
    if (why != nullptr) *why = r;
    return std::nullopt;
  };
  if (!CheckViews(camera_from_board, p_on_board, pixels, &reason)) {
    return fail(reason);
  }
  int rows = 0;
  for (const auto& view : pixels) {
    rows += kRowsPerCorner * static_cast<int>(view.size());
  }
  Eigen::Matrix<double, Eigen::Dynamic, kCols> d_matrix(rows, kCols);
  Eigen::VectorXd d_vector(rows);
  int row = 0;
  for (size_t v = 0; v < pixels.size(); ++v) {
    for (size_t i = 0; i < pixels[v].size(); ++i) {
      const Eigen::Vector3d p =
          BoardPointInCamera(camera_from_board[v], p_on_board[v][i]);
      if (!(p.z() > 0.0)) {
        return fail("view " + std::to_string(v) + ": corner " +
                    std::to_string(i) + " is behind the camera");
      }
      fill_rows(p, pixels[v][i], row, &d_matrix, &d_vector);
      row += kRowsPerCorner;
    }
  }
  const std::optional<Coefficients> k =
      SolveDistortion<kCols>(d_matrix, d_vector, &reason);
  if (!k) return fail(reason);
  return k;
}

std::optional<IntrinsicsSeed> SeedPinhole(
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    const Eigen::Vector2i& image_size,
    std::string* why) {
  const auto fail = [&](const std::string& reason) {
    VLOG(1) << "intrinsics seed: " << reason;
    if (why != nullptr) *why = reason;
    return std::optional<IntrinsicsSeed>();
  };
  CHECK_EQ(p_on_board.size(), pixels.size());
  const int num_views = static_cast<int>(p_on_board.size());
  if (num_views < 2) {
    return fail(
        "needs at least 2 views of the board (3 to estimate the "
        "principal point), got " +
        std::to_string(num_views));
  }
  if (!(image_size.x() > 0 && image_size.y() > 0)) {
    return fail("the image size is not positive");
  }
  std::vector<Eigen::Matrix3d> homographies;
  std::string reason;
  for (int v = 0; v < num_views; ++v) {
    const std::optional<Eigen::Matrix3d> h =
        EstimateHomography(p_on_board[v], pixels[v], &reason);
    if (!h) return fail("view " + std::to_string(v) + ": " + reason);
    homographies.push_back(*h);
  }
  IntrinsicsSeed seed;
  seed.principal_point_fixed = num_views < 3;
  const std::optional<Eigen::Matrix3d> k =
      seed.principal_point_fixed
          ? IntrinsicsFromHomographiesFixedPrincipalPoint(
                homographies, ImageCentre(image_size), image_size, &reason)
          : IntrinsicsFromHomographies(homographies, image_size, &reason);
  if (!k) return fail(reason);
  seed.camera_matrix = *k;
  for (int v = 0; v < num_views; ++v) {
    const std::optional<Rigid3> pose =
        PoseFromHomography(*k, homographies[v], &reason);
    if (!pose) return fail("view " + std::to_string(v) + ": " + reason);
    seed.camera_from_board.push_back(*pose);
  }
  return seed;
}

}  // namespace

std::optional<Eigen::Matrix3d> IntrinsicsFromHomographies(
    const std::vector<Eigen::Matrix3d>& homographies,
    const Eigen::Vector2i& image_size,
    std::string* why) {
  const int num_views = static_cast<int>(homographies.size());
  if (num_views < 3) {
    return Fail("needs at least 3 views to estimate fx, fy, cx, cy (got " +
                    std::to_string(num_views) +
                    "); with 2 views fix the principal point",
                why);
  }
  const Eigen::Matrix3d n = Preconditioner(ImageCentre(image_size), image_size);
  std::vector<Eigen::Matrix3d> hs;
  std::string reason;
  if (!Precondition(homographies, n, &hs, &reason)) return Fail(reason, why);
  // Zhang eq. (8)-(9) without the B12 column (zero skew): b = [B11, B22, B13,
  // B23, B33].
  constexpr int kSkewFreeColumns[5] = {0, 2, 3, 4, 5};
  MatrixX v_matrix(2 * num_views, 5);
  for (int i = 0; i < num_views; ++i) {
    const Eigen::Matrix<double, 6, 1> v12 = Vij(hs[i], 0, 1);
    const Eigen::Matrix<double, 6, 1> v11_22 =
        Vij(hs[i], 0, 0) - Vij(hs[i], 1, 1);
    for (int c = 0; c < 5; ++c) {
      v_matrix(2 * i, c) = v12(kSkewFreeColumns[c]);
      v_matrix(2 * i + 1, c) = v11_22(kSkewFreeColumns[c]);
    }
  }
  const Eigen::JacobiSVD<MatrixX> svd(v_matrix, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (!(sigma(3) > kRankRatio * sigma(0))) {
    return Fail(
        "the views do not fix K (degenerate configuration, Zhang sec. 5: "
        "boards all parallel to the image plane or to each other)",
        why);
  }
  Eigen::Matrix<double, 5, 1> b = svd.matrixV().col(4);
  if (b(0) < 0.0) b = -b;
  const double b11 = b(0), b22 = b(1), b13 = b(2), b23 = b(3), b33 = b(4);
  // Zhang appendix B with B12 = 0.
  const double lambda = b33 - b13 * b13 / b11 - b23 * b23 / b22;
  if (!(b11 > 0.0 && b22 > 0.0 && lambda > 0.0)) {
    return Fail(
        "B = K^-T K^-1 from the views is not positive definite: the "
        "homographies fit no camera (wrong correspondences, or too much "
        "noise for the spread of board tilts)",
        why);
  }
  Eigen::Matrix3d k_preconditioned;
  k_preconditioned << std::sqrt(lambda / b11), 0.0, -b13 / b11, 0.0,
      std::sqrt(lambda / b22), -b23 / b22, 0.0, 0.0, 1.0;
  const Eigen::Matrix3d camera_matrix = n.inverse() * k_preconditioned;
  return CheckSpread(homographies, camera_matrix, why);
}

std::optional<Eigen::Matrix3d> IntrinsicsFromHomographiesFixedPrincipalPoint(
    const std::vector<Eigen::Matrix3d>& homographies,
    const Eigen::Vector2d& principal_point,
    const Eigen::Vector2i& image_size,
    std::string* why) {
  const int num_views = static_cast<int>(homographies.size());
  if (num_views < 2) {
    return Fail(
        "needs at least 2 views to estimate fx, fy with a fixed "
        "principal point, got " +
            std::to_string(num_views),
        why);
  }
  if (!principal_point.allFinite()) {
    return Fail("the principal point is not finite", why);
  }
  // Preconditioning about the principal point itself: then K' = diag(s fx, s
  // fy, 1) and B' = diag(B11, B22, B33).
  const Eigen::Matrix3d n = Preconditioner(principal_point, image_size);
  std::vector<Eigen::Matrix3d> hs;
  std::string reason;
  if (!Precondition(homographies, n, &hs, &reason)) return Fail(reason, why);
  constexpr int kDiagonalColumns[3] = {0, 2, 5};
  MatrixX v_matrix(2 * num_views, 3);
  for (int i = 0; i < num_views; ++i) {
    const Eigen::Matrix<double, 6, 1> v12 = Vij(hs[i], 0, 1);
    const Eigen::Matrix<double, 6, 1> v11_22 =
        Vij(hs[i], 0, 0) - Vij(hs[i], 1, 1);
    for (int c = 0; c < 3; ++c) {
      v_matrix(2 * i, c) = v12(kDiagonalColumns[c]);
      v_matrix(2 * i + 1, c) = v11_22(kDiagonalColumns[c]);
    }
  }
  const Eigen::JacobiSVD<MatrixX> svd(v_matrix, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  if (!(sigma(1) > kRankRatio * sigma(0))) {
    return Fail(
        "the views do not fix fx, fy (degenerate configuration, Zhang sec. "
        "5: boards all parallel to the image plane or to each other)",
        why);
  }
  Eigen::Vector3d b = svd.matrixV().col(2);
  if (b(2) < 0.0) b = -b;
  if (!(b(0) > 0.0 && b(1) > 0.0 && b(2) > 0.0)) {
    return Fail(
        "B = K^-T K^-1 from the views is not positive definite: the "
        "homographies fit no camera with this principal point",
        why);
  }
  Eigen::Matrix3d k_preconditioned = Eigen::Matrix3d::Identity();
  k_preconditioned(0, 0) = std::sqrt(b(2) / b(0));
  k_preconditioned(1, 1) = std::sqrt(b(2) / b(1));
  const Eigen::Matrix3d camera_matrix = n.inverse() * k_preconditioned;
  return CheckSpread(homographies, camera_matrix, why);
}

std::optional<Rigid3> PoseFromHomography(const Eigen::Matrix3d& camera_matrix,
                                         const Eigen::Matrix3d& homography,
                                         std::string* why) {
  const auto fail = [&](const std::string& reason) -> std::optional<Rigid3> {
    VLOG(1) << "pose from homography: " << reason;
    if (why != nullptr) *why = reason;
    return std::nullopt;
  };
  if (!camera_matrix.allFinite() || !homography.allFinite()) {
    return fail("K or H is not finite");
  }
  const Eigen::Matrix3d k_inv = camera_matrix.inverse();
  if (!k_inv.allFinite()) return fail("K is singular");
  const Eigen::Vector3d a1 = k_inv * homography.col(0);
  const Eigen::Vector3d a2 = k_inv * homography.col(1);
  const Eigen::Vector3d a3 = k_inv * homography.col(2);
  const double norm1 = a1.norm(), norm2 = a2.norm();
  if (!(norm1 > 0.0 && norm2 > 0.0)) {
    return fail("K^-1 h1 or K^-1 h2 vanishes: H is not a board's image");
  }
  double lambda = 2.0 / (norm1 + norm2);
  if (a3.z() < 0.0) lambda = -lambda;  // The board in front: t_z > 0.
  const Eigen::Vector3d translation = lambda * a3;
  if (!(translation.z() > 0.0)) {
    return fail("the board origin lies in the camera's z = 0 plane");
  }
  Eigen::Matrix3d q;
  q.col(0) = lambda * a1;
  q.col(1) = lambda * a2;
  q.col(2) = q.col(0).cross(q.col(1));
  // Zhang appendix C: the rotation nearest to Q in the Frobenius norm.
  return Rigid3(Eigen::Quaterniond(NearestRotation(q)), translation);
}

std::optional<Eigen::Vector2d> RadialDistortionFromPoses(
    const Eigen::Matrix3d& camera_matrix,
    const std::vector<Rigid3>& camera_from_board,
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    std::string* why) {
  const double fx = camera_matrix(0, 0), fy = camera_matrix(1, 1);
  const double cx = camera_matrix(0, 2), cy = camera_matrix(1, 2);
  return DistortionFromPoses<2, 2>(
      "radial distortion",
      camera_from_board,
      p_on_board,
      pixels,
      [&](const Eigen::Vector3d& p,
          const Eigen::Vector2d& pixel,
          int row,
          Eigen::Matrix<double, Eigen::Dynamic, 2>* d_matrix,
          Eigen::VectorXd* d_vector) {
        const double x = p.x() / p.z(), y = p.y() / p.z();
        const double r2 = x * x + y * y;
        const double u = fx * x + cx, w = fy * y + cy;
        // Zhang eq. (12).
        d_matrix->row(row) << (u - cx) * r2, (u - cx) * r2 * r2;
        (*d_vector)(row) = pixel.x() - u;
        d_matrix->row(row + 1) << (w - cy) * r2, (w - cy) * r2 * r2;
        (*d_vector)(row + 1) = pixel.y() - w;
      },
      why);
}

std::optional<Eigen::Vector4d> KannalaBrandtFromPoses(
    const Eigen::Matrix3d& camera_matrix,
    const std::vector<Rigid3>& camera_from_board,
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    std::string* why) {
  const double fx = camera_matrix(0, 0), fy = camera_matrix(1, 1);
  const double cx = camera_matrix(0, 2), cy = camera_matrix(1, 2);
  // theta = atan2(r, z) is defined behind the camera too, but a board behind
  // a fisheye is an error in the poses: DistortionFromPoses rejects it.
  return DistortionFromPoses<4, 1>(
      "Kannala-Brandt distortion",
      camera_from_board,
      p_on_board,
      pixels,
      [&](const Eigen::Vector3d& p,
          const Eigen::Vector2d& pixel,
          int row,
          Eigen::Matrix<double, Eigen::Dynamic, 4>* d_matrix,
          Eigen::VectorXd* d_vector) {
        const double theta = std::atan2(p.head<2>().norm(), p.z());
        const double rho =
            Eigen::Vector2d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy)
                .norm();
        const double t2 = theta * theta;
        const double t3 = theta * t2;
        d_matrix->row(row) << t3, t3 * t2, t3 * t2 * t2, t3 * t2 * t2 * t2;
        (*d_vector)(row) = rho - theta;
      },
      why);
}

std::optional<IntrinsicsSeed> SeedIntrinsics(
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    const Eigen::Vector2i& image_size,
    std::string* why) {
  std::optional<IntrinsicsSeed> best =
      SeedPinhole(p_on_board, pixels, image_size, why);
  if (!best) return std::nullopt;
  const std::optional<Eigen::Vector2d> k = RadialDistortionFromPoses(
      best->camera_matrix, best->camera_from_board, p_on_board, pixels, why);
  if (!k) return std::nullopt;
  best->distortion = *k;
  best->rms_error_px = RadialRmsPx(*best, p_on_board, pixels);
  // Zhang sec. 3.3, alternation: with k fixed, undistort the pixels and redo
  // homographies, K and poses in closed form; with those fixed, redo k (on the
  // observed pixels). Kept while the RMS drops.
  for (int iteration = 0; iteration < kMaxAlternations; ++iteration) {
    const std::vector<std::vector<Eigen::Vector2d>> undistorted =
        UndistortRadial(best->camera_matrix, best->distortion, pixels);
    std::string ignored;
    std::optional<IntrinsicsSeed> next =
        SeedPinhole(p_on_board, undistorted, image_size, &ignored);
    if (!next) break;
    const std::optional<Eigen::Vector2d> next_k =
        RadialDistortionFromPoses(next->camera_matrix,
                                  next->camera_from_board,
                                  p_on_board,
                                  pixels,
                                  &ignored);
    if (!next_k) break;
    next->distortion = *next_k;
    next->rms_error_px = RadialRmsPx(*next, p_on_board, pixels);
    if (!(next->rms_error_px < best->rms_error_px)) break;
    const bool converged = next->rms_error_px >
                           (1.0 - kAlternationRelDecrease) * best->rms_error_px;
    best = std::move(next);
    best->alternations = iteration + 1;
    if (converged) break;
  }
  return best;
}

std::optional<IntrinsicsSeed> SeedKannalaBrandt(
    const std::vector<std::vector<Eigen::Vector2d>>& p_on_board,
    const std::vector<std::vector<Eigen::Vector2d>>& pixels,
    const Eigen::Vector2i& image_size,
    std::string* why) {
  std::optional<IntrinsicsSeed> seed =
      SeedPinhole(p_on_board, pixels, image_size, why);
  if (!seed) return std::nullopt;
  const std::optional<Eigen::Vector4d> k = KannalaBrandtFromPoses(
      seed->camera_matrix, seed->camera_from_board, p_on_board, pixels, why);
  if (!k) return std::nullopt;
  seed->distortion = *k;
  const Eigen::Matrix3d& km = seed->camera_matrix;
  double sum_squares = 0.0;
  int count = 0;
  for (size_t v = 0; v < pixels.size(); ++v) {
    for (size_t i = 0; i < pixels[v].size(); ++i) {
      const Eigen::Vector3d p =
          BoardPointInCamera(seed->camera_from_board[v], p_on_board[v][i]);
      const double r = p.head<2>().norm();
      const double theta = std::atan2(r, p.z());
      const double t2 = theta * theta;
      const double theta_d =
          theta * (1.0 + t2 * ((*k)(0) +
                               t2 * ((*k)(1) + t2 * ((*k)(2) + t2 * (*k)(3)))));
      const Eigen::Vector2d xd =
          r > 0.0 ? Eigen::Vector2d(p.head<2>() * (theta_d / r))
                  : Eigen::Vector2d::Zero();
      const Eigen::Vector2d uv(km(0, 0) * xd.x() + km(0, 2),
                               km(1, 1) * xd.y() + km(1, 2));
      sum_squares += (uv - pixels[v][i]).squaredNorm();
      count += 2;
    }
  }
  seed->rms_error_px = std::sqrt(sum_squares / std::max(1, count));
  return seed;
}

}  // namespace calib
