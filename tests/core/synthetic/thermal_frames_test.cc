#include "core/synthetic/thermal_frames.h"

#include "core/camera/camera_model.h"
#include "core/detect/chessboard.h"
#include "core/synthetic/board_images.h"

#include <Eigen/Core>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Project/Unproject of the same model round-trip to Newton's tolerance.
constexpr double kRoundTripTolPx = 1e-6;
// ThermalFrame's corners are ProjectBoardCorners' (the same double
// arithmetic); an independent Project of the composed pose differs by
// round-off only.
constexpr double kTruthTolPx = 1e-9;
// Detected vs true RGB corners, noise 2 grey levels, blur 0.5 px: board
// images measure ~0.05 px RMS noise-free and the noise adds ~0.03 px; the
// squares here are ~30-45 px (larger than board_images' ~25 px). A wrong
// convention or corner order would be >= 0.5 px.
constexpr double kDetectedRmsPx = 0.15;

// The frames every test below looks at, rendered once (two renderers, ~3 s).
class ThermalFramesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = new ThermalRig(DefaultThermalRig());
    options_ = new ThermalFrameOptions;
    std::mt19937_64 rng(7);
    std::optional<std::vector<ThermalFrame>> frames =
        RenderThermalFrames(*rig_, *options_, &rng);
    ASSERT_TRUE(frames.has_value());
    frames_ = new std::vector<ThermalFrame>(std::move(*frames));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete options_;
    delete rig_;
  }
  static ThermalRig* rig_;
  static ThermalFrameOptions* options_;
  static std::vector<ThermalFrame>* frames_;
};

ThermalRig* ThermalFramesTest::rig_ = nullptr;
ThermalFrameOptions* ThermalFramesTest::options_ = nullptr;
std::vector<ThermalFrame>* ThermalFramesTest::frames_ = nullptr;

// The RGB-frame depth z of the board plane of rgb_from_board along the ray
// (x, y, 1) of pixel (u, v) of a pinhole camera, and the hit point on the
// board (m).
double PlaneDepth(const CameraSpec& rgb,
                  const Rigid3& rgb_from_board,
                  int u,
                  int v,
                  Eigen::Vector2d* on_board) {
  const std::vector<double>& k = rgb.params;
  const Eigen::Vector3d ray((u - k[2]) / k[0], (v - k[3]) / k[1], 1.0);
  const Eigen::Matrix3d r = rgb_from_board.rotation.toRotationMatrix();
  const Eigen::Vector3d normal = r.col(2);
  const double z = normal.dot(rgb_from_board.translation) / normal.dot(ray);
  *on_board =
      (r.transpose() * (z * ray - rgb_from_board.translation)).head<2>();
  return z;
}

