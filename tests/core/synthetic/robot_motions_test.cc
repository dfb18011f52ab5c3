#include "core/synthetic/robot_motions.h"

#include "core/camera/camera_model.h"
#include "core/synthetic/board_images.h"
#include "tests/testing/random.h"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Compositions of a few rigid transforms of ~1 m: round-off ~1e-16 per step.
constexpr double kRelationTol = 1e-12;

const HandEyeSetup kSetups[] = {HandEyeSetup::kEyeInHand,
                                HandEyeSetup::kEyeToHand};
const RobotMotionKind kKinds[] = {RobotMotionKind::kGeneral,
                                  RobotMotionKind::kSingleAxis,
                                  RobotMotionKind::kPureTranslation};

RobotMotionOptions NoiseFree(HandEyeSetup setup, RobotMotionKind kind) {
  RobotMotionOptions options;
  options.setup = setup;
  options.kind = kind;
  options.camera_rotation_sigma_deg = 0.0;
  options.camera_translation_sigma_m = 0.0;
  options.robot_rotation_sigma_deg = 0.0;
  options.robot_translation_sigma_m = 0.0;
  return options;
}

CameraSpec Radtan5Camera() {
  CameraSpec camera;
  camera.type = CameraModelType::kRadtan5;
  camera.params = {520.0, 520.0, 319.5, 239.5, -0.25, 0.08, 0.0, 0.0, 0.0};
  camera.image_size = Eigen::Vector2i(640, 480);
  return camera;
}

RobotMotions Synthesize(const RobotMotionOptions& options) {
  std::string error;
  std::optional<RobotMotions> motions =
      SynthesizeRobotMotions(options, &Random(), &error);
  EXPECT_TRUE(motions.has_value()) << error;
  if (!motions) return RobotMotions();
  return *motions;
}

Rigid3 StationCOf(HandEyeSetup setup, const Rigid3& camera_from_target) {
  return setup == HandEyeSetup::kEyeInHand ? camera_from_target.Inverse()
                                           : camera_from_target;
}

std::string SetupName(HandEyeSetup setup) {
  return setup == HandEyeSetup::kEyeInHand ? "eye_in_hand" : "eye_to_hand";
}

double MaxAbsDiff(const Rigid3& a, const Rigid3& b) {
  return (a.ToMatrix4() - b.ToMatrix4()).cwiseAbs().maxCoeff();
}

TEST(SynthesizeRobotMotions, NoiseFreeStationsSatisfyTheRelation) {
  for (const HandEyeSetup setup : kSetups) {
    for (const RobotMotionKind kind : kKinds) {
      SCOPED_TRACE(SetupName(setup) + " kind " +
                   std::to_string(static_cast<int>(kind)));
      const RobotMotions m = Synthesize(NoiseFree(setup, kind));
      ASSERT_EQ(m.measured.size(), 20);
      ASSERT_EQ(m.measured.camera_from_target.size(), 20u);
      ASSERT_EQ(m.true_base_from_gripper.size(), 20u);
      ASSERT_EQ(m.true_camera_from_target.size(), 20u);
      EXPECT_EQ(m.setup, setup);
      for (int i = 0; i < 20; ++i) {
        // A_i X = Y C_i.
        const Rigid3& a = m.true_base_from_gripper[i];
        const Rigid3 c = StationCOf(setup, m.true_camera_from_target[i]);
        EXPECT_LT(MaxAbsDiff(a * m.x, m.y * c), kRelationTol) << i;
        // No noise: the measurements are the truth.
        EXPECT_LT(MaxAbsDiff(m.measured.base_from_gripper[i], a), 1e-15);
        EXPECT_LT(MaxAbsDiff(m.measured.camera_from_target[i],
                             m.true_camera_from_target[i]),
                  1e-15);
        EXPECT_FALSE(m.corrupted[i]);
      }
    }
  }
}

