#include "core/synthetic/robot_motions.h"

#include "core/io/yaml_text.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/random_draws.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace calib {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

// Attempts per station before SynthesizeRobotMotions gives up.
constexpr int kMaxAttemptsPerStation = 2000;
// The optical axis passes this close (deg) to the target centre: the centre's
// direction in the camera is uniform in a square of +-kAimJitterDeg about z.
constexpr double kAimJitterDeg = 3.0;
// kGeneral: consecutive stations' rotations are this far apart (deg).
constexpr double kGeneralMinStepDeg = 15.0;
constexpr double kGeneralMaxStepDeg = 60.0;
// kSingleAxis: the angle about the gripper z, uniform in +-this (deg).
constexpr double kSingleAxisMaxAngleDeg = 60.0;
// Gross errors of corrupted stations.
constexpr double kCorruptMinDeg = 5.0;
constexpr double kCorruptMaxDeg = 20.0;
constexpr double kCorruptMinM = 0.030;
constexpr double kCorruptMaxM = 0.100;
// Unproject(Project(p)) must give p's direction to this angle (rad), as in
// RandomBoardPoses.
constexpr double kRoundTripAngleTol = 1e-6;

bool FiniteRigid(const Rigid3& t) {
  return t.rotation.coeffs().allFinite() && t.translation.allFinite() &&
         std::abs(t.rotation.norm() - 1.0) < 1e-6;
}

// The default X and Y of the header.
Rigid3 DefaultX(HandEyeSetup setup) {
  if (setup == HandEyeSetup::kEyeInHand) {
    // gripper_from_camera: the camera looks along the gripper's z (tilted
    // 3 deg), turned 30 deg about it, its centre 9.7 cm from the flange.
    return Rigid3(QuaternionFromRotationVector(
                      Eigen::Vector3d(2.0, -2.0, 30.0) * kDegToRad),
                  Eigen::Vector3d(0.03, 0.06, 0.07));
  }
  // gripper_from_target: the target 8 cm from the flange, facing away from
  // it (its z along the gripper's z), slightly turned.
  return Rigid3(QuaternionFromRotationVector(Eigen::Vector3d(5.0, -4.0, 20.0) *
                                             kDegToRad),
                Eigen::Vector3d(0.02, -0.03, 0.07));
}

Rigid3 DefaultY(HandEyeSetup setup) {
  if (setup == HandEyeSetup::kEyeInHand) {
    // base_from_target: lying on the table 0.6 m in front of the base, its z
    // pointing down into the table (the camera above looks along +z), turned
    // 10 deg about the vertical.
    const Eigen::Quaterniond flip(
        Eigen::AngleAxisd(10.0 * kDegToRad, Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()));
    return Rigid3(flip, Eigen::Vector3d(0.6, -0.1, 0.02));
  }
  // base_from_camera: 1 m in front of the base, 0.5 m up, looking back at the
  // workspace and 22 deg down (its y pointing down, x to the base's +y).
  const Eigen::Vector3d z = Eigen::Vector3d(-1.0, 0.0, -0.4).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r << x, y, z;
  return Rigid3(Eigen::Quaterniond(r), Eigen::Vector3d(1.0, 0.0, 0.5));
}

// C_i of A_i X = Y C_i (core/solvers/hand_eye.h's StationC, written here so
// that the generator does not depend on the solvers' library).
Rigid3 StationCOf(HandEyeSetup setup, const Rigid3& camera_from_target) {
  return setup == HandEyeSetup::kEyeInHand ? camera_from_target.Inverse()
                                           : camera_from_target;
}

// The rotation of camera_from_target whose C makes base_from_gripper's
// rotation `base_from_gripper_rotation`: R_C = R_Y^-1 R_A R_X.
Eigen::Quaterniond CameraFromTargetRotation(
    HandEyeSetup setup,
    const Eigen::Quaterniond& base_from_gripper_rotation,
    const Rigid3& x,
    const Rigid3& y) {
  const Eigen::Quaterniond c =
      (y.rotation.conjugate() * base_from_gripper_rotation * x.rotation)
          .normalized();
  return setup == HandEyeSetup::kEyeInHand ? c.conjugate() : c;
}

Rigid3 RandomRigidPerturbation(double rotation_sigma_rad,
                               double translation_sigma_m,
                               std::mt19937_64* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d r, t;
  for (int i = 0; i < 3; ++i) r[i] = rotation_sigma_rad * normal(*rng);
  for (int i = 0; i < 3; ++i) t[i] = translation_sigma_m * normal(*rng);
  return Rigid3(QuaternionFromRotationVector(r), t);
}