TEST(DefaultThermalRig, IsLikeTheLabsAndItsThermalLensInvertsEverywhere) {
  const ThermalRig rig = DefaultThermalRig();
  std::string error;
  ASSERT_TRUE(CheckThermalRig(rig, &error)) << error;
  EXPECT_EQ(rig.rgb.type, CameraModelType::kPinhole);
  EXPECT_EQ(rig.rgb.params,
            (std::vector<double>{612.71576, 612.72723, 323.80862, 238.39876}));
  EXPECT_EQ(rig.rgb.image_size, Eigen::Vector2i(640, 480));
  EXPECT_EQ(rig.thermal.type, CameraModelType::kRadtan5);
  EXPECT_EQ(rig.thermal.image_size, Eigen::Vector2i(640, 512));
  // A few degrees and a few centimetres.
  const double angle_deg =
      rig.thermal_from_rgb.RotationVector().norm() * 180.0 / kPi;
  EXPECT_GT(angle_deg, 2.0);
  EXPECT_LT(angle_deg, 8.0);
  const double baseline_m = rig.thermal_from_rgb.translation.norm();
  EXPECT_GT(baseline_m, 0.02);
  EXPECT_LT(baseline_m, 0.08);

  // Every pixel of the thermal image, the corners included, unprojects and
  // projects back; the barrel is strong (the image corner is > 5 % inside
  // where a pinhole would put it).
  const CameraSpec& t = rig.thermal;
  for (int v = 0; v <= 511; v += 7) {
    for (const int u : {0, 1, 160, 320, 480, 638, 639}) {
      for (const Eigen::Vector2d& pixel :
           {Eigen::Vector2d(u, v), Eigen::Vector2d(u, 511.0)}) {
        Eigen::Vector3d ray;
        ASSERT_TRUE(Unproject(t.type, t.params.data(), pixel, &ray))
            << pixel.transpose();
        Eigen::Vector2d back;
        ASSERT_TRUE(Project(t.type, t.params.data(), ray, &back));
        EXPECT_LT((back - pixel).norm(), kRoundTripTolPx) << pixel.transpose();
      }
    }
  }
  Eigen::Vector3d ray;
  ASSERT_TRUE(Unproject(t.type, t.params.data(), Eigen::Vector2d(0, 0), &ray));
  const Eigen::Vector2d pinhole(t.params[0] * ray.x() / ray.z() + t.params[2],
                                t.params[1] * ray.y() / ray.z() + t.params[3]);
  EXPECT_GT((pinhole - Eigen::Vector2d(t.params[2], t.params[3])).norm(),
            1.05 * Eigen::Vector2d(t.params[2], t.params[3]).norm());
}

TEST(ThermalFrameOptions, DefaultsAreTheLabsBoardAndBadValuesAreNamed) {
  const ThermalFrameOptions defaults;
  std::string error;
  EXPECT_TRUE(defaults.Check(&error)) << error;
  EXPECT_EQ(defaults.board.cols, 6);
  EXPECT_EQ(defaults.board.rows, 5);
  EXPECT_EQ(defaults.board.square_m, 0.0205);
  EXPECT_EQ(defaults.depth_unit_m, 0.001);

  const auto expect_bad = [](void (*change)(ThermalFrameOptions*),
                             const std::string& field) {
    ThermalFrameOptions options;
    change(&options);
    std::string why;
    EXPECT_FALSE(options.Check(&why)) << field;
    EXPECT_NE(why.find(field), std::string::npos) << why;
  };
  expect_bad([](ThermalFrameOptions* o) { o->num_frames = 0; }, "num_frames");
  expect_bad([](ThermalFrameOptions* o) { o->min_distance_m = 0.5; },
             "min_distance_m");
  expect_bad([](ThermalFrameOptions* o) { o->max_tilt_deg = 85; },
             "max_tilt_deg");
  expect_bad([](ThermalFrameOptions* o) { o->depth_noise_m = -1e-3; },
             "depth_noise_m");
  expect_bad([](ThermalFrameOptions* o) { o->depth_unit_m = 0; },
             "depth_unit_m");
  expect_bad([](ThermalFrameOptions* o) { o->background_depth_m = 0.5; },
             "background_depth_m");
  expect_bad([](ThermalFrameOptions* o) { o->num_corner_holes = 31; },
             "num_corner_holes");
  expect_bad([](ThermalFrameOptions* o) { o->depth_blob_fraction = NAN; },
             "depth_blob_fraction");
  expect_bad([](ThermalFrameOptions* o) { o->thermal_rim_width_squares = 1; },
             "thermal_rim_width_squares");
  expect_bad([](ThermalFrameOptions* o) { o->thermal_rim_level = 300; },
             "grey levels");
  // The BoardImageOptions handed to the renderers are valid.
  EXPECT_TRUE(defaults.RgbImageOptions().Check(&error)) << error;
  EXPECT_TRUE(defaults.ThermalImageOptions().Check(&error)) << error;
  EXPECT_EQ(defaults.ThermalImageOptions().black_level, 210.0);
}