TEST(SynthesizeRobotMotions, DefaultRigsAreThoseOfTheHeader) {
  const RobotMotions in_hand = Synthesize(
      NoiseFree(HandEyeSetup::kEyeInHand, RobotMotionKind::kGeneral));
  // Camera ~10 cm from the flange looking along the gripper's z.
  EXPECT_NEAR(in_hand.x.translation.norm(), 0.1, 0.02);
  EXPECT_GT((in_hand.x.rotation * Eigen::Vector3d::UnitZ()).z(),
            std::cos(5.0 * kDeg));
  // Target 0.6 m in front of the base.
  EXPECT_NEAR(in_hand.y.translation.x(), 0.6, 0.05);
  const RobotMotions to_hand = Synthesize(
      NoiseFree(HandEyeSetup::kEyeToHand, RobotMotionKind::kGeneral));
  EXPECT_NEAR(to_hand.x.translation.norm(), 0.08, 0.01);
  EXPECT_NEAR(to_hand.y.translation.x(), 1.0, 1e-12);
  // The camera looks back towards the base (-x).
  EXPECT_LT((to_hand.y.rotation * Eigen::Vector3d::UnitZ()).x(), -0.8);
}

TEST(SynthesizeRobotMotions, GivenXAndYAreUsed) {
  RobotMotionOptions options =
      NoiseFree(HandEyeSetup::kEyeToHand, RobotMotionKind::kGeneral);
  options.x = Rigid3(calib::testing::RandomRotation(),
                     Eigen::Vector3d(0.01, 0.02, 0.1));
  options.y =
      Rigid3(calib::testing::RandomRotation(), Eigen::Vector3d(0.8, 0.3, 0.4));
  const RobotMotions m = Synthesize(options);
  EXPECT_EQ(m.x.ToMatrix4(), options.x->ToMatrix4());
  EXPECT_EQ(m.y.ToMatrix4(), options.y->ToMatrix4());
  for (int i = 0; i < m.measured.size(); ++i) {
    EXPECT_LT(MaxAbsDiff(m.true_base_from_gripper[i] * m.x,
                         m.y * m.true_camera_from_target[i]),
              kRelationTol);
  }
}

TEST(SynthesizeRobotMotions, CameraPlacementRespectsDistanceAndTilt) {
  RobotMotionOptions options =
      NoiseFree(HandEyeSetup::kEyeInHand, RobotMotionKind::kGeneral);
  options.num_stations = 200;
  options.min_distance_m = 0.5;
  options.max_distance_m = 0.7;
  options.max_tilt_deg = 30.0;
  const RobotMotions m = Synthesize(options);
  const Eigen::Vector3d center(4.0 * 0.03, 2.5 * 0.03, 0.0);
  for (const Rigid3& cft : m.true_camera_from_target) {
    const Eigen::Vector3d p = cft * center;
    EXPECT_GE(p.norm(), 0.5 - 1e-12);
    EXPECT_LE(p.norm(), 0.7 + 1e-12);
    // The centre lies within the aim jitter (3 deg per axis) of the axis.
    EXPECT_LT(std::acos(p.normalized().z()), 4.5 * kDeg);
    // The target's +z within the tilt of the optical axis.
    EXPECT_GE((cft.rotation * Eigen::Vector3d::UnitZ()).z(),
              std::cos(30.0 * kDeg) - 1e-12);
  }
}

TEST(SynthesizeRobotMotions, GeneralMotionsStep15To60DegAboutVariedAxes) {
  RobotMotionOptions options =
      NoiseFree(HandEyeSetup::kEyeInHand, RobotMotionKind::kGeneral);
  options.num_stations = 50;
  const RobotMotions m = Synthesize(options);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int i = 1; i < m.measured.size(); ++i) {
    const double step =
        RotationAngleBetween(m.true_base_from_gripper[i - 1].rotation,
                             m.true_base_from_gripper[i].rotation);
    EXPECT_GE(step, 15.0 * kDeg - 1e-9) << i;
    EXPECT_LE(step, 60.0 * kDeg + 1e-9) << i;
    const Eigen::Vector3d axis = (m.true_base_from_gripper[i - 1].Inverse() *
                                  m.true_base_from_gripper[i])
                                     .RotationVector()
                                     .normalized();
    scatter += axis * axis.transpose();
  }
  // Varied axes: no direction is missing from the relative rotations.
  const Eigen::Vector3d eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  EXPECT_GT(eigenvalues.minCoeff(), 0.05 * eigenvalues.sum());
}

