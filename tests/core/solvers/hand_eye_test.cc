#include "core/solvers/hand_eye.h"

#include "core/geometry/rigid3.h"
#include "tests/testing/random.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::Random;
using calib::testing::RandomRotation;

// Noise-free data of O(1) m: closed forms exact up to round-off.
constexpr double kNoiseFreeTol = 1e-9;
// Two implementations of the same least squares on the same pairs.
constexpr double kSameAlgorithmTol = 1e-9;
// Shuffled stations: the same sums in the same (canonical) order.
constexpr double kShuffleTol = 1e-12;
constexpr double kDeg = M_PI / 180.0;
// Noise on the measured camera_from_target poses, per axis.
constexpr double kNoiseRotRad = 0.1 * kDeg;
constexpr double kNoiseTransM = 0.001;
// 0.1 deg and 1 mm per axis on each of 30 camera poses (all 435 pairs). Over
// 2000 such data sets per setup (a scratch run) the worse of X and Y had an
// RMS error of 0.04-0.05 deg (max 0.17 deg, Daniilidis) and 1.2-1.7 mm (max
// 7.5 mm: Y's translation carries X's rotation error over ~1.7 m lever arms).
// The tolerances are about 5x those RMS values, 1.3x the largest of the 4000.
constexpr double kNoisyRotTol = 0.25 * kDeg;
constexpr double kNoisyTransTol = 0.010;

// OpenCV 4.6's Tsai and Daniilidis were off by up to 0.5 rad on noise-free
// eye_in_hand data whose pairs rotate up to 180 deg (stations 15-90 deg from a
// common pose), while Park was exact; presumably the quaternions of A_ij and
// B_ij get opposite signs for large angles (trace <= 0). Stations rotated by
// at most 55 deg from a common pose keep every pair below 110 deg, and then
// all three agree with ours to 1e-9.
constexpr double kOpenCvMaxAngleDeg = 55.0;

const AxxbMethod kMethods[] = {
    AxxbMethod::kParkMartin, AxxbMethod::kTsaiLenz, AxxbMethod::kDaniilidis};
const HandEyeSetup kSetups[] = {HandEyeSetup::kEyeInHand,
                                HandEyeSetup::kEyeToHand};

Eigen::Vector3d Gaussian3(double sigma) {
  std::normal_distribution<double> normal(0.0, sigma);
  return Eigen::Vector3d(normal(Random()), normal(Random()), normal(Random()));
}

Rigid3 RandomRigid3(double sigma_m) {
  return Rigid3(RandomRotation(), Gaussian3(sigma_m));
}

double RotErr(const Rigid3& a, const Rigid3& b) {
  return RotationAngleBetween(a.rotation, b.rotation);
}
double TransErr(const Rigid3& a, const Rigid3& b) {
  return (a.translation - b.translation).norm();
}
void ExpectNear(const Rigid3& expected,
                const Rigid3& actual,
                double rot_tol,
                double trans_tol,
                const std::string& what) {
  EXPECT_LE(RotErr(expected, actual), rot_tol) << what;
  EXPECT_LE(TransErr(expected, actual), trans_tol) << what;
}

struct Stations {
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  Rigid3 x, y;
  std::vector<Rigid3> a;                   // base_from_gripper
  std::vector<Rigid3> camera_from_target;  // measured
  std::vector<Rigid3> c;                   // StationC of the measurement
};

