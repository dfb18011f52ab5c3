#include "core/solvers/homography.h"

#include "core/geometry/rigid3.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;

// Noise-free pixels of O(100) px through a normalized DLT: round-off of a 108 x
// 9 SVD, ~1e-12 px in practice.
constexpr double kNoiseFreeTolPx = 1e-9;
// Corner noise of the noisy tests (px, per axis).
constexpr double kNoiseSigmaPx = 0.5;
// The algebraic (ours) and the geometric (OpenCV's LM-polished) optimum differ
// by a fraction of either fit's own error, sigma sqrt(8 / 54) ~ 0.4 sigma at a
// corner of a 54-corner board: within 0.2 sigma at every corner (measured max
// 0.07 px over 20 boards at 0.5 px noise).
constexpr double kVsOpenCvTolPx = 0.2 * kNoiseSigmaPx;

constexpr int kBoardCols = 9;
constexpr int kBoardRows = 6;
constexpr double kSquareM = 0.025;
constexpr int kWidth = 640;
constexpr int kHeight = 480;

Eigen::Matrix3d TrueK() {
  Eigen::Matrix3d k;
  k << 610.0, 0.0, 327.3, 0.0, 605.0, 242.8, 0.0, 0.0, 1.0;
  return k;
}

std::vector<Eigen::Vector2d> BoardPoints() {
  std::vector<Eigen::Vector2d> points;
  for (int r = 0; r < kBoardRows; ++r) {
    for (int c = 0; c < kBoardCols; ++c) {
      points.emplace_back(c * kSquareM, r * kSquareM);
    }
  }
  return points;
}

Eigen::Vector2d Project(const Eigen::Matrix3d& k, const Eigen::Vector3d& p) {
  return (k * p).hnormalized();
}

Eigen::Vector2d Map(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
  return (h * p.homogeneous()).hnormalized();
}

// A random tilted board pose with every corner inside the image.
Rigid3 RandomBoardPose(std::vector<Eigen::Vector2d>* pixels) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Vector3d centre(0.5 * (kBoardCols - 1) * kSquareM,
                               0.5 * (kBoardRows - 1) * kSquareM,
                               0.0);
  while (true) {
    const double phi = 2.0 * M_PI * uniform(Random());
    const double tilt = (10.0 + 30.0 * uniform(Random())) * M_PI / 180.0;
    const double spin = (-30.0 + 60.0 * uniform(Random())) * M_PI / 180.0;
    const Eigen::Quaterniond rotation(
        Eigen::AngleAxisd(tilt,
                          Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0)) *
        Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()));
    const double z = 0.35 + 0.25 * uniform(Random());
    const Eigen::Vector3d p(0.15 * z * (2.0 * uniform(Random()) - 1.0),
                            0.1 * z * (2.0 * uniform(Random()) - 1.0),
                            z);
    const Rigid3 camera_from_board(rotation, p - rotation * centre);
    pixels->clear();
    bool inside = true;
    for (const Eigen::Vector2d& b : BoardPoints()) {
      const Eigen::Vector2d uv = Project(
          TrueK(), camera_from_board * Eigen::Vector3d(b.x(), b.y(), 0));
      inside = inside && uv.x() >= 0 && uv.y() >= 0 && uv.x() <= kWidth - 1 &&
               uv.y() <= kHeight - 1;
      pixels->push_back(uv);
    }
    if (inside) return camera_from_board;
  }
}

double MaxMapError(const Eigen::Matrix3d& h,
                   const std::vector<Eigen::Vector2d>& from,
                   const std::vector<Eigen::Vector2d>& to) {
  double error = 0.0;
  for (size_t i = 0; i < from.size(); ++i) {
    error = std::max(error, (Map(h, from[i]) - to[i]).norm());
  }
  return error;
}