TEST(SynthesizeRobotMotions, SingleAxisMotionsShareTheGripperZ) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(SetupName(setup));
    RobotMotionOptions options = NoiseFree(setup, RobotMotionKind::kSingleAxis);
    options.num_stations = 30;
    const RobotMotions m = Synthesize(options);
    double min_angle = 1e9, max_angle = -1e9, max_offset = 0.0;
    for (int i = 1; i < m.measured.size(); ++i) {
      // In the gripper frame every relative rotation is about z.
      const Eigen::Vector3d r =
          (m.true_base_from_gripper[0].Inverse() * m.true_base_from_gripper[i])
              .RotationVector();
      EXPECT_LT(std::hypot(r.x(), r.y()), 1e-12) << i;
      const double signed_angle = r.z();
      min_angle = std::min(min_angle, signed_angle);
      max_angle = std::max(max_angle, signed_angle);
      max_offset = std::max(max_offset,
                            (m.true_base_from_gripper[i].translation -
                             m.true_base_from_gripper[0].translation)
                                .norm());
    }
    // The angle varies, and so do the positions.
    EXPECT_GT(max_angle - min_angle, 30.0 * kDeg);
    EXPECT_GT(max_offset, 0.05);
  }
}

TEST(SynthesizeRobotMotions, PureTranslationKeepsOneOrientation) {
  for (const HandEyeSetup setup : kSetups) {
    SCOPED_TRACE(SetupName(setup));
    RobotMotionOptions options =
        NoiseFree(setup, RobotMotionKind::kPureTranslation);
    const RobotMotions m = Synthesize(options);
    double max_offset = 0.0;
    for (int i = 1; i < m.measured.size(); ++i) {
      EXPECT_EQ(m.true_base_from_gripper[i].rotation.coeffs(),
                m.true_base_from_gripper[0].rotation.coeffs());
      EXPECT_LT(RotationAngleBetween(m.true_camera_from_target[i].rotation,
                                     m.true_camera_from_target[0].rotation),
                1e-12);
      max_offset = std::max(max_offset,
                            (m.true_base_from_gripper[i].translation -
                             m.true_base_from_gripper[0].translation)
                                .norm());
    }
    EXPECT_GT(max_offset, 0.05);
  }
}

// Sample mean and standard deviation.
std::pair<double, double> MeanStd(const std::vector<double>& v) {
  double mean = 0.0;
  for (const double x : v) mean += x;
  mean /= v.size();
  double ss = 0.0;
  for (const double x : v) ss += (x - mean) * (x - mean);
  return {mean, std::sqrt(ss / (v.size() - 1))};
}

TEST(SynthesizeRobotMotions, NoiseMatchesTheSigmas) {
  RobotMotionOptions options;
  options.num_stations = 400;
  options.camera_rotation_sigma_deg = 0.2;
  options.camera_translation_sigma_m = 0.002;
  options.robot_rotation_sigma_deg = 0.05;
  options.robot_translation_sigma_m = 0.0005;
  const RobotMotions m = Synthesize(options);
  // 3 components per station: 1200 samples. The sample std of n normal
  // deviates has a relative std of 1/sqrt(2 (n - 1)); the mean a std of
  // sigma/sqrt(n). Both allowed 5 of their sigmas.
  const int n = 3 * options.num_stations;
  const double std_tol = 5.0 / std::sqrt(2.0 * (n - 1));
  const double mean_tol = 5.0 / std::sqrt(static_cast<double>(n));
  std::vector<double> cam_r, cam_t, rob_r, rob_t;
  for (int i = 0; i < options.num_stations; ++i) {
    // Camera noise on the right of camera_from_target, robot noise on the
    // right of base_from_gripper.
    const Rigid3 camera_noise = m.true_camera_from_target[i].Inverse() *
                                m.measured.camera_from_target[i];
    const Rigid3 robot_noise =
        m.true_base_from_gripper[i].Inverse() * m.measured.base_from_gripper[i];
    for (int j = 0; j < 3; ++j) {
      cam_r.push_back(camera_noise.RotationVector()[j] / kDeg);
      cam_t.push_back(camera_noise.translation[j]);
      rob_r.push_back(robot_noise.RotationVector()[j] / kDeg);
      rob_t.push_back(robot_noise.translation[j]);
    }
  }
  for (const auto& [samples, sigma, name] :
       {std::make_tuple(&cam_r, 0.2, "camera rotation"),
        std::make_tuple(&cam_t, 0.002, "camera translation"),
        std::make_tuple(&rob_r, 0.05, "robot rotation"),
        std::make_tuple(&rob_t, 0.0005, "robot translation")}) {
    const auto [mean, std] = MeanStd(*samples);
    EXPECT_NEAR(std, sigma, std_tol * sigma) << name;
    EXPECT_NEAR(mean, 0.0, mean_tol * sigma) << name;
  }
}