// A_i = A_0 exp(rotation of 15-max_angle_deg deg about a random axis),
// translations of ~0.5 m; C_i = Y^-1 A_i X, measured camera poses with the
// given noise.
Stations MakeStations(HandEyeSetup setup,
                      int m,
                      double rot_sigma,
                      double trans_sigma,
                      double max_angle_deg = 90.0) {
  Stations s;
  s.setup = setup;
  // Tsai-Lenz solves for tan(theta_X / 2) axis_X, which diverges at a half
  // turn: within ~0.1 deg of 180 deg its error grew to 1-10 deg on noisy data
  // (OpenCV's the same). X is kept below 150 deg.
  do {
    s.x = RandomRigid3(0.2);
  } while (s.x.RotationVector().norm() > 150.0 * kDeg);
  s.y = RandomRigid3(1.0);
  const Rigid3 a0 = RandomRigid3(0.5);
  std::uniform_real_distribution<double> angle(15.0 * kDeg,
                                               max_angle_deg * kDeg);
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector3d axis = Gaussian3(1.0).normalized();
    const Rigid3 a =
        a0 * Rigid3(QuaternionFromRotationVector(angle(Random()) * axis),
                    Gaussian3(0.5));
    const Rigid3 c = s.y.Inverse() * a * s.x;
    Rigid3 cft = setup == HandEyeSetup::kEyeInHand ? c.Inverse() : c;
    if (rot_sigma > 0.0 || trans_sigma > 0.0) {
      cft = Rigid3(
          QuaternionFromRotationVector(Gaussian3(rot_sigma)) * cft.rotation,
          cft.translation + Gaussian3(trans_sigma));
    }
    s.a.push_back(a);
    s.camera_from_target.push_back(cft);
    s.c.push_back(StationC(setup, cft));
  }
  return s;
}

// The stations sorted by A_i translation (the canonical order), so that
// OpenCV's pairs (i < j over its input) are ours.
void SortCanonically(Stations* s) {
  std::vector<int> order(s->a.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [s](int l, int r) {
    const Eigen::Vector3d& tl = s->a[l].translation;
    const Eigen::Vector3d& tr = s->a[r].translation;
    return std::lexicographical_compare(
        tl.data(), tl.data() + 3, tr.data(), tr.data() + 3);
  });
  Stations sorted = *s;
  for (size_t k = 0; k < order.size(); ++k) {
    sorted.a[k] = s->a[order[k]];
    sorted.camera_from_target[k] = s->camera_from_target[order[k]];
    sorted.c[k] = s->c[order[k]];
  }
  *s = sorted;
}

std::vector<MotionPair> AllPairs(const Stations& s,
                                 double min_rotation_deg,
                                 int* skipped = nullptr) {
  MotionPairOptions options;
  options.min_rotation_deg = min_rotation_deg;
  return SelectMotionPairs(s.a, s.c, options, skipped);
}

// The X of the relation for the setup's truth.
Rigid3 TrueX(const Stations& s) { return s.x; }

// Fresh matrices every call (a reused cv::Mat would share its buffer with the
// copies already pushed into a vector).
void ToCv(const Rigid3& t, cv::Mat* r, cv::Mat* v) {
  const Eigen::Matrix3d rm = t.rotation.toRotationMatrix();
  const Eigen::Vector3d tv = t.translation;
  cv::Mat r_new, v_new;
  cv::eigen2cv(rm, r_new);
  cv::eigen2cv(tv, v_new);
  *r = r_new;
  *v = v_new;
}
Rigid3 FromCv(const cv::Mat& r, const cv::Mat& t) {
  Eigen::Matrix3d rm;
  Eigen::Vector3d tv;
  cv::cv2eigen(r, rm);
  cv::cv2eigen(t, tv);
  return Rigid3(Eigen::Quaterniond(NearestRotation(rm)), tv);
}

int CvMethod(AxxbMethod method) {
  switch (method) {
    case AxxbMethod::kParkMartin:
      return cv::CALIB_HAND_EYE_PARK;
    case AxxbMethod::kTsaiLenz:
      return cv::CALIB_HAND_EYE_TSAI;
    case AxxbMethod::kDaniilidis:
      return cv::CALIB_HAND_EYE_DANIILIDIS;
  }
  return -1;
}

// cv::calibrateHandEye: eye_in_hand gripper_from_camera = X from
// (base_from_gripper, camera_from_target); eye_to_hand base_from_camera = Y
// from (gripper_from_base, camera_from_target).
Rigid3 OpenCvHandEye(const Stations& s, AxxbMethod method) {
  std::vector<cv::Mat> r_g, t_g, r_c, t_c;
  for (size_t k = 0; k < s.a.size(); ++k) {
    cv::Mat r, t;
    ToCv(s.setup == HandEyeSetup::kEyeInHand ? s.a[k] : s.a[k].Inverse(),
         &r,
         &t);
    r_g.push_back(r);
    t_g.push_back(t);
    ToCv(s.camera_from_target[k], &r, &t);
    r_c.push_back(r);
    t_c.push_back(t);
  }
  cv::Mat r, t;
  cv::calibrateHandEye(
      r_g,
      t_g,
      r_c,
      t_c,
      r,
      t,
      static_cast<cv::HandEyeCalibrationMethod>(CvMethod(method)));
  return FromCv(r, t);
}

