// calib_synth --kind=robot_motions: hand-eye stations (robot and camera poses)
// of known X and Y, optionally with a board image per station
// (docs/formats.md, "Synthetic robot motions").

#include "apps/app_util.h"
#include "apps/calib_synth/synth_kinds.h"
#include "core/camera/camera_model.h"
#include "core/detect/board.h"
#include "core/io/atomic_file.h"
#include "core/io/camera_yaml.h"
#include "core/io/station_poses_io.h"
#include "core/io/transform_yaml.h"
#include "core/io/yaml_text.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/robot_motions.h"

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

DECLARE_double(blur_px);
DECLARE_string(board);
DECLARE_bool(board_images);
DECLARE_double(corrupted_fraction);
DECLARE_string(image_size);
DECLARE_string(model);
DECLARE_string(motion);
DECLARE_double(noise);
DECLARE_int32(num_stations);
DECLARE_string(out_dir);
DECLARE_double(robot_rotation_noise_deg);
DECLARE_double(robot_translation_noise_m);
DECLARE_double(rotation_noise_deg);
DECLARE_uint64(seed);
DECLARE_string(setup);
DECLARE_double(translation_noise_m);

namespace calib {
namespace synth {

const char kRobotMotionsUsage[] =
    "calib_synth --kind=robot_motions --out_dir=DIR [--setup=eye_in_hand "
    "--motion=general --num_stations=20\n"
    "--board_images ...]\n"
    "Writes DIR/poses.txt (noisy robot and camera poses of known X and Y), "
    "DIR/ground_truth.yaml\n"
    "and DIR/corrupted.txt; with --board_images also DIR/images/"
    "station_000.png ..., DIR/ost.yaml\n"
    "and DIR/robot_poses.txt.";

namespace {

std::string StationImageName(int k) {
  char name[48];
  std::snprintf(name, sizeof(name), "images/station_%03d.png", k);
  return name;
}

// The options of --setup, --motion, --num_stations and the noise flags, after
// checking that no flag of another kind is given: kExitSuccess, or the status
// of Fail() after its message.
int RobotMotionOptionsFromFlags(RobotMotionOptions* options) {
  if (const int status = RefuseGivenFlags(
          {"num_views", "video", "video_fps"},
          " is not used by --kind=robot_motions (see --num_stations and "
          "--board_images)"))
    return status;
  if (!FLAGS_board_images) {
    if (const int status = RefuseGivenFlags({"model",
                                             "intrinsics",
                                             "image_size",
                                             "board",
                                             "noise",
                                             "blur_px",
                                             "supersampling"},
                                            " is only used by "
                                            "--kind=robot_motions with "
                                            "--board_images"))
      return status;
  }
  if (FLAGS_setup == "eye_in_hand") {
    options->setup = HandEyeSetup::kEyeInHand;
  } else if (FLAGS_setup == "eye_to_hand") {
    options->setup = HandEyeSetup::kEyeToHand;
  } else {
    return Fail(kExitUsageError,
                "--setup must be eye_in_hand or eye_to_hand, got '" +
                    FLAGS_setup + "'");
  }
  if (FLAGS_motion == "general") {
    options->kind = RobotMotionKind::kGeneral;
  } else if (FLAGS_motion == "single_axis") {
    options->kind = RobotMotionKind::kSingleAxis;
  } else if (FLAGS_motion == "pure_translation") {
    options->kind = RobotMotionKind::kPureTranslation;
  } else {
    return Fail(kExitUsageError,
                "--motion must be general, single_axis or pure_translation, "
                "got '" +
                    FLAGS_motion + "'");
  }
  if (FLAGS_num_stations < 1 || FLAGS_num_stations > 10000)
    return Fail(kExitUsageError, "--num_stations must be between 1 and 10000");
  for (const auto& [name, value, max] :
       {std::make_tuple("rotation_noise_deg", FLAGS_rotation_noise_deg, 10.0),
        std::make_tuple("translation_noise_m", FLAGS_translation_noise_m, 1.0),
        std::make_tuple(
            "robot_rotation_noise_deg", FLAGS_robot_rotation_noise_deg, 10.0),
        std::make_tuple(
            "robot_translation_noise_m", FLAGS_robot_translation_noise_m, 1.0),
        std::make_tuple("corrupted_fraction", FLAGS_corrupted_fraction, 1.0)}) {
    if (!(value >= 0.0 && value <= max)) {
      return Fail(kExitUsageError,
                  std::string("--") + name + " must be between 0 and " +
                      FormatDouble(max) + ", got " + FormatDouble(value));
    }
  }
  options->num_stations = FLAGS_num_stations;
  options->camera_rotation_sigma_deg = FLAGS_rotation_noise_deg;
  options->camera_translation_sigma_m = FLAGS_translation_noise_m;
  options->robot_rotation_sigma_deg = FLAGS_robot_rotation_noise_deg;
  options->robot_translation_sigma_m = FLAGS_robot_translation_noise_m;
  options->corrupted_fraction = FLAGS_corrupted_fraction;
  return kExitSuccess;
}

}  // namespace

int RunRobotMotions() {
  RobotMotionOptions options;
  if (const int status = RobotMotionOptionsFromFlags(&options);
      status != kExitSuccess) {
    return status;
  }

  std::string error;
  BoardSpec spec;
  BoardImageOptions image_options;
  if (FLAGS_board_images) {
    CameraSpec camera;
    if (const int status = CameraFromFlags(&camera); status != kExitSuccess)
      return status;
    if (const int status = CheckBoardRenderingFlags(FLAGS_board, &spec);
        status != kExitSuccess)
      return status;
    options.camera = camera;
    options.board = spec.board;
    image_options = BoardImageOptionsFromFlags(spec);
    CHECK(image_options.Check(&error)) << error;
  }
  if (!options.Check(&error)) return Fail(kExitUsageError, error);

  std::mt19937_64 rng(FLAGS_seed);
  const std::optional<RobotMotions> motions =
      SynthesizeRobotMotions(options, &rng, &error);
  if (!motions) {
    return Fail(
        kExitUsageError,
        (FLAGS_board_images ? "--board/--intrinsics/--image_size: " : "") +
            error);
  }
  const bool in_hand = options.setup == HandEyeSetup::kEyeInHand;

  std::vector<int> corrupted;
  std::string corrupted_text;
  for (int k = 0; k < motions->measured.size(); ++k) {
    if (!motions->corrupted[k]) continue;
    corrupted.push_back(k + 1);
    corrupted_text += std::to_string(k + 1) + "\n";
  }
  std::string corrupted_list;
  for (const int k : corrupted) {
    corrupted_list += (corrupted_list.empty() ? "" : " ") + std::to_string(k);
  }

  std::ostringstream command;
  command << "calib_synth --kind=robot_motions --setup=" << FLAGS_setup
          << " --motion=" << FLAGS_motion
          << " --num_stations=" << FLAGS_num_stations
          << " --rotation_noise_deg=" << FormatDouble(FLAGS_rotation_noise_deg)
          << " --translation_noise_m="
          << FormatDouble(FLAGS_translation_noise_m)
          << " --robot_rotation_noise_deg="
          << FormatDouble(FLAGS_robot_rotation_noise_deg)
          << " --robot_translation_noise_m="
          << FormatDouble(FLAGS_robot_translation_noise_m)
          << " --corrupted_fraction=" << FormatDouble(FLAGS_corrupted_fraction)
          << " --seed=" << FLAGS_seed;
  if (FLAGS_board_images) {
    command << " --board_images --model=" << FLAGS_model
            << " --image_size=" << FLAGS_image_size
            << " --board=" << FLAGS_board;
  }
  std::ostringstream header;
  header << "poses.txt made by " << command.str() << "\n"
         << "Columns: base_from_gripper (x y z qx qy qz qw, m), then "
            "camera_from_target (the same).\n"
         << "Ground truth "
         << (in_hand ? "gripper_from_camera" : "gripper_from_target") << " and "
         << (in_hand ? "base_from_target" : "base_from_camera")
         << ": ground_truth.yaml next to this file.\n"
         << "Corrupted stations (1-based): "
         << (corrupted_list.empty() ? "none" : corrupted_list);

  TransformRecord x, y;
  x.name = in_hand ? "gripper_from_camera" : "gripper_from_target";
  x.description = in_hand ? "p_in_gripper = gripper_from_camera * p_in_camera "
                            "(ground truth, X)"
                          : "p_in_gripper = gripper_from_target * p_in_target "
                            "(ground truth, X)";
  x.transform = motions->x;
  y.name = in_hand ? "base_from_target" : "base_from_camera";
  y.description = in_hand ? "p_in_base = base_from_target * p_in_target "
                            "(ground truth, Y)"
                          : "p_in_base = base_from_camera * p_in_camera "
                            "(ground truth, Y)";
  y.transform = motions->y;

  const std::filesystem::path dir(FLAGS_out_dir);
  AtomicFileSet files;
  files.Add((dir / "poses.txt").string(),
            FormatStationPoses(motions->measured, header.str()));
  files.Add((dir / "ground_truth.yaml").string(),
            TransformRecordsToYaml({x, y}));
  files.Add((dir / "corrupted.txt").string(), corrupted_text);
  if (FLAGS_board_images) {
    const CameraSpec& camera = *options.camera;
    const BoardRenderer renderer(
        camera.type, camera.params, camera.image_size, image_options);
    for (int k = 0; k < motions->measured.size(); ++k) {
      const cv::Mat image =
          renderer.Render(motions->true_camera_from_target[k], &rng);
      if (!AddPng(image, (dir / StationImageName(k)).string(), &files))
        return Fail(kExitDataError, "could not encode " + StationImageName(k));
    }
    CameraInfo info;
    info.camera_name = "calib_synth";
    info.image_width = camera.image_size.x();
    info.image_height = camera.image_size.y();
    info.distortion_model = RosDistortionModelName(camera.type);
    info.camera_matrix = K(camera.params.data());
    info.distortion_coefficients =
        OpenCVDistortion(camera.type, camera.params.data());
    info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
    files.Add((dir / "ost.yaml").string(), CameraInfoToRosYaml(info));
    StationPoses robot;
    robot.base_from_gripper = motions->measured.base_from_gripper;
    files.Add((dir / "robot_poses.txt").string(),
              FormatStationPoses(
                  robot,
                  "robot_poses.txt made by " + command.str() +
                      "\nColumns: base_from_gripper (x y z qx qy qz qw, m) "
                      "of the station whose image is "
                      "images/station_NNN.png (line order, from 000)."));
  }
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  std::cout << "wrote " << motions->measured.size() << " stations ("
            << FLAGS_setup << ", " << FLAGS_motion << ", " << corrupted.size()
            << " corrupted" << (corrupted.empty() ? "" : ": " + corrupted_list)
            << ") to " << dir.string()
            << ": poses.txt, ground_truth.yaml, corrupted.txt";
  if (FLAGS_board_images) {
    std::cout << ", images/station_000.png ... "
              << StationImageName(motions->measured.size() - 1)
              << ", ost.yaml, robot_poses.txt";
  }
  std::cout << "\n";
  return kExitSuccess;
}

}  // namespace synth
}  // namespace calib
