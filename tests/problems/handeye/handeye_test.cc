#include "problems/handeye/handeye.h"

#include "core/geometry/rigid3.h"
#include "core/io/station_poses_io.h"
#include "core/synthetic/robot_motions.h"
#include "problems/handeye/opencv_handeye.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace calib::handeye {
namespace {

using calib::testing::Random;

constexpr double kDeg = M_PI / 180.0;
// Noise-free data: closed forms and the refinement exact up to round-off.
constexpr double kExactTol = 1e-9;
// Camera noise of the noisy cases, per axis.
constexpr double kNoiseDeg = 0.1;
constexpr double kNoiseM = 0.001;

const HandEyeSetup kSetups[] = {HandEyeSetup::kEyeInHand,
                                HandEyeSetup::kEyeToHand};

std::string SetupName(HandEyeSetup setup) { return HandEyeSetupName(setup); }

RobotMotions Synthesize(HandEyeSetup setup,
                        int num_stations,
                        double noise_deg,
                        double noise_m,
                        RobotMotionKind kind = RobotMotionKind::kGeneral) {
  RobotMotionOptions o;
  o.setup = setup;
  o.kind = kind;
  o.num_stations = num_stations;
  o.camera_rotation_sigma_deg = noise_deg;
  o.camera_translation_sigma_m = noise_m;
  std::string error;
  const auto motions = SynthesizeRobotMotions(o, &Random(), &error);
  EXPECT_TRUE(motions.has_value()) << error;
  return motions ? *motions : RobotMotions();
}

double AngleRad(const Rigid3& a, const Rigid3& b) {
  return RotationAngleBetween(a.rotation, b.rotation);
}
double DistanceM(const Rigid3& a, const Rigid3& b) {
  return (a.translation - b.translation).norm();
}

void ExpectPoseNear(const Rigid3& estimate,
                    const Rigid3& truth,
                    double tol,
                    const std::string& what) {
  EXPECT_LT(AngleRad(estimate, truth), tol) << what << " rotation";
  EXPECT_LT(DistanceM(estimate, truth), tol) << what << " translation";
}

// The gross error of a corrupted station, as SynthesizeRobotMotions draws it:
// 5-20 deg about a random axis and 30-100 mm in a random direction, applied on
// the left of camera_from_target.
Rigid3 GrossError() {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d axis =
      Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random()))
          .normalized();
  const Eigen::Vector3d dir =
      Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random()))
          .normalized();
  const double angle = (5.0 + 15.0 * uniform(Random())) * kDeg;
  const double length = 0.030 + 0.070 * uniform(Random());
  return Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)),
                length * dir);
}

// Stations whose gripper rotations are within max_angle_deg of a common
// orientation (so every pair rotates by less than 2 max_angle_deg), exact
// camera poses from X and Y.
struct Stations {
  Rigid3 x, y;
  std::vector<Rigid3> a, b;
};
Stations ModerateStations(HandEyeSetup setup, int n, double max_angle_deg) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Stations s;
  s.x = Rigid3(QuaternionFromRotationVector(Eigen::Vector3d(0.3, -0.5, 0.9)),
               Eigen::Vector3d(0.04, 0.07, 0.11));
  s.y = Rigid3(QuaternionFromRotationVector(Eigen::Vector3d(2.0, 0.4, -0.3)),
               Eigen::Vector3d(0.7, -0.2, 0.1));
  const Eigen::Quaterniond common =
      QuaternionFromRotationVector(Eigen::Vector3d(0.2, 1.1, -0.4));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random()))
            .normalized();
    const double angle = max_angle_deg * kDeg * std::abs(uniform(Random()));
    const Rigid3 a(common * Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)),
                   Eigen::Vector3d(0.5 + 0.2 * uniform(Random()),
                                   0.2 * uniform(Random()),
                                   0.4 + 0.2 * uniform(Random())));
    const Rigid3 c = s.y.Inverse() * a * s.x;  // A X = Y C
    s.a.push_back(a);
    s.b.push_back(setup == HandEyeSetup::kEyeInHand ? c.Inverse() : c);
  }
  return s;
}

const Estimate* FindByName(const std::vector<Estimate>& list,
                           const std::string& name) {
  for (const Estimate& e : list)
    if (e.name == name) return &e;
  return nullptr;
}