// cv::calibrateRobotWorldHandEye solves camera_from_world * world_from_base =
// camera_from_gripper * gripper_from_base. For eye_in_hand the world is the
// target: inputs camera_from_target = C^-1 and gripper_from_base = A^-1 (the
// inverse of A X = Y C), outputs world_from_base = Y^-1, camera_from_gripper =
// X^-1. Returns (X, Y).
std::pair<Rigid3, Rigid3> OpenCvShah(const Stations& s) {
  std::vector<cv::Mat> r_w, t_w, r_b, t_b;
  for (size_t k = 0; k < s.a.size(); ++k) {
    cv::Mat r, t;
    ToCv(s.c[k].Inverse(), &r, &t);
    r_w.push_back(r);
    t_w.push_back(t);
    ToCv(s.a[k].Inverse(), &r, &t);
    r_b.push_back(r);
    t_b.push_back(t);
  }
  cv::Mat r_bw, t_bw, r_gc, t_gc;
  cv::calibrateRobotWorldHandEye(r_w,
                                 t_w,
                                 r_b,
                                 t_b,
                                 r_bw,
                                 t_bw,
                                 r_gc,
                                 t_gc,
                                 cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH);
  return {FromCv(r_gc, t_gc).Inverse(), FromCv(r_bw, t_bw).Inverse()};
}

TEST(HandEyeNames, RoundTrip) {
  for (const HandEyeSetup setup : kSetups)
    EXPECT_EQ(HandEyeSetupFromName(HandEyeSetupName(setup)), setup);
  EXPECT_FALSE(HandEyeSetupFromName("eye-in-hand").has_value());
  EXPECT_FALSE(HandEyeSetupFromName("").has_value());
  EXPECT_EQ(AxxbMethodName(AxxbMethod::kParkMartin), "park");
  EXPECT_EQ(AxxbMethodName(AxxbMethod::kTsaiLenz), "tsai");
  EXPECT_EQ(AxxbMethodName(AxxbMethod::kDaniilidis), "daniilidis");
}

TEST(StationC, InverseForEyeInHand) {
  const Rigid3 cft = RandomRigid3(1.0);
  ExpectNear(cft.Inverse(),
             StationC(HandEyeSetup::kEyeInHand, cft),
             1e-15,
             1e-15,
             "in hand");
  ExpectNear(cft, StationC(HandEyeSetup::kEyeToHand, cft), 0.0, 0.0, "to hand");
}

TEST(SolveAxxb, NoiseFreeRecoversXAndY) {
  for (const HandEyeSetup setup : kSetups) {
    for (int trial = 0; trial < 10; ++trial) {
      const Stations s = MakeStations(setup, 12, 0.0, 0.0);
      const std::vector<MotionPair> pairs = AllPairs(s, 5.0);
      for (const AxxbMethod method : kMethods) {
        std::string why;
        const std::optional<Rigid3> x = SolveAxxb(method, pairs, &why);
        ASSERT_TRUE(x.has_value()) << AxxbMethodName(method) << ": " << why;
        ExpectNear(TrueX(s),
                   *x,
                   kNoiseFreeTol,
                   kNoiseFreeTol,
                   AxxbMethodName(method) + " " + HandEyeSetupName(setup));
        ExpectNear(s.y,
                   SolveYGivenX(s.a, s.c, *x),
                   kNoiseFreeTol,
                   kNoiseFreeTol,
                   "Y given " + AxxbMethodName(method));
      }
      std::string why;
      const auto xy = SolveAxybShah(s.a, s.c, &why);
      ASSERT_TRUE(xy.has_value()) << why;
      ExpectNear(s.x, xy->first, kNoiseFreeTol, kNoiseFreeTol, "Shah X");
      ExpectNear(s.y, xy->second, kNoiseFreeTol, kNoiseFreeTol, "Shah Y");
    }
  }
}

