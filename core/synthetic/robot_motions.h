#pragma once
// Synthetic hand-eye stations with known X and Y (core/solvers/hand_eye.h's A_i X = Y C_i).
#include "core/camera/camera_model.h"
#include "core/geometry/planar_board.h"
#include "core/geometry/rigid3.h"
#include "core/geometry/station_poses.h"
#include "core/solvers/hand_eye.h"

#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {

enum class RobotMotionKind {
  kGeneral,     // rotations about varied axes, 15-60 deg apart
  kSingleAxis,  // every station rotated about one axis (gripper z): degenerate
  kPureTranslation,  // one orientation for all stations: degenerate
};

// Where the camera-pose noise of SynthesizeRobotMotions acts (RobotMotionOptions).
enum class CameraNoiseFrame {
  kTarget,  // camera_from_target * exp(n): about the target's own origin
  kCamera,  // exp(n) * camera_from_target: about the camera's centre
};

struct RobotMotionOptions {
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  RobotMotionKind kind = RobotMotionKind::kGeneral;
  int num_stations = 20;
  // X and Y; default (nullopt): a plausible rig for the setup (eye_in_hand: camera ~10 cm
  // from the flange, looking along the gripper's z; target on a table 0.6 m in front of the
  // base. eye_to_hand: camera 1 m in front of the base looking back at the workspace; target
  // ~8 cm from the flange).
  std::optional<Rigid3> x;
  std::optional<Rigid3> y;
  // Camera-to-target distance range (m) and the largest angle between the camera's optical
  // axis and the target normal (deg).
  double min_distance_m = 0.4;
  double max_distance_m = 0.8;
  double max_tilt_deg = 40.0;

  // Noise: each measured camera_from_target is true * exp(n) (camera_noise_frame kTarget, the
  // default: n in the target frame, rotation vector and translation, each component
  // N(0, sigma): the target turns about its own origin, so its position error does not grow
  // with its distance) or exp(n) * true (kCamera: n in the camera frame, the target turns
  // about the camera's centre, so a rotation error of w moves it by about w x t, 1 mm per
  // 0.1 deg at 0.6 m, correlated with the rotation error); each measured base_from_gripper
  // is true * exp(m) (m in the gripper frame).
  CameraNoiseFrame camera_noise_frame = CameraNoiseFrame::kTarget;
  double camera_rotation_sigma_deg = 0.1;
  double camera_translation_sigma_m = 0.001;
  double robot_rotation_sigma_deg = 0.0;
  double robot_translation_sigma_m = 0.0;
  // Fraction of stations whose camera pose is corrupted by a gross error: exactly
  // round(fraction * num_stations) random stations, each measured camera_from_target also
  // left-multiplied by a rotation of 5-20 deg about a random axis and a translation of
  // 30-100 mm in a random direction.
  double corrupted_fraction = 0.0;

  // When set, every board corner must project inside the image with this margin (px), so
  // that board images can be rendered for every station.
  std::optional<CameraSpec> camera;
  // The target board: cols and rows in [2, 1000], square_m in (0, 10].
  PlanarBoard board{9, 6, 0.03};
  double border_margin_px = 20.0;

  bool Check(std::string* error) const;
};

struct RobotMotions {
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  Rigid3
      x;  // gripper_from_camera (eye_in_hand) or gripper_from_target (eye_to_hand)
  Rigid3 y;  // base_from_target (eye_in_hand) or base_from_camera (eye_to_hand)
  // The noisy poses, as a user's file would hold them: labels "station k" (1-based), line
  // numbers k + 1 (FormatStationPoses without a header comment: the column header is line 1).
  StationPoses measured;
  std::vector<Rigid3> true_base_from_gripper;
  std::vector<Rigid3> true_camera_from_target;
  std::vector<bool> corrupted;  // per station
};

// Stations drawn from `rng` (deterministic for a given rng state); nullopt with *error when
// options fail Check or a station cannot be placed within 2000 attempts (e.g. the board cannot
// be kept in view). The target centre is min-max_distance_m from the camera, within 3 deg of
// its optical axis; kGeneral: consecutive stations 15-60 deg apart; kSingleAxis: the first
// station's gripper orientation turned about the gripper z by up to +-60 deg.
std::optional<RobotMotions> SynthesizeRobotMotions(
    const RobotMotionOptions& options,
    std::mt19937_64* rng,
    std::string* error);

}  // namespace calib