// ---------------------------------------------------------------------------
// 1. Noise-free data.

TEST(CalibrateNoiseFree, EverySeedAndTheRefinedResultRecoverXAndY) {
  for (const HandEyeSetup setup : kSetups) {
    const RobotMotions m = Synthesize(setup, 15, 0.0, 0.0);
    // Tsai's Rodrigues parametrisation degrades near a half turn (core/solvers/
    // hand_eye.h): the default rigs turn X by ~30 deg.
    ASSERT_LT(m.x.rotation.angularDistance(Eigen::Quaterniond::Identity()),
              150.0 * kDeg);
    for (const Mode mode : {Mode::kAxxb, Mode::kAxyb}) {
      Options options;
      options.setup = setup;
      options.mode = mode;
      const Result r = Calibrate(
          m.measured.base_from_gripper, m.measured.camera_from_target, options);
      const std::string what =
          SetupName(setup) + (mode == Mode::kAxxb ? " axxb" : " axyb");
      ASSERT_TRUE(r.ok) << what << ": " << r.message;
      const std::vector<std::string> names = SeedNames(mode);
      ASSERT_EQ(r.seeds.size(), names.size());
      for (size_t k = 0; k < names.size(); ++k) {
        EXPECT_EQ(r.seeds[k].name, names[k]);
        ASSERT_TRUE(r.seeds[k].ok)
            << what << " " << names[k] << ": " << r.seeds[k].message;
        ExpectPoseNear(
            r.seeds[k].x, m.x, kExactTol, what + " " + names[k] + " X");
        ExpectPoseNear(
            r.seeds[k].y, m.y, kExactTol, what + " " + names[k] + " Y");
      }
      ExpectPoseNear(r.refined.x, m.x, kExactTol, what + " refined X");
      ExpectPoseNear(r.refined.y, m.y, kExactTol, what + " refined Y");
      EXPECT_LT(r.refined.rms_rotation_deg, 1e-7) << what;
      EXPECT_LT(r.refined.rms_translation_mm, 1e-6) << what;
      EXPECT_FALSE(r.direction.suspicious)
          << what << ": " << r.direction.advice;
      EXPECT_TRUE(r.diversity.ok) << what << ": " << r.diversity.warning;
    }
  }
}

// OpenCV's methods of the same name solve the same equations; on noise-free
// data with pairs rotating < 110 deg (OpenCV 4.6's Tsai and Daniilidis break
// beyond, tests/core/solvers/hand_eye_test.cc) they agree with ours.
TEST(CalibrateNoiseFree, SeedsEqualOpenCvMethodsOfTheSameName) {
  for (const HandEyeSetup setup : kSetups) {
    const Stations s = ModerateStations(setup, 12, 50.0);
    Options options;
    options.setup = setup;
    const Result r = Calibrate(s.a, s.b, options);
    ASSERT_TRUE(r.ok) << r.message;
    const std::vector<Estimate> cv = OpenCvHandEye(setup, s.a, s.b);
    for (const std::string name : {"park", "tsai", "daniilidis"}) {
      const Estimate* ours = FindByName(r.seeds, name);
      const Estimate* theirs = FindByName(cv, "opencv_" + name);
      ASSERT_NE(ours, nullptr) << name;
      ASSERT_NE(theirs, nullptr) << name;
      ASSERT_TRUE(ours->ok) << ours->message;
      ASSERT_TRUE(theirs->ok) << theirs->message;
      const std::string what = SetupName(setup) + " " + name;
      ExpectPoseNear(ours->x, theirs->x, kExactTol, what + " X vs OpenCV");
      ExpectPoseNear(ours->y, theirs->y, kExactTol, what + " Y vs OpenCV");
      ExpectPoseNear(ours->x, s.x, kExactTol, what + " X vs truth");
    }
  }
}

// ---------------------------------------------------------------------------
// 2. Noisy data: the refinement (maximum likelihood for camera noise) is no
// worse than the best OpenCV closed form, in RMS over several data sets.