TEST(SolveAxxb, NoiseFreeMatchesOpenCv) {
  for (const HandEyeSetup setup : kSetups) {
    Stations s = MakeStations(setup, 10, 0.0, 0.0, kOpenCvMaxAngleDeg);
    SortCanonically(&s);
    const std::vector<MotionPair> pairs = AllPairs(s, 0.0);
    for (const AxxbMethod method : kMethods) {
      const std::optional<Rigid3> x = SolveAxxb(method, pairs, nullptr);
      ASSERT_TRUE(x.has_value());
      const Rigid3 cv_result = OpenCvHandEye(s, method);
      const Rigid3 ours =
          setup == HandEyeSetup::kEyeInHand ? *x : SolveYGivenX(s.a, s.c, *x);
      ExpectNear(
          cv_result,
          ours,
          kSameAlgorithmTol,
          kSameAlgorithmTol,
          "OpenCV " + AxxbMethodName(method) + " " + HandEyeSetupName(setup));
    }
  }
  Stations s = MakeStations(HandEyeSetup::kEyeInHand, 10, 0.0, 0.0);
  const auto xy = SolveAxybShah(s.a, s.c, nullptr);
  ASSERT_TRUE(xy.has_value());
  const auto cv_xy = OpenCvShah(s);
  ExpectNear(cv_xy.first,
             xy->first,
             kSameAlgorithmTol,
             kSameAlgorithmTol,
             "OpenCV Shah X");
  ExpectNear(cv_xy.second,
             xy->second,
             kSameAlgorithmTol,
             kSameAlgorithmTol,
             "OpenCV Shah Y");
}

// On noisy data (eye_in_hand, where OpenCV's motion pairs are ours) the same
// least squares give the same answer. Shah's rotations minimise the same
// chordal cost in both; its translations are solved on the inverted relation
// by OpenCV (a different residual), so they agree only within the noise.
TEST(SolveAxxb, NoisyMatchesOpenCv) {
  for (int trial = 0; trial < 5; ++trial) {
    Stations s = MakeStations(HandEyeSetup::kEyeInHand,
                              15,
                              kNoiseRotRad,
                              kNoiseTransM,
                              kOpenCvMaxAngleDeg);
    SortCanonically(&s);
    const std::vector<MotionPair> pairs = AllPairs(s, 0.0);
    for (const AxxbMethod method : kMethods) {
      const std::optional<Rigid3> x = SolveAxxb(method, pairs, nullptr);
      ASSERT_TRUE(x.has_value());
      const Rigid3 cv_x = OpenCvHandEye(s, method);
      RecordProperty("opencv_" + AxxbMethodName(method) + "_rot_diff",
                     std::to_string(RotErr(cv_x, *x)));
      ExpectNear(cv_x,
                 *x,
                 kSameAlgorithmTol,
                 kSameAlgorithmTol,
                 "noisy OpenCV " + AxxbMethodName(method));
    }
    const auto xy = SolveAxybShah(s.a, s.c, nullptr);
    ASSERT_TRUE(xy.has_value());
    const auto cv_xy = OpenCvShah(s);
    EXPECT_LE(RotErr(cv_xy.first, xy->first), kSameAlgorithmTol);
    EXPECT_LE(RotErr(cv_xy.second, xy->second), kSameAlgorithmTol);
    EXPECT_LE(TransErr(cv_xy.first, xy->first), kNoisyTransTol);
    EXPECT_LE(TransErr(cv_xy.second, xy->second), kNoisyTransTol);
  }
}

TEST(SolveAxxb, NoisyWithinTolerance) {
  constexpr double kRotTol = kNoisyRotTol;
  constexpr double kTransTol = kNoisyTransTol;
  for (const HandEyeSetup setup : kSetups) {
    for (int trial = 0; trial < 10; ++trial) {
      const Stations s = MakeStations(setup, 30, kNoiseRotRad, kNoiseTransM);
      const std::vector<MotionPair> pairs = AllPairs(s, 5.0);
      for (const AxxbMethod method : kMethods) {
        const std::optional<Rigid3> x = SolveAxxb(method, pairs, nullptr);
        ASSERT_TRUE(x.has_value());
        ExpectNear(
            s.x,
            *x,
            kRotTol,
            kTransTol,
            "noisy " + AxxbMethodName(method) + " " + HandEyeSetupName(setup));
        ExpectNear(s.y,
                   SolveYGivenX(s.a, s.c, *x),
                   kRotTol,
                   kTransTol,
                   "noisy Y given " + AxxbMethodName(method));
      }
      const auto xy = SolveAxybShah(s.a, s.c, nullptr);
      ASSERT_TRUE(xy.has_value());
      ExpectNear(s.x, xy->first, kRotTol, kTransTol, "noisy Shah X");
      ExpectNear(s.y, xy->second, kRotTol, kTransTol, "noisy Shah Y");
    }
  }
}