class StationPlacer {
 public:
  StationPlacer(const RobotMotionOptions& options,
                const Rigid3& x,
                const Rigid3& y)
      : options_(options), x_(x), y_(y) {
    const PlanarBoard& board = options.board;
    center_ =
        Eigen::Vector3d((board.cols - 1) * 0.5, (board.rows - 1) * 0.5, 0.0) *
        board.square_m;
  }

  // A random camera_from_target rotation: the optical axis within
  // max_tilt_deg of the target's +z (the side the camera sees), uniform roll.
  Eigen::Quaterniond RandomRotation(std::mt19937_64* rng) const {
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const double tilt = options_.max_tilt_deg * kDegToRad * uniform(*rng);
    const double azimuth = 2.0 * kPi * uniform(*rng);
    const double roll = 2.0 * kPi * uniform(*rng);
    // target_from_camera = tilt about an axis in the board plane, then roll
    // about the optical axis.
    const Eigen::Vector3d tilt_axis(std::cos(azimuth), std::sin(azimuth), 0.0);
    const Eigen::Quaterniond target_from_camera(
        Eigen::AngleAxisd(tilt, tilt_axis) *
        Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()));
    return target_from_camera.conjugate();
  }

  // camera_from_target with rotation `rotation`, the target centre at a
  // random distance near the optical axis; nullopt when the tilt exceeds
  // max_tilt_deg or (with a camera) a corner leaves the image.
  std::optional<Rigid3> Place(const Eigen::Quaterniond& rotation,
                              std::mt19937_64* rng) const {
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const double distance =
        options_.min_distance_m +
        (options_.max_distance_m - options_.min_distance_m) * uniform(*rng);
    const double jitter = std::tan(kAimJitterDeg * kDegToRad);
    const Eigen::Vector3d direction =
        Eigen::Vector3d(jitter * (2.0 * uniform(*rng) - 1.0),
                        jitter * (2.0 * uniform(*rng) - 1.0),
                        1.0)
            .normalized();
    // The target's +z in the camera: within max_tilt of the optical axis.
    const Eigen::Vector3d normal = rotation * Eigen::Vector3d::UnitZ();
    if (!(normal.z() >= std::cos(options_.max_tilt_deg * kDegToRad) - 1e-12)) {
      return std::nullopt;
    }
    const Rigid3 camera_from_target(rotation,
                                    distance * direction - rotation * center_);
    if (options_.camera && !BoardInImage(camera_from_target)) {
      return std::nullopt;
    }
    return camera_from_target;
  }

  bool BoardInImage(const Rigid3& camera_from_target) const {
    const CameraSpec& camera = *options_.camera;
    std::vector<Eigen::Vector2d> pixels;
    if (!ProjectBoardCorners(camera.type,
                             camera.params,
                             options_.board,
                             camera_from_target,
                             &pixels)) {
      return false;
    }
    const std::vector<Eigen::Vector3d> points =
        BoardCornerPoints3(options_.board);
    const double m = options_.border_margin_px;
    const double max_x = camera.image_size.x() - 1.0 - m;
    const double max_y = camera.image_size.y() - 1.0 - m;
    for (size_t k = 0; k < pixels.size(); ++k) {
      const Eigen::Vector2d& pixel = pixels[k];
      if (!(pixel.x() >= m && pixel.x() <= max_x && pixel.y() >= m &&
            pixel.y() <= max_y)) {
        return false;
      }
      Eigen::Vector3d ray;
      if (!Unproject(camera.type, camera.params.data(), pixel, &ray)) {
        return false;
      }
      const Eigen::Vector3d p = camera_from_target * points[k];
      if (!(ray.normalized().dot(p.normalized()) >
            std::cos(kRoundTripAngleTol))) {
        return false;
      }
    }
    return true;
  }

  Rigid3 BaseFromGripper(HandEyeSetup setup,
                         const Rigid3& camera_from_target) const {
    return y_ * StationCOf(setup, camera_from_target) * x_.Inverse();
  }

 private:
  const RobotMotionOptions& options_;
  Rigid3 x_;
  Rigid3 y_;
  Eigen::Vector3d center_;
};

}  // namespace