// OpenCV's Park on eye_in_hand data, for M = 200 where OpenCvHandEye's five
// methods over all 19900 pairs cost ~1.5 s per call.
Rigid3 OpenCvParkEyeInHand(const std::vector<Rigid3>& a,
                           const std::vector<Rigid3>& b) {
  std::vector<cv::Mat> rg, tg, rc, tc;
  for (size_t i = 0; i < a.size(); ++i) {
    cv::Mat r1, t1, r2, t2;
    const Eigen::Matrix3d ra = a[i].rotation.toRotationMatrix();
    const Eigen::Vector3d ta = a[i].translation;
    const Eigen::Matrix3d rb = b[i].rotation.toRotationMatrix();
    const Eigen::Vector3d tb = b[i].translation;
    cv::eigen2cv(ra, r1);
    cv::eigen2cv(ta, t1);
    cv::eigen2cv(rb, r2);
    cv::eigen2cv(tb, t2);
    rg.push_back(r1);
    tg.push_back(t1);
    rc.push_back(r2);
    tc.push_back(t2);
  }
  cv::Mat r, t;
  cv::calibrateHandEye(rg, tg, rc, tc, r, t, cv::CALIB_HAND_EYE_PARK);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  cv::cv2eigen(r, rotation);
  cv::cv2eigen(t, translation);
  return Rigid3(Eigen::Quaterniond(NearestRotation(rotation)), translation);
}

// RMS errors of X (deg, mm) over the data sets, ours and OpenCV's best method
// (eye_in_hand, 0.1 deg / 1 mm): the numbers are printed.
//
// A strict "<=" is a coin flip in rotation: the refinement (maximum likelihood
// for this noise) and the rotation-only closed forms are nearly equally
// efficient for R_X, and the best of five OpenCV methods is a minimum over
// five noisy sample RMS values. Measured refined / best-OpenCV ratios over
// three runs (different draws): rotation 0.74-1.04, translation 0.92-1.03.
// kTieMargin allows that sampling tie; the residual of commit 3326031's
// predecessor (rotation noise leaking into the translation residual) gave
// translation ratios of 1.26-1.54 and would still fail.
constexpr double kTieMargin = 1.1;
void CompareWithOpenCv() {
  struct Case {
    int m;
    int sets;
    bool park_only;
  };
  const Case cases[] = {
      {10, 40, false}, {20, 40, false}, {50, 20, false}, {200, 6, true}};
  for (const Case& c : cases) {
    double ours_r = 0, ours_t = 0;
    std::map<std::string, std::pair<double, double>> cv_sum;
    for (int set = 0; set < c.sets; ++set) {
      const RobotMotions m =
          Synthesize(HandEyeSetup::kEyeInHand, c.m, kNoiseDeg, kNoiseM);
      const auto& a = m.measured.base_from_gripper;
      const auto& b = m.measured.camera_from_target;
      const Result r = Calibrate(a, b, Options());
      ASSERT_TRUE(r.ok) << r.message;
      ours_r += std::pow(AngleRad(r.refined.x, m.x), 2);
      ours_t += std::pow(DistanceM(r.refined.x, m.x), 2);
      if (c.park_only) {
        const Rigid3 x = OpenCvParkEyeInHand(a, b);
        cv_sum["opencv_park"].first += std::pow(AngleRad(x, m.x), 2);
        cv_sum["opencv_park"].second += std::pow(DistanceM(x, m.x), 2);
      } else {
        for (const Estimate& e :
             OpenCvHandEye(HandEyeSetup::kEyeInHand, a, b)) {
          ASSERT_TRUE(e.ok) << e.name << ": " << e.message;
          cv_sum[e.name].first += std::pow(AngleRad(e.x, m.x), 2);
          cv_sum[e.name].second += std::pow(DistanceM(e.x, m.x), 2);
        }
      }
    }
    const double rms_r = std::sqrt(ours_r / c.sets) / kDeg;
    const double rms_t = std::sqrt(ours_t / c.sets) * 1e3;
    double best_r = 1e300, best_t = 1e300;
    std::string best_r_name, best_t_name;
    for (const auto& [name, sums] : cv_sum) {
      const double er = std::sqrt(sums.first / c.sets) / kDeg;
      const double et = std::sqrt(sums.second / c.sets) * 1e3;
      if (er < best_r) best_r = er, best_r_name = name;
      if (et < best_t) best_t = et, best_t_name = name;
    }
    std::printf(
        "M = %d (%d sets): refined X %.4g deg %.4g mm; best OpenCV "
        "%.4g deg (%s) %.4g mm (%s)\n",
        c.m,
        c.sets,
        rms_r,
        rms_t,
        best_r,
        best_r_name.c_str(),
        best_t,
        best_t_name.c_str());
    EXPECT_LE(rms_r, kTieMargin * best_r) << "M = " << c.m;
    EXPECT_LE(rms_t, kTieMargin * best_t) << "M = " << c.m;
  }
}