TEST(SolveAxxb, ShuffledStationsGiveTheSameResult) {
  for (const int m : {20, 260}) {
    const Stations s =
        MakeStations(HandEyeSetup::kEyeInHand, m, kNoiseRotRad, kNoiseTransM);
    Stations shuffled = s;
    std::vector<int> perm(m);
    for (int k = 0; k < m; ++k) perm[k] = k;
    std::shuffle(perm.begin(), perm.end(), Random());
    for (int k = 0; k < m; ++k) {
      shuffled.a[k] = s.a[perm[k]];
      shuffled.c[k] = s.c[perm[k]];
    }
    const std::vector<MotionPair> p1 = AllPairs(s, 5.0);
    const std::vector<MotionPair> p2 = AllPairs(shuffled, 5.0);
    ASSERT_EQ(p1.size(), p2.size());
    for (size_t k = 0; k < p1.size(); ++k) {
      EXPECT_EQ(p1[k].i, perm[p2[k].i]);
      EXPECT_EQ(p1[k].j, perm[p2[k].j]);
    }
    for (const AxxbMethod method : kMethods) {
      const auto x1 = SolveAxxb(method, p1, nullptr);
      const auto x2 = SolveAxxb(method, p2, nullptr);
      ASSERT_TRUE(x1 && x2);
      ExpectNear(*x1,
                 *x2,
                 kShuffleTol,
                 kShuffleTol,
                 "shuffled " + AxxbMethodName(method));
      ExpectNear(SolveYGivenX(s.a, s.c, *x1),
                 SolveYGivenX(shuffled.a, shuffled.c, *x2),
                 kShuffleTol,
                 kShuffleTol,
                 "shuffled Y given X");
    }
    const auto xy1 = SolveAxybShah(s.a, s.c, nullptr);
    const auto xy2 = SolveAxybShah(shuffled.a, shuffled.c, nullptr);
    ASSERT_TRUE(xy1 && xy2);
    ExpectNear(xy1->first, xy2->first, kShuffleTol, kShuffleTol, "Shah X");
    ExpectNear(xy1->second, xy2->second, kShuffleTol, kShuffleTol, "Shah Y");
  }
}

TEST(SelectMotionPairs, SkipsAndCountsSmallRotations) {
  Stations s = MakeStations(HandEyeSetup::kEyeInHand, 8, 0.0, 0.0);
  // Station 8 is station 0 rotated by 2 deg more (and moved): pair (0, 8)
  // rotates 2 deg.
  const Rigid3 a8 =
      s.a[0] * Rigid3(QuaternionFromRotationVector(
                          2.0 * kDeg * Eigen::Vector3d(0.6, 0.0, 0.8)),
                      Eigen::Vector3d(0.1, 0.2, 0.0));
  s.a.push_back(a8);
  s.c.push_back(s.y.Inverse() * a8 * s.x);
  int expected_skipped = 0;
  for (int i = 0; i < 9; ++i)
    for (int j = i + 1; j < 9; ++j) {
      const double angle = (s.a[j].Inverse() * s.a[i]).RotationVector().norm();
      if (angle < 5.0 * kDeg) ++expected_skipped;
    }
  ASSERT_GE(expected_skipped, 1);
  int skipped = -1;
  const std::vector<MotionPair> pairs = AllPairs(s, 5.0, &skipped);
  EXPECT_EQ(skipped, expected_skipped);
  EXPECT_EQ(static_cast<int>(pairs.size()), 36 - expected_skipped);
  for (const MotionPair& p : pairs) {
    EXPECT_GE(p.a.RotationVector().norm(), 5.0 * kDeg);
    EXPECT_FALSE((p.i == 0 && p.j == 8) || (p.i == 8 && p.j == 0));
  }
  const auto x = SolveAxxb(AxxbMethod::kParkMartin, pairs, nullptr);
  ASSERT_TRUE(x.has_value());
  ExpectNear(s.x, *x, kNoiseFreeTol, kNoiseFreeTol, "after skipping");
}