TEST_F(ThermalFramesTest, ImagesHaveTheTypesAndSizesOfTheRig) {
  ASSERT_EQ(frames_->size(), 6u);
  for (const ThermalFrame& frame : *frames_) {
    EXPECT_EQ(frame.rgb.type(), CV_8UC3);
    EXPECT_EQ(frame.rgb.cols, 640);
    EXPECT_EQ(frame.rgb.rows, 480);
    EXPECT_EQ(frame.depth.type(), CV_16UC1);
    EXPECT_EQ(frame.depth.cols, 640);
    EXPECT_EQ(frame.depth.rows, 480);
    EXPECT_EQ(frame.thermal.type(), CV_8UC1);
    EXPECT_EQ(frame.thermal.cols, 640);
    EXPECT_EQ(frame.thermal.rows, 512);
  }
}

TEST_F(ThermalFramesTest, TruthCornersAreTheProjectionsThroughBothCameras) {
  const std::vector<Eigen::Vector3d> points =
      BoardCornerPoints3(options_->board);
  for (const ThermalFrame& frame : *frames_) {
    ASSERT_EQ(frame.rgb_corners.size(), 30u);
    ASSERT_EQ(frame.thermal_corners.size(), 30u);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d p_in_rgb = frame.rgb_from_board * points[i];
      const Eigen::Vector3d p_in_thermal = rig_->thermal_from_rgb * p_in_rgb;
      Eigen::Vector2d rgb_pixel, thermal_pixel;
      ASSERT_TRUE(Project(
          rig_->rgb.type, rig_->rgb.params.data(), p_in_rgb, &rgb_pixel));
      ASSERT_TRUE(Project(rig_->thermal.type,
                          rig_->thermal.params.data(),
                          p_in_thermal,
                          &thermal_pixel));
      EXPECT_LT((frame.rgb_corners[i] - rgb_pixel).norm(), kTruthTolPx);
      EXPECT_LT((frame.thermal_corners[i] - thermal_pixel).norm(), kTruthTolPx);
    }
  }
}

TEST_F(ThermalFramesTest, EveryBoardIsInsideBothImagesAndTheViewsDiffer) {
  const PlanarBoard& board = options_->board;
  const double s = board.square_m;
  const double m = options_->margin_squares * s;
  std::vector<Eigen::Vector3d> normals;
  for (const ThermalFrame& frame : *frames_) {
    for (const auto& [camera, camera_from_board] :
         {std::make_pair(rig_->rgb, frame.rgb_from_board),
          std::make_pair(rig_->thermal,
                         rig_->thermal_from_rgb * frame.rgb_from_board)}) {
      // The camera is on the board's front side.
      EXPECT_LT(camera_from_board.Inverse().translation.z(), 0.0);
      // The outline of the board, margin included, is in the image.
      for (int k = 0; k <= 40; ++k) {
        const double f = k / 40.0;
        const double x = -s - m + f * ((board.cols + 1) * s + 2 * m);
        const double y = -s - m + f * ((board.rows + 1) * s + 2 * m);
        for (const Eigen::Vector3d& p :
             {Eigen::Vector3d(x, -s - m, 0),
              Eigen::Vector3d(x, board.rows * s + m, 0),
              Eigen::Vector3d(-s - m, y, 0),
              Eigen::Vector3d(board.cols * s + m, y, 0)}) {
          Eigen::Vector2d pixel;
          ASSERT_TRUE(Project(camera.type,
                              camera.params.data(),
                              camera_from_board * p,
                              &pixel));
          EXPECT_GE(pixel.minCoeff(), 0.0);
          EXPECT_LE(pixel.x(), camera.image_size.x() - 1.0);
          EXPECT_LE(pixel.y(), camera.image_size.y() - 1.0);
        }
      }
    }
    for (const auto& [corners, size] :
         {std::make_pair(frame.rgb_corners, rig_->rgb.image_size),
          std::make_pair(frame.thermal_corners, rig_->thermal.image_size)}) {
      for (const Eigen::Vector2d& c : corners) {
        EXPECT_GE(c.minCoeff(), options_->border_margin_px);
        EXPECT_LE(c.x(), size.x() - 1.0 - options_->border_margin_px);
        EXPECT_LE(c.y(), size.y() - 1.0 - options_->border_margin_px);
      }
    }
    const Eigen::Vector3d normal =
        frame.rgb_from_board.rotation * Eigen::Vector3d::UnitZ();
    // Tilted by the options' range.
    const double tilt_deg =
        std::acos(std::clamp(normal.z(), -1.0, 1.0)) * 180.0 / kPi;
    EXPECT_GE(tilt_deg, options_->min_tilt_deg - 1e-9);
    EXPECT_LE(tilt_deg, options_->max_tilt_deg + 1e-9);
    const Eigen::Vector3d center =
        frame.rgb_from_board * Eigen::Vector3d((board.cols - 1) * s / 2,
                                               (board.rows - 1) * s / 2,
                                               0.0);
    EXPECT_GE(center.z(), options_->min_distance_m - 1e-12);
    EXPECT_LE(center.z(), options_->max_distance_m + 1e-12);
    normals.push_back(normal);
  }
  // The tilt directions go round: every two consecutive frames' normals
  // (tilt axes 60 +- 30 deg apart, tilts >= 10 deg) differ by > 5 deg, so
  // no two views share an orientation.
  for (size_t k = 0; k + 1 < normals.size(); ++k) {
    EXPECT_GT(
        std::acos(std::min(1.0, normals[k].dot(normals[k + 1]))) * 180.0 / kPi,
        5.0)
        << k;
  }
}