// Measured with kDefaultSeed (RMS error of X, refined vs best OpenCV method):
//   M = 10 (40 sets):  0.112 deg 1.23 mm vs 0.130 deg (andreff) 1.34 mm (horaud)
//   M = 20 (40 sets):  0.0623 deg 0.675 mm vs 0.0734 deg (andreff) 0.725 mm
//   M = 50 (20 sets):  0.0356 deg 0.408 mm vs 0.0381 deg (andreff) 0.410 mm
//   M = 200 (6 sets, OpenCV Park only): 0.0165 deg 0.163 mm vs 0.0224 deg
//     0.158 mm
TEST(CalibrateNoisy, RefinedNoWorseThanBestOpenCvMethod) {
  CompareWithOpenCv();
}

// ---------------------------------------------------------------------------
// 3. Corrupted stations.

// 10 % of 40 stations corrupted (the generator's gross errors, drawn here on
// top of the clean data set so that the other stations keep the same noise).
TEST(CalibrateCorrupted, FlagsTheCorruptedStationsAndKeepsTheCleanAccuracy) {
  constexpr int kStations = 40;
  constexpr int kSets = 8;
  for (const HandEyeSetup setup : kSetups) {
    double clean_r = 0, clean_t = 0, dirty_r = 0, dirty_t = 0;
    int clean_flagged = 0;
    for (int set = 0; set < kSets; ++set) {
      const RobotMotions m = Synthesize(setup, kStations, kNoiseDeg, kNoiseM);
      Options options;
      options.setup = setup;
      const auto& a = m.measured.base_from_gripper;
      const Result clean = Calibrate(a, m.measured.camera_from_target, options);
      ASSERT_TRUE(clean.ok) << clean.message;
      std::vector<Rigid3> b = m.measured.camera_from_target;
      std::vector<bool> corrupted(kStations, false);
      for (int i = set % 10; i < kStations; i += 10) {
        corrupted[i] = true;
        b[i] = GrossError() * b[i];
      }
      const Result dirty = Calibrate(a, b, options);
      ASSERT_TRUE(dirty.ok) << dirty.message;
      for (int i = 0; i < kStations; ++i) {
        if (corrupted[i]) {
          EXPECT_TRUE(dirty.is_outlier[i])
              << SetupName(setup) << " set " << set << " station " << i
              << " whitened norm " << dirty.whitened_norms[i];
        } else {
          clean_flagged += dirty.is_outlier[i];
        }
      }
      clean_r += std::pow(AngleRad(clean.refined.x, m.x), 2) +
                 std::pow(AngleRad(clean.refined.y, m.y), 2);
      clean_t += std::pow(DistanceM(clean.refined.x, m.x), 2) +
                 std::pow(DistanceM(clean.refined.y, m.y), 2);
      dirty_r += std::pow(AngleRad(dirty.refined.x, m.x), 2) +
                 std::pow(AngleRad(dirty.refined.y, m.y), 2);
      dirty_t += std::pow(DistanceM(dirty.refined.x, m.x), 2) +
                 std::pow(DistanceM(dirty.refined.y, m.y), 2);
    }
    std::printf(
        "%s corrupted/clean RMS error ratio: rotation %.3f translation "
        "%.3f; clean stations flagged %d of %d\n",
        SetupName(setup).c_str(),
        std::sqrt(dirty_r / clean_r),
        std::sqrt(dirty_t / clean_t),
        clean_flagged,
        kSets * 36);
    // Removing 4 of 40 stations costs sqrt(40/36) = 1.05 in accuracy.
    EXPECT_LT(std::sqrt(dirty_r / clean_r), 1.5) << SetupName(setup);
    EXPECT_LT(std::sqrt(dirty_t / clean_t), 1.5) << SetupName(setup);
    // P(chi_6 > 5) = 3e-4 per clean station at the true sigmas; a few more
    // with estimated ones.
    EXPECT_LE(clean_flagged, 3) << SetupName(setup);
  }
}