bool RobotMotionOptions::Check(std::string* error) const {
  std::string reason;
  const auto in = [](double value, double lo, double hi) {
    return value >= lo && value <= hi;
  };
  if (setup != HandEyeSetup::kEyeInHand && setup != HandEyeSetup::kEyeToHand) {
    reason = "setup must be kEyeInHand or kEyeToHand";
  } else if (kind != RobotMotionKind::kGeneral &&
             kind != RobotMotionKind::kSingleAxis &&
             kind != RobotMotionKind::kPureTranslation) {
    reason = "kind must be kGeneral, kSingleAxis or kPureTranslation";
  } else if (num_stations < 1 || num_stations > 100000) {
    reason = "num_stations must be in [1, 100000], got " +
             std::to_string(num_stations);
  } else if (x && !FiniteRigid(*x)) {
    reason = "x must be finite with a unit quaternion";
  } else if (y && !FiniteRigid(*y)) {
    reason = "y must be finite with a unit quaternion";
  } else if (!(min_distance_m > 0.0 && max_distance_m >= min_distance_m &&
               max_distance_m <= 50.0)) {
    reason =
        "min_distance_m and max_distance_m must satisfy 0 < min <= max "
        "<= 50, got " +
        FormatDouble(min_distance_m) + " and " + FormatDouble(max_distance_m);
  } else if (!in(max_tilt_deg, 0.0, 80.0)) {
    reason =
        "max_tilt_deg must be in [0, 80], got " + FormatDouble(max_tilt_deg);
  } else if (camera_noise_frame != CameraNoiseFrame::kTarget &&
             camera_noise_frame != CameraNoiseFrame::kCamera) {
    reason = "camera_noise_frame must be kTarget or kCamera";
  } else if (!in(camera_rotation_sigma_deg, 0.0, 10.0)) {
    reason = "camera_rotation_sigma_deg must be in [0, 10], got " +
             FormatDouble(camera_rotation_sigma_deg);
  } else if (!in(camera_translation_sigma_m, 0.0, 1.0)) {
    reason = "camera_translation_sigma_m must be in [0, 1], got " +
             FormatDouble(camera_translation_sigma_m);
  } else if (!in(robot_rotation_sigma_deg, 0.0, 10.0)) {
    reason = "robot_rotation_sigma_deg must be in [0, 10], got " +
             FormatDouble(robot_rotation_sigma_deg);
  } else if (!in(robot_translation_sigma_m, 0.0, 1.0)) {
    reason = "robot_translation_sigma_m must be in [0, 1], got " +
             FormatDouble(robot_translation_sigma_m);
  } else if (!in(corrupted_fraction, 0.0, 1.0)) {
    reason = "corrupted_fraction must be in [0, 1], got " +
             FormatDouble(corrupted_fraction);
  } else if (board.cols < 2 || board.rows < 2 || board.cols > 1000 ||
             board.rows > 1000) {
    reason = "board.cols and board.rows must be in [2, 1000], got " +
             std::to_string(board.cols) + " and " + std::to_string(board.rows);
  } else if (!(board.square_m > 0.0 && board.square_m <= 10.0)) {
    reason = "board.square_m must be in (0, 10], got " +
             FormatDouble(board.square_m);
  } else if (!in(border_margin_px, 0.0, 1000.0)) {
    reason = "border_margin_px must be in [0, 1000], got " +
             FormatDouble(border_margin_px);
  } else if (camera) {
    if (static_cast<int>(camera->params.size()) != NumParams(camera->type)) {
      reason = "camera: " + CameraModelName(camera->type) + " needs " +
               std::to_string(NumParams(camera->type)) + " params, got " +
               std::to_string(camera->params.size());
    } else if (!std::all_of(camera->params.begin(),
                            camera->params.end(),
                            [](double p) { return std::isfinite(p); })) {
      reason = "camera: params must be finite";
    } else if (!(camera->params[0] > 0.0 && camera->params[1] > 0.0)) {
      reason = "camera: fx and fy must be positive";
    } else if (camera->image_size.x() < 16 || camera->image_size.y() < 16 ||
               camera->image_size.x() > 8192 || camera->image_size.y() > 8192) {
      reason = "camera: image_size must be in [16, 8192] px on each side";
    }
  }
  if (reason.empty()) return true;
  if (error != nullptr) *error = "RobotMotionOptions: " + reason;
  return false;
}