TEST_F(ThermalFramesTest, DepthIsThePlaneDepthWithinNoiseAndQuantisation) {
  const double unit = options_->depth_unit_m;
  // Rounding adds at most half a unit; the Gaussian noise stays within 5
  // sigma over the ~10^5 board pixels (a 5.3 sigma excursion has
  // probability 1e-7 per pixel).
  const double tol_m = 0.5 * unit + 5.3 * options_->depth_noise_m;
  const double s = options_->board.square_m;
  const double m = options_->margin_squares * s;
  for (const ThermalFrame& frame : *frames_) {
    double sum = 0.0, sum_squared = 0.0;
    int on_board = 0, zeros = 0, background = 0;
    for (int v = 0; v < frame.depth.rows; ++v) {
      for (int u = 0; u < frame.depth.cols; ++u) {
        Eigen::Vector2d q;
        const double z = PlaneDepth(rig_->rgb, frame.rgb_from_board, u, v, &q);
        const uint16_t d = frame.depth.at<uint16_t>(v, u);
        // 1 mm inside the board's edge: on the board; 1 mm outside: the
        // wall.
        const bool inside = q.x() > -s - m + 1e-3 &&
                            q.x() < options_->board.cols * s + m - 1e-3 &&
                            q.y() > -s - m + 1e-3 &&
                            q.y() < options_->board.rows * s + m - 1e-3;
        const bool outside = q.x() < -s - m - 1e-3 ||
                             q.x() > options_->board.cols * s + m + 1e-3 ||
                             q.y() < -s - m - 1e-3 ||
                             q.y() > options_->board.rows * s + m + 1e-3;
        if (inside) {
          if (d == 0) {
            ++zeros;
            continue;
          }
          const double error = d * unit - z;
          EXPECT_LE(std::abs(error), tol_m) << u << "," << v;
          sum += error;
          sum_squared += error * error;
          ++on_board;
        } else if (outside) {
          EXPECT_NEAR(d * unit,
                      options_->background_depth_m,
                      0.5 * unit + 5.3 * options_->depth_noise_m);
          ++background;
        }
      }
    }
    ASSERT_GT(on_board, 10000);
    EXPECT_GT(background, 10000);
    // Noise plus uniform rounding: RMS sqrt(sigma^2 + unit^2 / 12) = 0.58 mm;
    // the mean is ~0 (the noise and rounding are unbiased): 3 sigma of the
    // mean over >= 10^4 pixels is < 0.02 mm.
    const double mean = sum / on_board;
    const double rms = std::sqrt(sum_squared / on_board);
    const double expected_rms =
        std::sqrt(std::pow(options_->depth_noise_m, 2) + unit * unit / 12.0);
    EXPECT_LT(std::abs(mean), 2e-5);
    EXPECT_NEAR(rms, expected_rms, 0.05 * expected_rms);
    // The holes: one corner disc of 0.3 squares and blobs of ~2 % of the
    // board's area (overlaps and blobs off the edge make it less).
    const double board_area_px = on_board + zeros;
    EXPECT_GT(zeros, 0);
    EXPECT_LT(zeros / board_area_px, 0.06);
  }
}