// ---------------------------------------------------------------------------
// 4. Station order.

TEST(CalibrateShuffled, SameAnswerAndPermutedFlags) {
  for (const HandEyeSetup setup : kSetups) {
    RobotMotionOptions o;
    o.setup = setup;
    o.num_stations = 30;
    o.corrupted_fraction = 0.1;
    std::string error;
    const auto m = SynthesizeRobotMotions(o, &Random(), &error);
    ASSERT_TRUE(m) << error;
    Options options;
    options.setup = setup;
    const auto& a = m->measured.base_from_gripper;
    const auto& b = m->measured.camera_from_target;
    const Result r = Calibrate(a, b, options);
    ASSERT_TRUE(r.ok) << r.message;
    for (int i = 0; i < 30; ++i) {
      if (m->corrupted[i]) {
        EXPECT_TRUE(r.is_outlier[i]) << i;
      }
    }
    std::vector<int> perm(30);
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), Random());
    std::vector<Rigid3> pa, pb;
    for (int k : perm) {
      pa.push_back(a[k]);
      pb.push_back(b[k]);
    }
    const Result s = Calibrate(pa, pb, options);
    ASSERT_TRUE(s.ok) << s.message;
    ExpectPoseNear(s.refined.x, r.refined.x, kExactTol, "shuffled X");
    ExpectPoseNear(s.refined.y, r.refined.y, kExactTol, "shuffled Y");
    EXPECT_EQ(s.kept_seed, r.kept_seed);
    EXPECT_EQ(s.num_outliers, r.num_outliers);
    for (int k = 0; k < 30; ++k)
      EXPECT_EQ(s.is_outlier[k], r.is_outlier[perm[k]]) << k;
  }
}

// ---------------------------------------------------------------------------
// 5. Degenerate motions: every closed form returns nullopt (all pairs about
// one axis, or no rotating pair), so Calibrate fails and says why.

TEST(CalibrateDegenerate, SingleAxisFailsWithTheReason) {
  for (const HandEyeSetup setup : kSetups) {
    const RobotMotions m =
        Synthesize(setup, 15, kNoiseDeg, kNoiseM, RobotMotionKind::kSingleAxis);
    for (const Mode mode : {Mode::kAxxb, Mode::kAxyb}) {
      Options options;
      options.setup = setup;
      options.mode = mode;
      const Result r = Calibrate(
          m.measured.base_from_gripper, m.measured.camera_from_target, options);
      EXPECT_FALSE(r.ok);
      EXPECT_NE(r.message.find("no closed form could be computed"),
                std::string::npos)
          << r.message;
      EXPECT_NE(r.message.find("about one axis"), std::string::npos)
          << r.message;
      EXPECT_FALSE(r.diversity.ok);
      EXPECT_NE(r.diversity.warning.find("add stations rotated about the two "
                                         "other axes"),
                std::string::npos)
          << r.diversity.warning;
    }
  }
}

TEST(CalibrateDegenerate, PureTranslationFailsWithTheReason) {
  for (const HandEyeSetup setup : kSetups) {
    const RobotMotions m = Synthesize(
        setup, 15, kNoiseDeg, kNoiseM, RobotMotionKind::kPureTranslation);
    for (const Mode mode : {Mode::kAxxb, Mode::kAxyb}) {
      Options options;
      options.setup = setup;
      options.mode = mode;
      const Result r = Calibrate(
          m.measured.base_from_gripper, m.measured.camera_from_target, options);
      EXPECT_FALSE(r.ok);
      EXPECT_NE(r.message.find("no closed form could be computed"),
                std::string::npos)
          << r.message;
      EXPECT_NE(r.message.find("rotate the gripper between stations"),
                std::string::npos)
          << r.message;
      EXPECT_FALSE(r.diversity.ok);
      EXPECT_EQ(r.diversity.num_pairs, 0);
    }
  }
}

TEST(CalibrateDegenerate, TooFewStations) {
  const RobotMotions m = Synthesize(HandEyeSetup::kEyeInHand, 2, 0.0, 0.0);
  const Result r = Calibrate(
      m.measured.base_from_gripper, m.measured.camera_from_target, Options());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("need at least 3 stations, got 2"),
            std::string::npos)
      << r.message;
}