TEST(EstimateHomography, ExactOnNoiseFreeBoards) {
  const std::vector<Eigen::Vector2d> board = BoardPoints();
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> pixels;
    const Rigid3 pose = RandomBoardPose(&pixels);
    std::string why;
    const std::optional<Eigen::Matrix3d> h =
        EstimateHomography(board, pixels, &why);
    ASSERT_TRUE(h.has_value()) << why;
    worst = std::max(worst, MaxMapError(*h, board, pixels));
    // Unit Frobenius norm, and the sign of lambda K [r1 r2 t] with lambda > 0.
    EXPECT_NEAR(h->norm(), 1.0, 1e-12);
    Eigen::Matrix3d truth;
    const Eigen::Matrix3d r = pose.rotation.toRotationMatrix();
    truth << r.col(0), r.col(1), pose.translation;
    truth = TrueK() * truth;
    truth /= truth.norm();
    EXPECT_LE((*h - truth).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_LE(worst, kNoiseFreeTolPx);
  std::cout << "max noise-free error: " << worst << " px\n";
  RecordProperty("max_error_px", std::to_string(worst));
}

TEST(EstimateHomography, ExactOnFourPoints) {
  const std::vector<Eigen::Vector2d> plane = {
      {0.0, 0.0}, {1.0, 0.1}, {0.9, 1.2}, {-0.1, 0.8}};
  Eigen::Matrix3d truth;
  truth << 300.0, 20.0, 100.0, -15.0, 280.0, 80.0, 0.05, -0.1, 1.0;
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector2d& p : plane) pixels.push_back(Map(truth, p));
  std::string why;
  const std::optional<Eigen::Matrix3d> h =
      EstimateHomography(plane, pixels, &why);
  ASSERT_TRUE(h.has_value()) << why;
  EXPECT_LE(MaxMapError(*h, plane, pixels), kNoiseFreeTolPx);
  EXPECT_LE((*h - truth / truth.norm()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(EstimateHomography, AgreesWithOpenCvOnNoisyBoards) {
  const std::vector<Eigen::Vector2d> board = BoardPoints();
  std::normal_distribution<double> noise(0.0, kNoiseSigmaPx);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> pixels;
    RandomBoardPose(&pixels);
    std::vector<cv::Point2d> cv_board, cv_pixels;
    for (size_t i = 0; i < pixels.size(); ++i) {
      pixels[i] += Eigen::Vector2d(noise(Random()), noise(Random()));
      cv_board.emplace_back(board[i].x(), board[i].y());
      cv_pixels.emplace_back(pixels[i].x(), pixels[i].y());
    }
    std::string why;
    const std::optional<Eigen::Matrix3d> h =
        EstimateHomography(board, pixels, &why);
    ASSERT_TRUE(h.has_value()) << why;
    // Method 0: least squares on all points (normalized DLT + LM polish).
    const cv::Mat cv_h = cv::findHomography(cv_board, cv_pixels, 0);
    ASSERT_FALSE(cv_h.empty());
    Eigen::Matrix3d expected;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) expected(r, c) = cv_h.at<double>(r, c);
    }
    double difference = 0.0;
    for (const Eigen::Vector2d& b : board) {
      difference = std::max(difference, (Map(*h, b) - Map(expected, b)).norm());
    }
    worst = std::max(worst, difference);
    // Same homography up to scale: OpenCV scales H(2,2) = 1.
    const Eigen::Matrix3d scaled =
        expected / expected.norm() * (expected(2, 2) * (*h)(2, 2) > 0 ? 1 : -1);
    EXPECT_LE((*h - scaled).cwiseAbs().maxCoeff(), 1e-3);
  }
  EXPECT_LE(worst, kVsOpenCvTolPx);
  std::cout << "max difference to cv::findHomography(0): " << worst << " px\n";
  RecordProperty("max_difference_to_opencv_px", std::to_string(worst));
}

void ExpectDegenerate(const std::vector<Eigen::Vector2d>& plane,
                      const std::vector<Eigen::Vector2d>& pixels,
                      const std::string& reason_part) {
  std::string why;
  EXPECT_FALSE(EstimateHomography(plane, pixels, &why).has_value());
  EXPECT_NE(why.find(reason_part), std::string::npos)
      << "reason '" << why << "' lacks '" << reason_part << "'";
  // A null `why` is allowed.
  EXPECT_FALSE(EstimateHomography(plane, pixels, nullptr).has_value());
}

TEST(EstimateHomography, DegenerateInputsGiveReasons) {
  Eigen::Matrix3d truth;
  truth << 300.0, 20.0, 100.0, -15.0, 280.0, 80.0, 0.05, -0.1, 1.0;
  const auto map = [&](const std::vector<Eigen::Vector2d>& points) {
    std::vector<Eigen::Vector2d> result;
    for (const Eigen::Vector2d& p : points) result.push_back(Map(truth, p));
    return result;
  };
  const std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {0, 1}};
  ExpectDegenerate({}, {}, "at least 4");
  ExpectDegenerate(three, map(three), "at least 4");
  const std::vector<Eigen::Vector2d> four = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  ExpectDegenerate(four, map(three), "differ in number");

  // A board row: collinear on the plane and in the image.
  std::vector<Eigen::Vector2d> row;
  for (int c = 0; c < kBoardCols; ++c) row.emplace_back(c * kSquareM, 0.0);
  ExpectDegenerate(row, map(row), "collinear");
  ExpectDegenerate(row, map(row), "plane points");
  // Only the pixels on a line (off by 1e-10 px).
  std::vector<Eigen::Vector2d> line_pixels;
  for (int i = 0; i < 4; ++i) line_pixels.emplace_back(10.0 * i, 5.0 * i);
  line_pixels[1].y() += 1e-10;
  ExpectDegenerate(four, line_pixels, "pixels are collinear");
  ExpectDegenerate(four, {{3, 3}, {3, 3}, {3, 3}, {3, 3}}, "coincide");

  // 3 of 4 points on a line: the centred sets span the plane, but H is not
  // fixed.
  const std::vector<Eigen::Vector2d> three_on_line = {
      {0, 0}, {1, 0}, {2, 0}, {0, 1}};
  ExpectDegenerate(three_on_line, map(three_on_line), "do not fix");

  std::vector<Eigen::Vector2d> not_finite = four;
  not_finite[2].x() = std::nan("");
  ExpectDegenerate(not_finite, map(four), "not finite");

  // Points on both sides of the line at infinity (w = 0 at x = 1 for this H).
  Eigen::Matrix3d across;
  across << 1, 0, 0, 0, 1, 0, -1, 0, 1;
  const std::vector<Eigen::Vector2d> straddling = {
      {0, 0}, {0.5, 1}, {2, 0}, {3, 1}, {0.2, 2}};
  std::vector<Eigen::Vector2d> straddling_pixels;
  for (const Eigen::Vector2d& p : straddling)
    straddling_pixels.push_back(Map(across, p));
  ExpectDegenerate(straddling, straddling_pixels, "both sides");
}

}  // namespace
}  // namespace calib