TEST_F(ThermalFramesTest, CornerHolesAreZeroAndListed) {
  for (const ThermalFrame& frame : *frames_) {
    EXPECT_GE(static_cast<int>(frame.corners_in_holes.size()),
              options_->num_corner_holes);
    EXPECT_TRUE(std::is_sorted(frame.corners_in_holes.begin(),
                               frame.corners_in_holes.end()));
    for (int i = 0; i < static_cast<int>(frame.rgb_corners.size()); ++i) {
      const Eigen::Vector2d& c = frame.rgb_corners[i];
      const uint16_t d =
          frame.depth.at<uint16_t>(static_cast<int>(std::lround(c.y())),
                                   static_cast<int>(std::lround(c.x())));
      const bool listed = std::find(frame.corners_in_holes.begin(),
                                    frame.corners_in_holes.end(),
                                    i) != frame.corners_in_holes.end();
      EXPECT_EQ(listed, d == 0) << i;
    }
  }
}

TEST_F(ThermalFramesTest, CornersAreSaddlesOfInvertedPolarityWithARim) {
  const PlanarBoard& board = options_->board;
  const double s = board.square_m;
  const std::vector<Eigen::Vector3d> points = BoardCornerPoints3(board);
  for (const ThermalFrame& frame : *frames_) {
    const Rigid3 thermal_from_board =
        rig_->thermal_from_rgb * frame.rgb_from_board;
    for (const Eigen::Vector3d& corner : points) {
      // The four squares around the corner, sampled 0.3 squares in along
      // the diagonals: square (floor(x / s) + 1, floor(y / s) + 1) is
      // RGB-black for an even sum (board_images.h).
      for (const double dx : {-0.3, 0.3}) {
        for (const double dy : {-0.3, 0.3}) {
          const Eigen::Vector3d p = corner + Eigen::Vector3d(dx, dy, 0) * s;
          const int parity = (static_cast<int>(std::floor(p.x() / s)) + 1 +
                              static_cast<int>(std::floor(p.y() / s)) + 1) %
                             2;
          Eigen::Vector2d thermal_pixel, rgb_pixel;
          ASSERT_TRUE(Project(rig_->thermal.type,
                              rig_->thermal.params.data(),
                              thermal_from_board * p,
                              &thermal_pixel));
          ASSERT_TRUE(Project(rig_->rgb.type,
                              rig_->rgb.params.data(),
                              frame.rgb_from_board * p,
                              &rgb_pixel));
          const int t = frame.thermal.at<uint8_t>(
              static_cast<int>(std::lround(thermal_pixel.y())),
              static_cast<int>(std::lround(thermal_pixel.x())));
          const int r = frame.rgb.at<cv::Vec3b>(
              static_cast<int>(std::lround(rgb_pixel.y())),
              static_cast<int>(std::lround(rgb_pixel.x())))[1];
          // Levels 210 / 70 (thermal) and 30 / 220 (RGB), +- blur and noise.
          if (parity == 0) {
            EXPECT_GT(t, 180);
            EXPECT_LT(r, 60);
          } else {
            EXPECT_LT(t, 100);
            EXPECT_GT(r, 190);
          }
        }
      }
    }
    // The rim: the middle of the band just above the top row of squares is
    // brighter than the background and the margin (170 vs 100, less the
    // 1 px blur of a ~4 px band).
    const double rim_y = -s - 0.5 * options_->thermal_rim_width_squares * s;
    for (const double x : {0.5 * s, 2.5 * s, 4.5 * s}) {
      Eigen::Vector2d pixel;
      ASSERT_TRUE(Project(rig_->thermal.type,
                          rig_->thermal.params.data(),
                          thermal_from_board * Eigen::Vector3d(x, rim_y, 0),
                          &pixel));
      EXPECT_GT(
          frame.thermal.at<uint8_t>(static_cast<int>(std::lround(pixel.y())),
                                    static_cast<int>(std::lround(pixel.x()))),
          130);
    }
  }
}