// ---------------------------------------------------------------------------
// 6. Inverted inputs.

std::vector<Rigid3> Inverted(const std::vector<Rigid3>& poses) {
  std::vector<Rigid3> out;
  for (const Rigid3& p : poses) out.push_back(p.Inverse());
  return out;
}

TEST(CalibrateDirection, InvertedInputsAreDetected) {
  for (const HandEyeSetup setup : kSetups) {
    const RobotMotions m = Synthesize(setup, 20, kNoiseDeg, kNoiseM);
    const auto& a = m.measured.base_from_gripper;
    const auto& b = m.measured.camera_from_target;
    Options options;
    options.setup = setup;
    const Result given = Calibrate(a, b, options);
    ASSERT_TRUE(given.ok) << given.message;
    EXPECT_FALSE(given.direction.suspicious) << given.direction.advice;
    EXPECT_TRUE(given.direction.advice.empty());

    const Result robot = Calibrate(Inverted(a), b, options);
    EXPECT_TRUE(robot.direction.suspicious) << SetupName(setup);
    EXPECT_TRUE(robot.direction.invert_robot);
    EXPECT_FALSE(robot.direction.invert_camera);
    EXPECT_NE(robot.direction.advice.find("--invert_robot"), std::string::npos)
        << robot.direction.advice;
    EXPECT_LT(robot.direction.best_rms_rotation_deg * 5.0,
              robot.direction.given_rms_rotation_deg);

    // One inverted input fits exactly as well as the other (handeye.cc): the
    // advice names both flags.
    const Result camera = Calibrate(a, Inverted(b), options);
    EXPECT_TRUE(camera.direction.suspicious) << SetupName(setup);
    EXPECT_NE(camera.direction.advice.find("--invert_robot"), std::string::npos)
        << camera.direction.advice;
    EXPECT_NE(camera.direction.advice.find("--invert_camera"),
              std::string::npos)
        << camera.direction.advice;

    // Both inverted fits exactly as well as the given poses, with the roles
    // of X and Y swapped: A X = Y C^-1 (eye_in_hand, C^-1 = camera_from_target)
    // gives A^-1 = X C Y^-1, i.e. A' X' = Y' C'^-1 with A' = A^-1, C' = C^-1,
    // X' = Y, Y' = X. No residual can tell; the result is X and Y swapped,
    // and it is caught by size: X (on the gripper) comes out longer than Y
    // and than 0.5 m (the default rigs: |t_Y| 0.6-1.1 m, |t_X| ~0.1 m).
    const Result both = Calibrate(Inverted(a), Inverted(b), options);
    ASSERT_TRUE(both.ok) << both.message;
    EXPECT_TRUE(both.direction.suspicious) << SetupName(setup);
    EXPECT_TRUE(both.direction.invert_robot);
    EXPECT_TRUE(both.direction.invert_camera);
    EXPECT_NE(both.direction.advice.find("--invert_robot --invert_camera"),
              std::string::npos)
        << both.direction.advice;
    // The M = 20 Monte-Carlo sigmas are <= 0.07 deg and 0.7 mm per component.
    EXPECT_LT(AngleRad(both.refined.x, m.y) / kDeg, 0.5) << SetupName(setup);
    EXPECT_LT(DistanceM(both.refined.x, m.y), 0.005) << SetupName(setup);
    EXPECT_LT(AngleRad(both.refined.y, m.x) / kDeg, 0.5) << SetupName(setup);
    EXPECT_LT(DistanceM(both.refined.y, m.x), 0.005) << SetupName(setup);
  }
}

// ---------------------------------------------------------------------------
// 7. Known sigmas: used as given, covariance (J^T J)^-1 of the whitened
// residuals without scaling by the residual variance, so doubling the sigmas
// quadruples it (a scaled covariance would not change).