TEST(SolveAxxb, OneAxisIsDegenerate) {
  Stations s;
  s.x = RandomRigid3(0.2);
  s.y = RandomRigid3(1.0);
  const Eigen::Vector3d axis = Gaussian3(1.0).normalized();
  for (int i = 0; i < 10; ++i) {
    const Rigid3 a(
        QuaternionFromRotationVector((10.0 + 17.0 * i) * kDeg * axis),
        Gaussian3(0.5));
    s.a.push_back(a);
    s.c.push_back(s.y.Inverse() * a * s.x);
  }
  const std::vector<MotionPair> pairs = AllPairs(s, 5.0);
  ASSERT_GE(pairs.size(), 2u);
  for (const AxxbMethod method : kMethods) {
    std::string why;
    EXPECT_FALSE(SolveAxxb(method, pairs, &why).has_value())
        << AxxbMethodName(method);
    EXPECT_NE(why.find("rotate about one axis"), std::string::npos) << why;
  }
  std::string why;
  EXPECT_FALSE(SolveAxybShah(s.a, s.c, &why).has_value());
  EXPECT_NE(why.find("about one axis"), std::string::npos) << why;
}

TEST(SolveAxxb, PureTranslationIsDegenerate) {
  Stations s;
  s.x = RandomRigid3(0.2);
  s.y = RandomRigid3(1.0);
  const Eigen::Quaterniond q = RandomRotation();
  for (int i = 0; i < 10; ++i) {
    const Rigid3 a(q, Gaussian3(0.5));
    s.a.push_back(a);
    s.c.push_back(s.y.Inverse() * a * s.x);
  }
  int skipped = 0;
  EXPECT_TRUE(AllPairs(s, 5.0, &skipped).empty());
  EXPECT_EQ(skipped, 45);
  std::string why;
  for (const AxxbMethod method : kMethods) {
    EXPECT_FALSE(SolveAxxb(method, AllPairs(s, 5.0), &why).has_value());
    EXPECT_NE(why.find("fewer than 2 motion pairs"), std::string::npos) << why;
    EXPECT_FALSE(SolveAxxb(method, AllPairs(s, 0.0), &why).has_value());
    EXPECT_NE(why.find("no motion pair rotates"), std::string::npos) << why;
  }
  EXPECT_FALSE(SolveAxybShah(s.a, s.c, &why).has_value());
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(SolveAxybShah({s.a[0], s.a[1]}, {s.c[0], s.c[1]}, &why));
  EXPECT_NE(why.find("fewer than 3 stations"), std::string::npos) << why;
}

TEST(SelectMotionPairs, ManyStationsLinearPairCount) {
  const int m = 300;
  const Stations s = MakeStations(HandEyeSetup::kEyeToHand, m, 0.0, 0.0);
  MotionPairOptions options;
  int skipped = 0;
  const std::vector<MotionPair> pairs =
      SelectMotionPairs(s.a, s.c, options, &skipped);
  EXPECT_EQ(static_cast<int>(pairs.size()) + skipped,
            m * options.pairs_per_station);
  EXPECT_LT(skipped, static_cast<int>(pairs.size()) / 10);
  // No pair twice, each (i, j) with i != j.
  std::vector<std::pair<int, int>> keys;
  for (const MotionPair& p : pairs) {
    EXPECT_NE(p.i, p.j);
    keys.emplace_back(std::min(p.i, p.j), std::max(p.i, p.j));
  }
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end());
  for (const AxxbMethod method : kMethods) {
    const auto x = SolveAxxb(method, pairs, nullptr);
    ASSERT_TRUE(x.has_value());
    ExpectNear(s.x,
               *x,
               kNoiseFreeTol,
               kNoiseFreeTol,
               "many stations " + AxxbMethodName(method));
  }
}

}  // namespace
}  // namespace calib