TEST_F(ThermalFramesTest, TheChessboardDetectorFindsTheRgbCorners) {
  ChessboardOptions detect;
  detect.cols = options_->board.cols;
  detect.rows = options_->board.rows;
  for (size_t k = 0; k < frames_->size(); ++k) {
    SCOPED_TRACE(k);
    const ThermalFrame& frame = (*frames_)[k];
    const ChessboardDetection detection = DetectChessboard(frame.rgb, detect);
    ASSERT_TRUE(detection.found) << detection.reason;
    ASSERT_EQ(detection.corners.size(), frame.rgb_corners.size());
    double sum_squared = 0.0;
    for (size_t i = 0; i < frame.rgb_corners.size(); ++i) {
      sum_squared +=
          (detection.corners[i] - frame.rgb_corners[i]).squaredNorm();
    }
    EXPECT_LT(std::sqrt(sum_squared / frame.rgb_corners.size()),
              kDetectedRmsPx);
  }
}

TEST(RenderDepth, NoiseFreeDepthIsThePlaneDepthRoundedToUnits) {
  const ThermalRig rig = DefaultThermalRig();
  ThermalFrameOptions options;
  options.depth_noise_m = 0.0;
  options.background_depth_m = 0.0;
  const Rigid3 rgb_from_board(Eigen::Quaterniond(Eigen::AngleAxisd(
                                  0.4, Eigen::Vector3d(1, 1, 0).normalized())),
                              Eigen::Vector3d(-0.05, -0.04, 0.33));
  const cv::Mat depth = RenderDepth(rig.rgb, rgb_from_board, options, nullptr);
  ASSERT_EQ(depth.type(), CV_16UC1);
  const double s = options.board.square_m;
  const double m = options.margin_squares * s;
  int on_board = 0;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      Eigen::Vector2d q;
      const double z = PlaneDepth(rig.rgb, rgb_from_board, u, v, &q);
      const bool inside = q.x() >= -s - m && q.x() < 6 * s + m &&
                          q.y() >= -s - m && q.y() < 5 * s + m;
      const uint16_t d = depth.at<uint16_t>(v, u);
      if (inside) {
        // Exactly the rounded plane depth (no holes without RenderThermal-
        // Frames).
        EXPECT_EQ(d, static_cast<uint16_t>(std::lround(z / 0.001)))
            << u << "," << v;
        ++on_board;
      } else {
        EXPECT_EQ(d, 0) << u << "," << v;
      }
    }
  }
  EXPECT_GT(on_board, 20000);
}

TEST(RenderThermalFrames, SameRngSameFramesAndUnplaceableBoardsFail) {
  const ThermalRig rig = DefaultThermalRig();
  ThermalFrameOptions options;
  options.num_frames = 2;
  options.supersampling = 1;
  std::mt19937_64 a(3), b(3);
  const auto first = RenderThermalFrames(rig, options, &a);
  const auto second = RenderThermalFrames(rig, options, &b);
  ASSERT_TRUE(first && second);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(cv::norm((*first)[k].rgb, (*second)[k].rgb, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm((*first)[k].depth, (*second)[k].depth, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm((*first)[k].thermal, (*second)[k].thermal, cv::NORM_INF),
              0);
    EXPECT_EQ((*first)[k].corners_in_holes, (*second)[k].corners_in_holes);
  }
  // A 0.3 m board cannot fit in the thermal image at <= 0.42 m.
  options.board.square_m = 0.05;
  std::mt19937_64 c(3);
  options.max_attempts_per_frame = 50;
  EXPECT_FALSE(RandomThermalBoardPoses(rig, options, &c).has_value());
}

}  // namespace
}  // namespace calib