std::optional<RobotMotions> SynthesizeRobotMotions(
    const RobotMotionOptions& options,
    std::mt19937_64* rng,
    std::string* error) {
  std::string reason;
  if (!options.Check(&reason)) {
    if (error != nullptr) *error = reason;
    return std::nullopt;
  }
  RobotMotions motions;
  motions.setup = options.setup;
  motions.x = options.x ? *options.x : DefaultX(options.setup);
  motions.y = options.y ? *options.y : DefaultY(options.setup);
  const StationPlacer placer(options, motions.x, motions.y);
  const int n = options.num_stations;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  // The true stations.
  Eigen::Quaterniond base_rotation = Eigen::Quaterniond::Identity();
  for (int k = 0; k < n; ++k) {
    std::optional<Rigid3> placed;
    for (int attempt = 0; attempt < kMaxAttemptsPerStation && !placed;
         ++attempt) {
      Eigen::Quaterniond rotation;
      if (k == 0 || options.kind == RobotMotionKind::kGeneral) {
        rotation = placer.RandomRotation(rng);
        if (k > 0 && options.kind == RobotMotionKind::kGeneral) {
          const double step =
              RotationAngleBetween(
                  motions.true_camera_from_target.back().rotation, rotation) /
              kDegToRad;
          if (step < kGeneralMinStepDeg || step > kGeneralMaxStepDeg) continue;
        }
      } else {
        Eigen::Quaterniond gripper = base_rotation;
        if (options.kind == RobotMotionKind::kSingleAxis) {
          const double angle =
              kSingleAxisMaxAngleDeg * kDegToRad * (2.0 * uniform(*rng) - 1.0);
          gripper = base_rotation * Eigen::Quaterniond(Eigen::AngleAxisd(
                                        angle, Eigen::Vector3d::UnitZ()));
        }
        rotation = CameraFromTargetRotation(
            options.setup, gripper, motions.x, motions.y);
      }
      placed = placer.Place(rotation, rng);
    }
    if (!placed) {
      if (error != nullptr) {
        *error =
            "cannot place station " + std::to_string(k + 1) + " in " +
            std::to_string(kMaxAttemptsPerStation) + " attempts: " +
            (options.camera
                 ? "the whole board (" + std::to_string(options.board.cols) +
                       "x" + std::to_string(options.board.rows) +
                       " corners of " + FormatDouble(options.board.square_m) +
                       " m) does not stay " +
                       FormatDouble(options.border_margin_px) +
                       " px inside the image at " +
                       FormatDouble(options.min_distance_m) + "-" +
                       FormatDouble(options.max_distance_m) + " m"
                 : std::string("the tilt limit cannot be met")) +
            (options.kind == RobotMotionKind::kGeneral
                 ? ""
                 : " with the first station's orientation");
      }
      return std::nullopt;
    }
    const Rigid3 base_from_gripper =
        placer.BaseFromGripper(options.setup, *placed);
    if (k == 0) base_rotation = base_from_gripper.rotation;
    if (options.kind == RobotMotionKind::kPureTranslation) {
      // Exactly one orientation: the round-off of the relation stays in the
      // camera poses, which are derived from the same rotation.
      motions.true_base_from_gripper.push_back(
          Rigid3(base_rotation, base_from_gripper.translation));
    } else {
      motions.true_base_from_gripper.push_back(base_from_gripper);
    }
    motions.true_camera_from_target.push_back(*placed);
  }

  // Which stations are corrupted: exactly round(fraction * n), at random.
  const int num_corrupted =
      static_cast<int>(std::lround(options.corrupted_fraction * n));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), *rng);
  motions.corrupted.assign(n, false);
  for (int i = 0; i < num_corrupted; ++i) motions.corrupted[order[i]] = true;

  // The measurements. Camera noise on the right of camera_from_target (a small
  // motion of the target about its own origin, in the target frame: what pose
  // estimation from an image does, whose orientation is noisier than its
  // position) or, with CameraNoiseFrame::kCamera, on its left (in the camera
  // frame, about the camera's centre), robot noise on the right of
  // base_from_gripper (in the gripper frame), each drawn for every station in
  // turn so that the rng use does not depend on the sigmas being zero.
  StationPoses& measured = motions.measured;
  for (int k = 0; k < n; ++k) {
    const Rigid3 camera_noise =
        RandomRigidPerturbation(options.camera_rotation_sigma_deg * kDegToRad,
                                options.camera_translation_sigma_m,
                                rng);
    const Rigid3 robot_noise =
        RandomRigidPerturbation(options.robot_rotation_sigma_deg * kDegToRad,
                                options.robot_translation_sigma_m,
                                rng);
    Rigid3 camera_from_target =
        options.camera_noise_frame == CameraNoiseFrame::kCamera
            ? camera_noise * motions.true_camera_from_target[k]
            : motions.true_camera_from_target[k] * camera_noise;
    if (motions.corrupted[k]) {
      const double angle =
          (kCorruptMinDeg + (kCorruptMaxDeg - kCorruptMinDeg) * uniform(*rng)) *
          kDegToRad;
      const Eigen::Vector3d axis = RandomUnitVector(rng);
      const double length =
          kCorruptMinM + (kCorruptMaxM - kCorruptMinM) * uniform(*rng);
      const Eigen::Vector3d direction = RandomUnitVector(rng);
      camera_from_target =
          Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)),
                 length * direction) *
          camera_from_target;
    }
    measured.base_from_gripper.push_back(motions.true_base_from_gripper[k] *
                                         robot_noise);
    measured.camera_from_target.push_back(camera_from_target);
    measured.line_numbers.push_back(k + 2);
    measured.labels.push_back("station " + std::to_string(k + 1));
  }
  return motions;
}

}  // namespace calib