TEST(CalibrateKnownSigmas, NotEstimatedAndCovarianceUnscaled) {
  for (const HandEyeSetup setup : kSetups) {
    const RobotMotions m = Synthesize(setup, 20, kNoiseDeg, kNoiseM);
    const auto& a = m.measured.base_from_gripper;
    const auto& b = m.measured.camera_from_target;
    Options options;
    options.setup = setup;
    // No station left out (P(chi_6 > 5) = 3e-4 each at the true sigmas, but
    // twice the sigmas must see the same stations for the same minimum).
    options.outlier_sigma = 1e6;
    options.sigma_rotation_deg = kNoiseDeg;
    options.sigma_translation_m = kNoiseM;
    const Result r1 = Calibrate(a, b, options);
    ASSERT_TRUE(r1.ok) << r1.message;
    EXPECT_FALSE(r1.sigma_estimated);
    EXPECT_DOUBLE_EQ(r1.sigma_rotation_deg, kNoiseDeg);
    EXPECT_DOUBLE_EQ(r1.sigma_translation_m, kNoiseM);
    ASSERT_EQ(r1.refined.covariance.rows(), 12)
        << r1.refined.covariance_message;
    EXPECT_EQ(r1.num_outliers, 0);

    options.sigma_rotation_deg = 2 * kNoiseDeg;
    options.sigma_translation_m = 2 * kNoiseM;
    const Result r2 = Calibrate(a, b, options);
    ASSERT_TRUE(r2.ok) << r2.message;
    ASSERT_EQ(r2.refined.covariance.rows(), 12);
    // The same least-squares minimum (only the overall weight changed).
    ExpectPoseNear(r2.refined.x, r1.refined.x, 1e-9, "2 sigma X");
    const double rel =
        (r2.refined.covariance - 4.0 * r1.refined.covariance).norm() /
        r1.refined.covariance.norm() / 4.0;
    EXPECT_LT(rel, 1e-6);

    // Estimated sigmas: the covariance scaled by the residual variance; with
    // the true sigmas given it agrees within the sampling error of the sigma
    // estimate from 120 residual components per kind (~7 %; 50 % allowed).
    Options estimated;
    estimated.setup = setup;
    const Result re = Calibrate(a, b, estimated);
    ASSERT_TRUE(re.ok);
    EXPECT_TRUE(re.sigma_estimated);
    ASSERT_EQ(re.refined.covariance.rows(), 12);
    for (int k = 0; k < 12; ++k) {
      const double ratio =
          std::sqrt(re.refined.covariance(k, k) / r1.refined.covariance(k, k));
      EXPECT_GT(ratio, 0.67) << k;
      EXPECT_LT(ratio, 1.5) << k;
    }
  }
}

// ---------------------------------------------------------------------------
// 8. Real data: handeye_calib_camodocal's example (42 stations, a fixed
// camera and an AR marker on the end effector).

#ifndef CALIB_SOURCE_DIR
#error \
    "CALIB_SOURCE_DIR must be defined (tests/problems/handeye/CMakeLists.txt)"
#endif

// CalibratedTransform.yml's ArmTipToMarkerTagTransform (ee_from_marker, our X).
Rigid3 PublishedX() {
  Eigen::Matrix4d m;
  m << -9.8070575963746975e-01, 1.8408167030060724e-01, 6.5803887979601350e-02,
      7.8462443596179002e-03, 4.9926199062053020e-02, -8.9600998786831365e-02,
      9.9472560822752454e-01, 8.3531588496032982e-02, 1.8900684554033920e-01,
      9.7881847125794519e-01, 7.8681717464412104e-02, -8.7184693633301849e-03,
      0., 0., 0., 1.;
  return Rigid3(Eigen::Quaterniond(NearestRotation(m.topLeftCorner<3, 3>())),
                m.topRightCorner<3, 1>());
}