TEST(SynthesizeRobotMotions, CorruptedStationsHaveGrossErrors) {
  RobotMotionOptions options =
      NoiseFree(HandEyeSetup::kEyeInHand, RobotMotionKind::kGeneral);
  options.num_stations = 40;
  options.corrupted_fraction = 0.26;  // round(10.4) = 10
  const RobotMotions m = Synthesize(options);
  ASSERT_EQ(m.corrupted.size(), 40u);
  EXPECT_EQ(std::count(m.corrupted.begin(), m.corrupted.end(), true), 10);
  for (int i = 0; i < 40; ++i) {
    const Rigid3 error = m.measured.camera_from_target[i] *
                         m.true_camera_from_target[i].Inverse();
    const double angle = error.RotationVector().norm();
    const double length = error.translation.norm();
    if (m.corrupted[i]) {
      EXPECT_GE(angle, 5.0 * kDeg - 1e-12) << i;
      EXPECT_LE(angle, 20.0 * kDeg + 1e-12) << i;
      EXPECT_GE(length, 0.030 - 1e-12) << i;
      EXPECT_LE(length, 0.100 + 1e-12) << i;
    } else {
      EXPECT_LT(angle, 1e-12) << i;
      EXPECT_LT(length, 1e-12) << i;
    }
    // The robot is never corrupted.
    EXPECT_LT(MaxAbsDiff(m.measured.base_from_gripper[i],
                         m.true_base_from_gripper[i]),
              1e-15);
  }
  options.corrupted_fraction = 1.0;
  const RobotMotions all = Synthesize(options);
  EXPECT_EQ(std::count(all.corrupted.begin(), all.corrupted.end(), true), 40);
}

TEST(SynthesizeRobotMotions, WithACameraEveryCornerIsInTheImage) {
  const CameraSpec camera = Radtan5Camera();
  for (const HandEyeSetup setup : kSetups) {
    for (const RobotMotionKind kind : kKinds) {
      SCOPED_TRACE(SetupName(setup) + " kind " +
                   std::to_string(static_cast<int>(kind)));
      RobotMotionOptions options = NoiseFree(setup, kind);
      options.camera = camera;
      options.num_stations = 30;
      options.border_margin_px = 25.0;
      const RobotMotions m = Synthesize(options);
      const PlanarBoard& board = options.board;
      for (int i = 0; i < m.measured.size(); ++i) {
        std::vector<Eigen::Vector2d> pixels;
        ASSERT_TRUE(ProjectBoardCorners(camera.type,
                                        camera.params,
                                        board,
                                        m.true_camera_from_target[i],
                                        &pixels));
        ASSERT_EQ(pixels.size(), 54u);
        for (const Eigen::Vector2d& p : pixels) {
          EXPECT_GE(p.x(), 25.0);
          EXPECT_LE(p.x(), 639.0 - 25.0);
          EXPECT_GE(p.y(), 25.0);
          EXPECT_LE(p.y(), 479.0 - 25.0);
        }
        EXPECT_LT(
            MaxAbsDiff(m.true_base_from_gripper[i] * m.x,
                       m.y * StationCOf(setup, m.true_camera_from_target[i])),
            kRelationTol);
      }
    }
  }
}

TEST(SynthesizeRobotMotions, FailsWithAMessageWhenTheBoardCannotBeInView) {
  RobotMotionOptions options;
  options.camera = Radtan5Camera();
  options.board.square_m = 0.2;  // a 1.6 m board at 0.4-0.8 m
  std::string error;
  EXPECT_FALSE(SynthesizeRobotMotions(options, &Random(), &error).has_value());
  EXPECT_THAT(error, HasSubstr("cannot place station 1"));
  EXPECT_THAT(error, HasSubstr("inside the image"));
}