TEST(CalibrateRealData, CamodocalExample) {
  const std::string path =
      std::string(CALIB_SOURCE_DIR) +
      "/../shared/data/handeye_camodocal_pairs/TransformPairsInput.yml";
  if (!std::ifstream(path).good()) GTEST_SKIP() << "no real data at " << path;
  StationPoses poses;
  ParseError error;
  ASSERT_TRUE(ReadStationPoses(path, &poses, &error));
  ASSERT_EQ(poses.size(), 42);
  const auto& a = poses.base_from_gripper;
  const auto& b = poses.camera_from_target;
  Options options;
  options.setup = HandEyeSetup::kEyeToHand;
  const Result r = Calibrate(a, b, options);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.is_outlier[36]) << "whitened norm " << r.whitened_norms[36];
  EXPECT_FALSE(r.direction.suspicious) << r.direction.advice;

  const Rigid3 published = PublishedX();
  const double angle_deg = AngleRad(r.refined.x, published) / kDeg;
  const double distance_mm = DistanceM(r.refined.x, published) * 1e3;
  // Camera-pose residuals of the inliers under our X, Y and under the
  // published X with its best Y.
  std::vector<Rigid3> ia, ib, ic;
  for (int i = 0; i < poses.size(); ++i) {
    if (r.is_outlier[i]) continue;
    ia.push_back(a[i]);
    ib.push_back(b[i]);
    ic.push_back(StationC(HandEyeSetup::kEyeToHand, b[i]));
  }
  Estimate ours;
  ours.x = r.refined.x;
  ours.y = r.refined.y;
  FillStationErrors(HandEyeSetup::kEyeToHand, ia, ib, &ours);
  Estimate theirs;
  theirs.x = published;
  theirs.y = SolveYGivenX(ia, ic, published);
  FillStationErrors(HandEyeSetup::kEyeToHand, ia, ib, &theirs);
  // The refinement minimises sum (r / sigma_r)^2 + (t / sigma_t)^2 over the
  // inliers (angles and norms of the same residuals): compare that cost.
  const double sr = r.sigma_rotation_deg, st = r.sigma_translation_m * 1e3;
  auto cost = [&](const Estimate& e) {
    double sum = 0;
    for (const StationError& s : e.errors)
      sum +=
          std::pow(s.rotation_deg / sr, 2) + std::pow(s.translation_mm / st, 2);
    return sum;
  };
  std::printf("real data: %d outliers (", r.num_outliers);
  for (int i = 0; i < poses.size(); ++i)
    if (r.is_outlier[i]) std::printf(" %d", i);
  std::printf(
      " ); sigmas %.4g deg %.4g mm; ours vs published X: %.4g deg, "
      "%.4g mm; inlier RMS ours %.4g deg %.4g mm, published %.4g deg "
      "%.4g mm; whitened cost ours %.6g published %.6g\n",
      r.sigma_rotation_deg,
      r.sigma_translation_m * 1e3,
      angle_deg,
      distance_mm,
      ours.rms_rotation_deg,
      ours.rms_translation_mm,
      theirs.rms_rotation_deg,
      theirs.rms_translation_mm,
      cost(ours),
      cost(theirs));
  EXPECT_LE(cost(ours), cost(theirs) * (1 + 1e-9));
  // Our X's predicted 1-sigma (covariance) bounds how far a different, also
  // reasonable estimate on the same data may be: the published one came from
  // a different cost (camodocal's, all stations incl. the outlier).
  ASSERT_EQ(r.refined.covariance.rows(), 12);
  const double sigma_rot_deg =
      std::sqrt(r.refined.covariance.block<3, 3>(0, 0).trace()) / kDeg;
  const double sigma_trans_mm =
      std::sqrt(r.refined.covariance.block<3, 3>(3, 3).trace()) * 1e3;
  std::printf("real data: our X sigma (3-D) %.4g deg %.4g mm\n",
              sigma_rot_deg,
              sigma_trans_mm);
  for (const Estimate& e : r.seeds) {
    std::printf("real data: seed %s vs published X: %.4g deg %.4g mm\n",
                e.name.c_str(),
                AngleRad(e.x, published) / kDeg,
                DistanceM(e.x, published) * 1e3);
  }
  // Measured: 8.2 deg / 26 mm (our X's predicted 3-D sigma: 0.41 deg / 7.3
  // mm). Park and Daniilidis on all 42 stations are 7.9 deg / 20 mm from the
  // published X as well, so it is not a least-squares fit of these poses
  // (inlier RMS 4.4 deg / 58 mm against our 1.8 deg / 23 mm, whitened cost
  // 1374 against 222). The bound (~1.5x the measured distance) only catches a
  // different solution branch: Tsai's seed, broken by X's ~174 deg rotation
  // (core/solvers/hand_eye.h), is 99 deg / 302 mm away.
  EXPECT_LT(angle_deg, 12.0);
  EXPECT_LT(distance_mm, 40.0);
  ASSERT_GE(r.kept_seed, 0);
  EXPECT_NE(r.seeds[r.kept_seed].name, "tsai");
}

}  // namespace
}  // namespace calib::handeye