TEST(SynthesizeRobotMotions, LabelsAndLinesAreThoseOfAWrittenFile) {
  RobotMotionOptions options;
  options.num_stations = 3;
  const RobotMotions m = Synthesize(options);
  EXPECT_EQ(m.measured.labels,
            (std::vector<std::string>{"station 1", "station 2", "station 3"}));
  // FormatStationPoses without a header comment: the column header on line
  // 1, station k on line k + 1.
  EXPECT_EQ(m.measured.line_numbers, (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(m.measured.path, "");
}

TEST(SynthesizeRobotMotions, SameSeedSameStations) {
  RobotMotionOptions options;
  options.num_stations = 15;
  options.corrupted_fraction = 0.2;
  options.robot_rotation_sigma_deg = 0.05;
  options.robot_translation_sigma_m = 0.0005;
  options.camera = Radtan5Camera();
  std::string error;
  std::mt19937_64 rng_a(7), rng_b(7), rng_c(8);
  const std::optional<RobotMotions> a =
      SynthesizeRobotMotions(options, &rng_a, &error);
  const std::optional<RobotMotions> b =
      SynthesizeRobotMotions(options, &rng_b, &error);
  const std::optional<RobotMotions> c =
      SynthesizeRobotMotions(options, &rng_c, &error);
  ASSERT_TRUE(a && b && c) << error;
  EXPECT_EQ(a->corrupted, b->corrupted);
  bool any_difference = false;
  for (int i = 0; i < 15; ++i) {
    EXPECT_EQ(a->measured.base_from_gripper[i].ToMatrix4(),
              b->measured.base_from_gripper[i].ToMatrix4());
    EXPECT_EQ(a->measured.camera_from_target[i].ToMatrix4(),
              b->measured.camera_from_target[i].ToMatrix4());
    any_difference |= MaxAbsDiff(a->measured.camera_from_target[i],
                                 c->measured.camera_from_target[i]) > 1e-3;
  }
  EXPECT_TRUE(any_difference);
}

TEST(RobotMotionOptions, CheckNamesTheBadField) {
  const std::vector<
      std::pair<std::function<void(RobotMotionOptions*)>, std::string>>
      cases = {
          {[](RobotMotionOptions* o) { o->num_stations = 0; }, "num_stations"},
          {[](RobotMotionOptions* o) { o->min_distance_m = 0.0; },
           "min_distance_m"},
          {[](RobotMotionOptions* o) { o->max_distance_m = 0.3; },
           "max_distance_m"},
          {[](RobotMotionOptions* o) { o->max_tilt_deg = 90.0; },
           "max_tilt_deg"},
          {[](RobotMotionOptions* o) { o->camera_rotation_sigma_deg = -1.0; },
           "camera_rotation_sigma_deg"},
          {[](RobotMotionOptions* o) {
             o->camera_translation_sigma_m = std::nan("");
           },
           "camera_translation_sigma_m"},
          {[](RobotMotionOptions* o) { o->robot_rotation_sigma_deg = 20.0; },
           "robot_rotation_sigma_deg"},
          {[](RobotMotionOptions* o) { o->robot_translation_sigma_m = -1e-3; },
           "robot_translation_sigma_m"},
          {[](RobotMotionOptions* o) { o->corrupted_fraction = 1.5; },
           "corrupted_fraction"},
          {[](RobotMotionOptions* o) { o->board.cols = 1; }, "board.cols"},
          {[](RobotMotionOptions* o) { o->board.square_m = 0.0; },
           "board.square_m"},
          {[](RobotMotionOptions* o) { o->border_margin_px = -1.0; },
           "border_margin_px"},
          {[](RobotMotionOptions* o) {
             o->x = Rigid3();
             o->x->translation.x() = std::nan("");
           },
           "x must be finite"},
          {[](RobotMotionOptions* o) {
             o->camera = Radtan5Camera();
             o->camera->params.pop_back();
           },
           "camera: radtan5 needs 9 params"},
          {[](RobotMotionOptions* o) {
             o->camera = Radtan5Camera();
             o->camera->image_size.x() = 0;
           },
           "camera: image_size"},
      };
  EXPECT_TRUE(RobotMotionOptions().Check(nullptr));
  for (const auto& [mutate, field] : cases) {
    RobotMotionOptions options;
    mutate(&options);
    std::string error;
    EXPECT_FALSE(options.Check(&error)) << field;
    EXPECT_THAT(error, HasSubstr(field));
    // SynthesizeRobotMotions refuses the same options with the same message.
    std::string synth_error;
    EXPECT_FALSE(
        SynthesizeRobotMotions(options, &Random(), &synth_error).has_value());
    EXPECT_EQ(synth_error, error);
  }
}

}  // namespace
}  // namespace calib
