// calib_handeye: hand-eye calibration. --mode=points: a fixed camera's
// robot_from_camera from point pairs seen in both frames (calibration.txt).
// --mode=axxb|axyb: the camera's pose on (or next to) a robot from robot and
// camera poses (AX=XB, AX=YB). docs/handeye.md is the manual.
#include "apps/app_util.h"
#include "apps/handeye_bag_input.h"
#include "apps/report_flags.h"
#include "core/detect/board.h"
#include "core/io/atomic_file.h"
#include "core/io/image_file.h"
#include "core/io/point_pairs_io.h"
#include "core/io/station_poses_io.h"
#include "core/io/transform_yaml.h"
#include "core/optim/loss.h"
#include "core/report/number_format.h"
#include "core/report/report_writers.h"
#include "problems/handeye/handeye.h"
#include "problems/handeye/handeye_consistency.h"
#include "problems/handeye/handeye_corners.h"
#include "problems/handeye/handeye_images.h"
#include "problems/handeye/handeye_report.h"
#include "problems/handeye/opencv_handeye.h"
#include "problems/registration/registration.h"
#include "problems/registration/registration_report.h"

#include <gflags/gflags.h>

#include <cmath>
#include <filesystem>
#include <iostream>

DEFINE_string(mode,
              "points",
              "points: robot_from_camera from point pairs (calibration.txt); "
              "axxb: X and Y of A X = Y C from robot and camera poses, seeded "
              "by the AX=XB closed forms (Park-Martin, Tsai-Lenz, "
              "Daniilidis); axyb: the same seeded by Shah's AX=YB closed "
              "form.");
DEFINE_string(
    input,
    "",
    "points: calibration.txt, one pair per line, x_cam y_cam z_cam x_robot "
    "y_robot z_robot in metres. axxb/axyb: a poses file, one station per "
    "line (base_from_gripper then camera_from_target, each x y z qx qy qz qw "
    "or a row-major 4x4), or OpenCV YAML with T1_i/T2_i (docs/formats.md). "
    "Required.");
DEFINE_string(
    columns,
    "camera_first",
    "camera_first (x_cam y_cam z_cam x_robot y_robot z_robot) or robot_first.");
DEFINE_bool(with_scale,
            false,
            "Estimate a scale too (similarity, Umeyama), e.g. for mm vs m.");
DEFINE_string(
    loss,
    "cauchy",
    "Robust loss of each pair's 3-D residual (points) or station's 6-D "
    "residual (axxb/axyb): "
    "none|huber|cauchy|soft_l1|tukey|arctan. "
    "cauchy keeps the result within its noise with 10-20 % gross outliers.");
DEFINE_double(
    loss_scale,
    0.0,
    "Where the loss stops being quadratic: points, in metres (0 = 3 x "
    "the estimated point sigma); axxb/axyb, in sigmas of the "
    "whitened station residual (0 = 3).");
DEFINE_double(sigma_m,
              0.0,
              "Known 1-sigma per coordinate of a pair's residual (m); 0 = "
              "estimate it from the data.");
DEFINE_double(outlier_sigma,
              4.0,
              "A pair is an outlier when its error exceeds this many point "
              "sigmas (4: 0.1 % false alarms on Gaussian noise). axxb/axyb: a "
              "station, when its whitened 6-D residual exceeds this (default "
              "there 5: 0.03 % false alarms).");
DEFINE_bool(invert,
            false,
            "Print and write camera_from_robot instead of robot_from_camera.");
DEFINE_string(out_dir,
              "",
              "Folder for handeye.yaml, report.json, report.html (created if "
              "needed); empty = "
              "print only.");
DEFINE_string(ground_truth,
              "",
              "Optional ground-truth YAML (as calib_synth writes): adds the "
              "error against it. points: robot_from_camera; axxb/axyb: the "
              "two unknowns of the setup.");
DEFINE_string(setup,
              "eye_in_hand",
              "axxb/axyb: eye_in_hand (camera on the gripper; unknowns "
              "gripper_from_camera and base_from_target) or eye_to_hand "
              "(camera fixed, target on the gripper; unknowns base_from_camera "
              "and gripper_from_target).");
DEFINE_string(seed,
              "auto",
              "axxb/axyb: the closed form that seeds the refinement: auto (the "
              "one with the lowest median residual), park, tsai, daniilidis "
              "(axxb) or shah (axyb). All are computed and shown.");
DEFINE_double(sigma_rotation_deg,
              0.0,
              "axxb/axyb: known 1-sigma per axis of a camera pose's rotation "
              "(deg); 0 = estimate it (give --sigma_translation_m too).");
DEFINE_double(sigma_translation_m,
              0.0,
              "axxb/axyb: known 1-sigma per axis of a camera pose's "
              "translation (m); 0 = estimate it.");
DEFINE_double(min_pair_rotation_deg,
              5.0,
              "axxb: station pairs that rotate less than this are left out of "
              "the AX=XB closed forms (their rotation axis is noise).");
DEFINE_int32(folds,
             5,
             "axxb/axyb: k of the k-fold held-out check of the predicted "
             "camera poses (0 = none).");
DEFINE_bool(invert_robot,
            false,
            "axxb/axyb: the robot poses in --input are gripper_from_base: "
            "invert them.");
DEFINE_bool(invert_camera,
            false,
            "axxb/axyb: the camera poses in --input are target_from_camera: "
            "invert them.");
DEFINE_string(images,
              "",
              "axxb/axyb instead of --input: board images, one per station (a "
              "folder or a quoted glob, sorted by name); needs --intrinsics, "
              "--board and --robot_poses. The camera poses come from board "
              "detection + PnP, and the final refinement is on the corners' "
              "reprojection through the robot chain.");
DEFINE_string(intrinsics,
              "",
              "--images: the camera's intrinsics (ost.yaml, camera.yaml or the "
              "lab's text).");
DEFINE_string(board,
              "",
              "--images: the board, chessboard:COLSxROWS:SQUARE_M or "
              "charuco:... as for calib_camera.");
DEFINE_string(robot_poses,
              "",
              "--images: base_from_gripper of each image, one per line in the "
              "images' sorted order (x y z qx qy qz qw, or a row-major 4x4).");
DEFINE_string(bag,
              "",
              "axxb/axyb instead of --input or --images: a ROS 1 bag with the "
              "camera's images and the robot's /tf (and /tf_static); needs "
              "--image_topic, --base_frame, --gripper_frame, --board and "
              "--camera_info_topic or --intrinsics. A station is an image "
              "taken while the arm stood still (--still_tolerance_m, "
              "--still_tolerance_deg over --still_window_s), one per stop.");
DEFINE_string(
    image_topic,
    "",
    "--bag: the camera's sensor_msgs/Image or CompressedImage topic.");
DEFINE_string(camera_info_topic,
              "",
              "--bag: the camera's sensor_msgs/CameraInfo topic (its first "
              "message is the intrinsics), instead of --intrinsics.");
DEFINE_string(base_frame,
              "",
              "--bag: the robot's base frame in tf (the robot pose is "
              "base_from_gripper).");
DEFINE_string(gripper_frame,
              "",
              "--bag: the gripper (flange, tool) frame in tf.");
DEFINE_double(still_tolerance_m,
              0.001,
              "--bag: an image is still when the gripper stays within this "
              "distance (m) of its pose at the image's stamp over "
              "--still_window_s.");
DEFINE_double(still_tolerance_deg,
              0.1,
              "--bag: ... and within this rotation (deg).");
DEFINE_double(still_window_s,
              0.5,
              "--bag: the window (s) centred on each image's stamp over which "
              "the arm must stand still; more than twice any camera-robot "
              "clock offset.");
DEFINE_bool(compare_opencv,
            false,
            "axxb/axyb: also run OpenCV's five cv::calibrateHandEye methods on "
            "the same data and add them to the report.");
DEFINE_bool(leave_one_out,
            true,
            "Compute the leave-one-out prediction error of every pair.");
DEFINE_int32(max_iterations, 100, "Ceres iterations at most.");
DEFINE_int32(threads,
             1,
             "Threads for the Ceres refinement; " CALIB_THREADS_HELP);
DEFINE_bool(verbose, false, "Print Ceres' iteration log.");

namespace calib {
namespace {

constexpr char kUsage[] =
    "calib_handeye --mode=points --input=calibration.txt [--out_dir=DIR]\n"
    "calib_handeye --mode=axxb|axyb --input=poses.txt "
    "[--setup=eye_in_hand|eye_to_hand] [--out_dir=DIR]\n"
    "calib_handeye --mode=axxb|axyb --bag=FILE --image_topic=TOPIC "
    "[--camera_info_topic=TOPIC | --intrinsics=ost.yaml] --base_frame=FRAME "
    "--gripper_frame=FRAME --board=SPEC [--out_dir=DIR]\n"
    "points: a fixed camera's robot_from_camera from point pairs (prints the "
    "4x4, p_in_robot = robot_from_camera * p_in_camera).\n"
    "axxb/axyb: from robot and camera poses, the camera's 4x4 "
    "(gripper_from_camera, or base_from_camera for eye_to_hand) and the "
    "other unknown.\n"
    "Both: the closed form(s) and the robust refinement side by side with "
    "1-sigma, every pair's or station's error, and the outliers by line.";

bool IsDefault(const char* flag) {
  return gflags::GetCommandLineFlagInfoOrDie(flag).is_default;
}

int RunPoses(const std::string& command_line);

// 0 (the automatic or estimated value) or within [lo, hi].
bool ZeroOrInRange(double v, double lo, double hi) {
  return v == 0.0 || (v >= lo && v <= hi);
}

// --loss as a LossType; a usage error listing the losses otherwise.
int ParseLossFlag(LossType* loss) {
  const std::optional<LossType> parsed = LossTypeFromName(FLAGS_loss);
  if (!parsed)
    return Fail(kExitUsageError,
                "--loss must be one of " + LossTypeNames() + ", got '" +
                    FLAGS_loss + "'");
  *loss = *parsed;
  return kExitSuccess;
}

// The transforms in --ground_truth: a usage error when it cannot be read, a
// data error when it is not a transforms YAML.
int ReadGroundTruthRecords(std::vector<TransformRecord>* records) {
  return ReadTransformRecordsFile(
      "--ground_truth", FLAGS_ground_truth, records);
}

// handeye.yaml (the `records`), report.json, report.html and, with
// `with_pictures`, the report's pictures, written into --out_dir all or none;
// a usage error when they cannot be.
int WriteOutDir(const std::vector<TransformRecord>& records,
                const Report& report,
                bool with_pictures) {
  AtomicFileSet files;
  const std::filesystem::path dir(FLAGS_out_dir);
  files.Add((dir / "handeye.yaml").string(), TransformRecordsToYaml(records));
  files.Add((dir / "report.json").string(),
            ReportToJson(report, MaxReportRows()).dump(2) + "\n");
  files.Add((dir / "report.html").string(),
            ReportToHtml(report, FLAGS_out_dir, MaxReportRows()));
  if (with_pictures) {
    for (const ReportImage& image : report.images)
      files.Add((dir / image.path).string(), image.bytes);
  }
  std::string error;
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  return kExitSuccess;
}

// --mode=points: --columns and the registration options from the flags, each
// range checked with a message that names the flag, then Options::Check.
int MakePointsOptions(PairColumns* columns, registration::Options* options) {
  if (FLAGS_columns == "camera_first") {
    *columns = PairColumns::kSourceFirst;
  } else if (FLAGS_columns == "robot_first") {
    *columns = PairColumns::kTargetFirst;
  } else {
    return Fail(kExitUsageError,
                "--columns must be camera_first or robot_first, got '" +
                    FLAGS_columns + "'");
  }
  LossType loss;
  if (const int status = ParseLossFlag(&loss)) return status;

  // Range checks that name the flag (Options::Check would name the field).
  if (!ZeroOrInRange(FLAGS_loss_scale, 1e-9, 1e3)) {
    return Fail(kExitUsageError,
                "--loss_scale must be 0 (automatic) or between 1e-9 and 1000 "
                "metres, got " +
                    std::to_string(FLAGS_loss_scale));
  }
  if (!ZeroOrInRange(FLAGS_sigma_m, 1e-12, 1e3)) {
    return Fail(kExitUsageError,
                "--sigma_m must be 0 (estimate it) or between 1e-12 and 1000 "
                "metres, got " +
                    std::to_string(FLAGS_sigma_m));
  }
  if (!(FLAGS_outlier_sigma > 0.0 && FLAGS_outlier_sigma <= 1e6)) {
    return Fail(kExitUsageError,
                "--outlier_sigma must be a positive number of sigmas, got " +
                    std::to_string(FLAGS_outlier_sigma));
  }
  if (FLAGS_max_iterations < 1) {
    return Fail(kExitUsageError, "--max_iterations must be at least 1");
  }

  options->with_scale = FLAGS_with_scale;
  options->loss = loss;
  options->loss_scale_m = FLAGS_loss_scale;
  options->sigma_m = FLAGS_sigma_m;
  options->outlier_sigma = FLAGS_outlier_sigma;
  options->leave_one_out = FLAGS_leave_one_out;
  options->solve.max_iterations = FLAGS_max_iterations;
  options->solve.num_threads = ResolvedThreads(FLAGS_threads);
  options->solve.verbose = FLAGS_verbose;
  options->source_name = "camera";
  options->target_name = "robot";
  std::string error;
  if (!options->Check(&error))
    return Fail(kExitUsageError,
                error +
                    " (check --loss_scale, --sigma_m, --outlier_sigma, "
                    "--max_iterations, --threads)");
  return kExitSuccess;
}

// Before any work: every file named by a flag is one (--input, --robot_poses,
// --intrinsics, --ground_truth), --out_dir can take files, and none of
// --out_dir's files is an input (`images`: --images' files, when given).
int CheckFilesBeforeWork(const std::vector<std::string>& images) {
  std::vector<NamedPath> inputs = {{"--input", FLAGS_input},
                                   {"--robot_poses", FLAGS_robot_poses},
                                   {"--intrinsics", FLAGS_intrinsics},
                                   {"--bag", FLAGS_bag},
                                   {"--ground_truth", FLAGS_ground_truth}};
  if (const int status = CheckInputsExist(inputs)) return status;
  if (FLAGS_out_dir.empty()) return kExitSuccess;
  if (const int status = CheckOutDirWritable("--out_dir", FLAGS_out_dir))
    return status;
  for (const std::string& path : images) inputs.push_back({"--images", path});
  std::vector<NamedPath> outputs;
  for (const char* name : {"handeye.yaml", "report.json", "report.html"}) {
    outputs.push_back({std::string("--out_dir's ") + name,
                       (std::filesystem::path(FLAGS_out_dir) / name).string()});
  }
  const std::string clash = OutputClash(outputs, inputs);
  if (!clash.empty()) return Fail(kExitUsageError, clash);
  return kExitSuccess;
}

int RunPoints(const std::string& command_line);

int Run(int argc, char** argv) {
  const std::string command_line = CommandLineString(argc, argv);
  ParseAppCommandLine(kUsage, &argc, &argv);

  if (FLAGS_mode == "axxb" || FLAGS_mode == "axyb") {
    for (const char* flag :
         {"columns", "with_scale", "sigma_m", "invert", "leave_one_out"}) {
      if (!IsDefault(flag))
        return Fail(
            kExitUsageError,
            std::string("--") + flag + " applies to --mode=points only");
    }
    return RunPoses(command_line);
  }
  if (FLAGS_mode != "points") {
    return Fail(
        kExitUsageError,
        "--mode must be points, axxb or axyb, got '" + FLAGS_mode + "'");
  }
  for (const char* flag : {"setup",
                           "seed",
                           "sigma_rotation_deg",
                           "sigma_translation_m",
                           "min_pair_rotation_deg",
                           "folds",
                           "invert_robot",
                           "invert_camera",
                           "compare_opencv",
                           "images",
                           "intrinsics",
                           "board",
                           "robot_poses",
                           "bag",
                           "image_topic",
                           "camera_info_topic",
                           "base_frame",
                           "gripper_frame",
                           "still_tolerance_m",
                           "still_tolerance_deg",
                           "still_window_s"}) {
    if (!IsDefault(flag))
      return Fail(
          kExitUsageError,
          std::string("--") + flag + " applies to --mode=axxb|axyb only");
  }
  if (FLAGS_input.empty())
    return Fail(kExitUsageError,
                "--input is required (a calibration.txt file)");
  return RunPoints(command_line);
}

// --mode=points: read the point pairs, register, write, print.
int RunPoints(const std::string& command_line) {
  PairColumns columns = PairColumns::kSourceFirst;  // set from --columns
  registration::Options options;
  if (const int status = MakePointsOptions(&columns, &options)) return status;
  if (const int status = CheckFilesBeforeWork({})) return status;
  std::optional<Rigid3> truth;
  if (!FLAGS_ground_truth.empty()) {
    std::vector<TransformRecord> records;
    if (const int status = ReadGroundTruthRecords(&records)) return status;
    for (const TransformRecord& r : records) {
      if (r.name == "robot_from_camera") truth = r.transform;
    }
    if (!truth)
      return Fail(kExitDataError,
                  FLAGS_ground_truth + ": no robot_from_camera in it");
  }

  PointPairs pairs;
  ParseError parse_error;
  if (!ReadPointPairs(FLAGS_input, columns, &pairs, &parse_error)) {
    return FailOnFile(FLAGS_input, parse_error.ToString());
  }
  const registration::Result result = registration::Register(pairs, options);
  if (!result.ok) {
    return Fail(kExitDataError,
                FLAGS_input + ": cannot calibrate: " + result.message);
  }

  registration::ReportOptions report_options;
  report_options.source_frame = "camera";
  report_options.target_frame = "robot";
  report_options.invert = FLAGS_invert;
  report_options.truth = truth;
  report_options.title = "calib_handeye --mode=points";
  report_options.command_line = command_line;
  report_options.inputs = {
      {"input", FLAGS_input},
      {"columns", FLAGS_columns},
      {"pairs", std::to_string(pairs.size())},
      {"with_scale", FLAGS_with_scale ? "true" : "false"},
      {"loss", FLAGS_loss},
      {"loss_scale_m",
       FLAGS_loss_scale > 0 ? std::to_string(FLAGS_loss_scale) : "auto"},
      {"sigma_m",
       FLAGS_sigma_m > 0 ? std::to_string(FLAGS_sigma_m) : "estimated"},
      {"outlier_sigma", std::to_string(FLAGS_outlier_sigma)},
      {"invert", FLAGS_invert ? "true" : "false"}};
  if (!FLAGS_ground_truth.empty())
    report_options.inputs.push_back({"ground_truth", FLAGS_ground_truth});
  const Report report = registration::MakeReport(pairs, result, report_options);
  const registration::PresentedTransform refined =
      registration::PresentRefined(result, report_options);
  const registration::PresentedTransform closed =
      registration::PresentClosedForm(result, report_options);

  // Files first, so that a failure to write is reported before anything is
  // printed as done.
  if (!FLAGS_out_dir.empty()) {
    TransformRecord closed_record = closed.record;
    closed_record.name += "_closed_form";
    if (const int status = WriteOutDir(
            {refined.record, closed_record}, report, /*with_pictures=*/false))
      return status;
  }

  std::cout << FormatMatrixNumpy(refined.matrix, 8) << "\n";
  std::cout << refined.direction << "\n\n";
  std::cout << ReportToText(report, MaxTextRows());
  if (!FLAGS_out_dir.empty()) {
    std::cout << "\nwrote " << FLAGS_out_dir
              << "/handeye.yaml, report.json, report.html\n";
  }
  return kExitSuccess;
}

// Reads --images, --intrinsics, --board and --robot_poses and makes the
// stations of the images (handeye::ImageStationsFromImages: board detection,
// PnP, the chessboard's corner order). `paths` are --images' files
// (ListImages). Returns an exit status.
int ReadImageStations(const std::vector<std::string>& paths,
                      ImageStations* out) {
  std::string error;
  if (!ReadCameraFile("--intrinsics", FLAGS_intrinsics, &out->camera, &error))
    return FailOnFile(FLAGS_intrinsics, error);
  BoardSpec board;
  if (!ParseBoardSpec(FLAGS_board, &board, &error))
    return Fail(kExitUsageError, "--board: " + error);
  StationPoses robot;
  ParseError parse_error;
  if (!ReadRobotPoses(FLAGS_robot_poses, &robot, &parse_error))
    return FailOnFile(FLAGS_robot_poses, parse_error.ToString());
  if (robot.size() != static_cast<int>(paths.size()))
    return Fail(kExitDataError,
                FLAGS_robot_poses + ": " + std::to_string(robot.size()) +
                    " robot poses for " + std::to_string(paths.size()) +
                    " images in --images (one pose per image, in the images' "
                    "sorted order)");
  const handeye::ImageStationsOptions options;
  out->stations = handeye::ImageStationsFromImages(
      paths, board, out->camera, robot, options);
  const handeye::ImageStations& stations = out->stations;
  switch (stations.failure) {
    case handeye::ImageStationsFailure::kNone:
      return kExitSuccess;
    case handeye::ImageStationsFailure::kUnreadableImage:
      return Fail(kExitDataError, stations.message);
    case handeye::ImageStationsFailure::kImageSizeMismatch:
      return Fail(kExitDataError,
                  stations.failed_image + ": image is " +
                      std::to_string(stations.failed_image_size.x()) + "x" +
                      std::to_string(stations.failed_image_size.y()) +
                      " but --intrinsics is for " +
                      std::to_string(out->camera.image_size.x()) + "x" +
                      std::to_string(out->camera.image_size.y()));
    case handeye::ImageStationsFailure::kBoardNotInFirstImages:
      return Fail(kExitDataError,
                  FLAGS_images + ": the board --board=" + FLAGS_board +
                      " was found in none of the first " +
                      std::to_string(options.max_leading_misses) + " of " +
                      std::to_string(stations.num_images) +
                      " images (first: " + stations.skipped[0] +
                      "); check --board (inner corners COLSxROWS)");
    case handeye::ImageStationsFailure::kTooFewStations:
      return Fail(kExitDataError, FLAGS_images + ": " + stations.message);
  }
  return Fail(kExitDataError, stations.message);
}

// --bag: the still stations of the bag (apps/handeye_bag_input.h) from the
// flags. Returns an exit status.
int ReadBagInput(ImageStations* out) {
  BagStationsRequest request;
  request.bag_path = FLAGS_bag;
  request.image_topic = FLAGS_image_topic;
  request.camera_info_topic = FLAGS_camera_info_topic;
  request.intrinsics_path = FLAGS_intrinsics;
  request.base_frame = FLAGS_base_frame;
  request.gripper_frame = FLAGS_gripper_frame;
  request.board_text = FLAGS_board;
  std::string error;
  if (!ParseBoardSpec(FLAGS_board, &request.board, &error))
    return Fail(kExitUsageError, "--board: " + error);
  request.still.tolerance_m = FLAGS_still_tolerance_m;
  request.still.tolerance_deg = FLAGS_still_tolerance_deg;
  request.still.window_s = FLAGS_still_window_s;
  return ReadBagStations(request, out);
}

void AddCornerReport(const handeye::ImageStations& stations,
                     const handeye::CornerRefinement& corners,
                     Report* report) {
  report->notes.push_back(
      std::string(FLAGS_bag.empty() ? "--images" : "--bag") +
      ": the camera poses are PnP of the detected corners; the "
      "refined result minimizes the corners' reprojection error through the "
      "robot chain (intrinsics held, robot poses taken as exact). " +
      std::to_string(corners.num_outlier_corners) + " of " +
      std::to_string(corners.num_corners) + " corners flagged; corner sigma " +
      FormatFixed(corners.sigma_px, 3) + " px. " +
      std::to_string(stations.num_flipped) +
      " stations had their chessboard corner order reversed to agree with the "
      "robot motion.");
  report->metrics.push_back({"corner_sigma_px",
                             corners.sigma_px,
                             "px",
                             "1-sigma per axis of a corner's reprojection "
                             "error through the chain (inliers)"});
  report->metrics.push_back({"corner_rms_px",
                             corners.rms_px,
                             "px",
                             "RMS per axis of the inlier corners' "
                             "reprojection error"});
  report->metrics.push_back({"num_outlier_corners",
                             static_cast<double>(corners.num_outlier_corners),
                             "",
                             "corners flagged as outliers"});
  for (const std::string& s : stations.skipped)
    report->warnings.push_back("image skipped: " + s);
  for (ReportTable& table : report->tables) {
    if (table.name != "stations") continue;
    table.columns.push_back("corner_rms_px");
    table.columns.push_back("outlier_corners");
    for (size_t i = 0; i < table.values.size(); ++i) {
      table.values[i].push_back(corners.station_rms_px[i]);
      table.values[i].push_back(corners.station_outlier_corners[i]);
    }
  }
}

// The flags that only --bag reads.
constexpr const char* kBagOnlyFlags[] = {"image_topic",
                                         "camera_info_topic",
                                         "base_frame",
                                         "gripper_frame",
                                         "still_tolerance_m",
                                         "still_tolerance_deg",
                                         "still_window_s"};

// --bag: calib built with ROS, none of the other inputs, the topics, frames,
// board and camera given, the still rule's values positive.
int CheckBagFlags() {
  if (!BagSupportBuiltIn())
    return Fail(kExitUsageError,
                "--bag: this calib was built without ROS 1, so it cannot read "
                "bags (docs/ros.md)");
  for (const char* flag : {"input", "images", "robot_poses"}) {
    if (!IsDefault(flag))
      return Fail(kExitUsageError,
                  std::string("give --bag or --") + flag +
                      ", not both (--bag has the robot poses in its tf)");
  }
  for (const auto& [flag, value] :
       {std::pair<const char*, std::string>{"image_topic", FLAGS_image_topic},
        {"base_frame", FLAGS_base_frame},
        {"gripper_frame", FLAGS_gripper_frame},
        {"board", FLAGS_board}}) {
    if (value.empty())
      return Fail(kExitUsageError, std::string("--bag needs --") + flag);
  }
  if (FLAGS_camera_info_topic.empty() == FLAGS_intrinsics.empty())
    return Fail(kExitUsageError,
                "--bag needs one of --camera_info_topic and --intrinsics");
  for (const auto& [flag, value] :
       {std::pair<const char*, double>{"still_tolerance_m",
                                       FLAGS_still_tolerance_m},
        {"still_tolerance_deg", FLAGS_still_tolerance_deg},
        {"still_window_s", FLAGS_still_window_s}}) {
    if (!(std::isfinite(value) && value > 0))
      return Fail(kExitUsageError,
                  std::string("--") + flag + " must be positive, got " +
                      std::to_string(value));
  }
  return kExitSuccess;
}

// --mode=axxb|axyb: --setup, and --input (a poses file), --images with
// --intrinsics, --board and --robot_poses, or --bag with its flags: one of
// them.
int CheckPosesInputFlags(bool from_images, bool from_bag) {
  if (from_bag) return CheckBagFlags();
  for (const char* flag : kBagOnlyFlags) {
    if (!IsDefault(flag))
      return Fail(kExitUsageError,
                  std::string("--") + flag + " goes with --bag");
  }
  if (from_images) {
    if (!FLAGS_input.empty())
      return Fail(kExitUsageError,
                  "give --input (a poses file) or --images, not both");
    for (const auto& [flag, value] :
         {std::pair<const char*, std::string>{"intrinsics", FLAGS_intrinsics},
          {"board", FLAGS_board},
          {"robot_poses", FLAGS_robot_poses}}) {
      if (value.empty())
        return Fail(kExitUsageError, std::string("--images needs --") + flag);
    }
  } else {
    if (FLAGS_input.empty())
      return Fail(kExitUsageError,
                  "--input is required (a poses file: docs/formats.md), or "
                  "--images with --intrinsics, --board and --robot_poses");
    for (const char* flag : {"intrinsics", "board", "robot_poses"}) {
      if (!IsDefault(flag))
        return Fail(kExitUsageError,
                    std::string("--") + flag + " goes with --images");
    }
  }
  return kExitSuccess;
}

// The hand-eye options from the flags, each range checked with a message that
// names the flag, then Options::Check.
int MakePosesOptions(HandEyeSetup setup, handeye::Options* options) {
  LossType loss;
  if (const int status = ParseLossFlag(&loss)) return status;
  if (!ZeroOrInRange(FLAGS_loss_scale, 0.1, 1e3))
    return Fail(kExitUsageError,
                "--loss_scale must be 0 (automatic: 3) or between 0.1 and 1000 "
                "sigmas of the station residual, got " +
                    std::to_string(FLAGS_loss_scale));
  if (!ZeroOrInRange(FLAGS_sigma_rotation_deg, 1e-9, 90))
    return Fail(kExitUsageError,
                "--sigma_rotation_deg must be 0 (estimate it) or between 1e-9 "
                "and 90 degrees, got " +
                    std::to_string(FLAGS_sigma_rotation_deg));
  if (!ZeroOrInRange(FLAGS_sigma_translation_m, 1e-12, 1e3))
    return Fail(kExitUsageError,
                "--sigma_translation_m must be 0 (estimate it) or between "
                "1e-12 and 1000 metres, got " +
                    std::to_string(FLAGS_sigma_translation_m));
  if ((FLAGS_sigma_rotation_deg > 0) != (FLAGS_sigma_translation_m > 0))
    return Fail(kExitUsageError,
                "--sigma_rotation_deg and --sigma_translation_m go together: "
                "give both or neither");
  const double outlier_sigma =
      IsDefault("outlier_sigma") ? 5.0 : FLAGS_outlier_sigma;
  if (!(outlier_sigma > 0.0 && outlier_sigma <= 1e6))
    return Fail(kExitUsageError,
                "--outlier_sigma must be a positive number of sigmas, got " +
                    std::to_string(outlier_sigma));
  if (!(FLAGS_min_pair_rotation_deg >= 0 && FLAGS_min_pair_rotation_deg < 90))
    return Fail(kExitUsageError,
                "--min_pair_rotation_deg must be in [0, 90), got " +
                    std::to_string(FLAGS_min_pair_rotation_deg));
  if (FLAGS_folds < 0 || FLAGS_folds == 1)
    return Fail(kExitUsageError, "--folds must be 0 (none) or at least 2");
  if (FLAGS_max_iterations < 1)
    return Fail(kExitUsageError, "--max_iterations must be at least 1");

  options->setup = setup;
  options->mode =
      FLAGS_mode == "axyb" ? handeye::Mode::kAxyb : handeye::Mode::kAxxb;
  options->seed = FLAGS_seed;
  options->pairs.min_rotation_deg = FLAGS_min_pair_rotation_deg;
  options->loss = loss;
  options->loss_scale = FLAGS_loss_scale;
  options->sigma_rotation_deg = FLAGS_sigma_rotation_deg;
  options->sigma_translation_m = FLAGS_sigma_translation_m;
  options->outlier_sigma = outlier_sigma;
  options->folds = FLAGS_folds;
  options->solve.max_iterations = FLAGS_max_iterations;
  options->solve.num_threads = ResolvedThreads(FLAGS_threads);
  options->solve.verbose = FLAGS_verbose;
  std::string error;
  if (!options->Check(&error))
    return Fail(kExitUsageError,
                error + " (check --seed for --mode=" + FLAGS_mode + ")");
  return kExitSuccess;
}

// --ground_truth's two unknowns of `setup` (handeye::UnknownNames), when
// given; a data error when either is missing.
int ReadPosesGroundTruth(HandEyeSetup setup,
                         std::optional<Rigid3>* truth_x,
                         std::optional<Rigid3>* truth_y) {
  if (FLAGS_ground_truth.empty()) return kExitSuccess;
  const auto names = handeye::UnknownNames(setup);
  std::vector<TransformRecord> records;
  if (const int status = ReadGroundTruthRecords(&records)) return status;
  for (const TransformRecord& r : records) {
    if (r.name == names.first) *truth_x = r.transform;
    if (r.name == names.second) *truth_y = r.transform;
  }
  if (!*truth_x || !*truth_y)
    return Fail(kExitDataError,
                FLAGS_ground_truth + ": needs both " + names.first + " and " +
                    names.second + " (--setup=" + FLAGS_setup + ")");
  return kExitSuccess;
}

// The stations (from the images, or --input), each with a robot and a camera
// pose; a data error when the file cannot be parsed or has robot poses only.
int ReadPoses(bool from_images,
              const ImageStations& image_stations,
              StationPoses* poses) {
  ParseError parse_error;
  if (from_images) {
    *poses = image_stations.stations.poses;
  } else if (!ReadStationPoses(FLAGS_input, poses, &parse_error)) {
    return FailOnFile(FLAGS_input, parse_error.ToString());
  }
  if (poses->camera_from_target.size() != poses->base_from_gripper.size())
    return Fail(kExitDataError,
                FLAGS_input + ": has no camera poses (robot poses only)");
  return kExitSuccess;
}

// --images: the strongest estimate, the corners through the chain from the
// poses' refined result. result->refined becomes the corners' estimate (the
// poses' one goes to *pose_refined), a station is an outlier when most of its
// corners are, and the corner solver runs join result's. A data error when
// the corner refinement fails.
int RefineThroughCorners(HandEyeSetup setup,
                         const std::vector<Rigid3>& a,
                         const std::vector<Rigid3>& b,
                         const ImageStations& image_stations,
                         const handeye::Options& options,
                         handeye::Result* result,
                         handeye::CornerRefinement* corners,
                         handeye::Estimate* pose_refined) {
  handeye::CornerOptions corner_options;
  corner_options.loss = options.loss;
  corner_options.solve = options.solve;
  // Every station: a pose from PnP is noisier about some axes than others,
  // so the poses step may flag good stations; the corners decide here.
  const std::vector<bool> use(a.size(), true);
  *corners = handeye::RefineWithCorners(setup,
                                        a,
                                        b,
                                        image_stations.stations.corners,
                                        image_stations.camera,
                                        result->refined,
                                        use,
                                        corner_options);
  if (!corners->ok)
    return Fail(kExitDataError,
                (FLAGS_bag.empty() ? FLAGS_images : FLAGS_bag) +
                    ": cannot calibrate: " + corners->message);
  // A station is an outlier when most of its corners are.
  result->num_outliers = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    result->is_outlier[i] =
        2 * corners->station_outlier_corners[i] >
        static_cast<int>(image_stations.stations.corners[i].pixels.size());
    result->num_outliers += result->is_outlier[i];
  }
  *pose_refined = result->refined;
  pose_refined->name = "refined (camera poses)";
  result->refined = corners->refined;
  result->refined.name = "refined";
  for (const auto& run : corners->solver_runs)
    result->solver_runs.push_back(run);
  return kExitSuccess;
}

// The report's truth, OpenCV's closed forms (--compare_opencv), title,
// command line and inputs; with --images also the poses' estimate.
handeye::ReportOptions MakePosesReportOptions(
    const std::string& command_line,
    bool from_images,
    int num_stations,
    const handeye::Options& options,
    const std::vector<Rigid3>& a,
    const std::vector<Rigid3>& b,
    const std::optional<Rigid3>& truth_x,
    const std::optional<Rigid3>& truth_y,
    const handeye::Estimate& pose_refined) {
  handeye::ReportOptions report_options;
  report_options.truth_x = truth_x;
  report_options.truth_y = truth_y;
  if (FLAGS_compare_opencv)
    report_options.others = handeye::OpenCvHandEye(options.setup, a, b);
  report_options.title = "calib_handeye --mode=" + FLAGS_mode;
  report_options.command_line = command_line;
  report_options.inputs = {
      {"input", from_images ? std::string("(board images)") : FLAGS_input},
      {"stations", std::to_string(num_stations)},
      {"setup", FLAGS_setup},
      {"seed", FLAGS_seed},
      {"loss", FLAGS_loss},
      {"loss_scale_sigmas",
       FLAGS_loss_scale > 0 ? std::to_string(FLAGS_loss_scale) : "auto (3)"},
      {"sigma_rotation_deg",
       FLAGS_sigma_rotation_deg > 0 ? std::to_string(FLAGS_sigma_rotation_deg)
                                    : "estimated"},
      {"sigma_translation_m",
       FLAGS_sigma_translation_m > 0 ? std::to_string(FLAGS_sigma_translation_m)
                                     : "estimated"},
      {"outlier_sigma", std::to_string(options.outlier_sigma)},
      {"invert_robot", FLAGS_invert_robot ? "true" : "false"},
      {"invert_camera", FLAGS_invert_camera ? "true" : "false"}};
  if (!FLAGS_ground_truth.empty())
    report_options.inputs.push_back({"ground_truth", FLAGS_ground_truth});
  if (from_images) {
    report_options.others.push_back(pose_refined);
    if (FLAGS_bag.empty()) {
      report_options.inputs.push_back({"images", FLAGS_images});
      report_options.inputs.push_back({"robot_poses", FLAGS_robot_poses});
    } else {
      report_options.inputs.push_back({"bag", FLAGS_bag});
      report_options.inputs.push_back({"image_topic", FLAGS_image_topic});
      if (!FLAGS_camera_info_topic.empty())
        report_options.inputs.push_back(
            {"camera_info_topic", FLAGS_camera_info_topic});
      report_options.inputs.push_back({"base_frame", FLAGS_base_frame});
      report_options.inputs.push_back({"gripper_frame", FLAGS_gripper_frame});
      report_options.inputs.push_back(
          {"still_tolerance_m", std::to_string(FLAGS_still_tolerance_m)});
      report_options.inputs.push_back(
          {"still_tolerance_deg", std::to_string(FLAGS_still_tolerance_deg)});
      report_options.inputs.push_back(
          {"still_window_s", std::to_string(FLAGS_still_window_s)});
    }
    if (!FLAGS_intrinsics.empty())
      report_options.inputs.push_back({"intrinsics", FLAGS_intrinsics});
    report_options.inputs.push_back({"board", FLAGS_board});
  }
  return report_options;
}

// --out_dir: the refined unknowns and the kept closed form's (suffixed
// "_closed_form") in handeye.yaml, with the report and its pictures.
int WritePosesOutputs(const handeye::Result& result,
                      const std::vector<handeye::PresentedPose>& refined,
                      const Report& report) {
  std::vector<TransformRecord> records;
  for (const auto& p : refined) records.push_back(p.record);
  if (result.kept_seed >= 0) {
    const handeye::Estimate& kept = result.seeds[result.kept_seed];
    for (auto p : handeye::PresentPoses(result, kept)) {
      p.record.name += "_closed_form";
      p.record.description += " (closed form " + kept.name + ")";
      records.push_back(p.record);
    }
  }
  return WriteOutDir(records, report, /*with_pictures=*/true);
}

// --mode=axxb|axyb: check the flags, read the stations (poses file or board
// images), calibrate, refine through the corners (images), write, print.
int RunPoses(const std::string& command_line) {
  const std::optional<HandEyeSetup> setup = HandEyeSetupFromName(FLAGS_setup);
  if (!setup)
    return Fail(kExitUsageError,
                "--setup must be eye_in_hand or eye_to_hand, got '" +
                    FLAGS_setup + "'");
  const bool from_bag = !FLAGS_bag.empty();
  if (const int status = CheckPosesInputFlags(!FLAGS_images.empty(), from_bag))
    return status;
  // From here on the bag's images are images too.
  const bool from_images = !FLAGS_images.empty() || from_bag;
  handeye::Options options;
  if (const int status = MakePosesOptions(*setup, &options)) return status;
  const std::string& input_file = from_bag      ? FLAGS_bag
                                  : from_images ? FLAGS_robot_poses
                                                : FLAGS_input;
  std::vector<std::string> images;
  if (!FLAGS_images.empty()) {
    // As calib_camera's --images: a folder (or file) that does not exist is
    // bad usage (2), one without images is data (1).
    std::error_code ec;
    if (FLAGS_images.find_first_of("*?[") == std::string::npos &&
        !std::filesystem::exists(FLAGS_images, ec))
      return Fail(kExitUsageError,
                  "--images: '" + FLAGS_images + "' does not exist");
    std::string error;
    if (!ListImages(FLAGS_images, &images, &error))
      return Fail(kExitDataError, error);
  }
  if (const int status = CheckFilesBeforeWork(images)) return status;
  ImageStations image_stations;
  if (from_bag) {
    if (const int status = ReadBagInput(&image_stations)) return status;
  } else if (from_images) {
    const int status = ReadImageStations(images, &image_stations);
    if (status != kExitSuccess) return status;
  }
  std::optional<Rigid3> truth_x, truth_y;
  if (const int status = ReadPosesGroundTruth(*setup, &truth_x, &truth_y))
    return status;
  StationPoses poses;
  if (const int status = ReadPoses(from_images, image_stations, &poses))
    return status;
  std::vector<Rigid3> a = poses.base_from_gripper;
  std::vector<Rigid3> b = poses.camera_from_target;
  if (FLAGS_invert_robot)
    for (Rigid3& p : a) p = p.Inverse();
  if (FLAGS_invert_camera)
    for (Rigid3& p : b) p = p.Inverse();

  // Up-front evidence, before the solve: motion angles that disagree between
  // robot and camera, motions too long for a rig (docs/handeye.md).
  const handeye::Consistency consistency =
      handeye::CheckConsistency(*setup, a, b);
  if (consistency.inputs_disagree)
    return Fail(kExitDataError,
                input_file + ": " + handeye::ConsistencyFailure(consistency));
  handeye::Result result = handeye::Calibrate(a, b, options);
  if (!result.ok)
    return Fail(kExitDataError,
                input_file + ": cannot calibrate: " + result.message);
  handeye::CornerRefinement corners;
  handeye::Estimate pose_refined;
  if (from_images) {
    if (const int status = RefineThroughCorners(*setup,
                                                a,
                                                b,
                                                image_stations,
                                                options,
                                                &result,
                                                &corners,
                                                &pose_refined))
      return status;
  }

  const handeye::ReportOptions report_options =
      MakePosesReportOptions(command_line,
                             from_images,
                             poses.size(),
                             options,
                             a,
                             b,
                             truth_x,
                             truth_y,
                             pose_refined);
  Report report = handeye::MakeReport(poses, result, report_options);
  for (std::string& w : handeye::ConsistencyWarnings(consistency, poses))
    report.warnings.push_back(std::move(w));
  report.metrics.push_back({"motion_angle_noise_deg",
                            consistency.noise_deg,
                            "deg",
                            "robust sigma of angle(A_ij) - angle(B_ij) over "
                            "the motion pairs (consistency check)"});
  report.metrics.push_back({"median_motion_angle_difference_deg",
                            consistency.median_abs_angle_diff_deg,
                            "deg",
                            "median |angle(A_ij) - angle(B_ij)|; above 5 deg "
                            "the inputs do not belong together"});
  if (from_images) AddCornerReport(image_stations.stations, corners, &report);
  if (from_bag) AddBagStationsReport(image_stations, &report);
  const std::vector<handeye::PresentedPose> refined =
      handeye::PresentPoses(result, result.refined);
  if (!FLAGS_out_dir.empty()) {
    if (const int status = WritePosesOutputs(result, refined, report))
      return status;
  }

  for (const auto& p : refined) {
    std::cout << FormatMatrixNumpy(p.matrix, 8) << "\n";
    std::cout << p.direction << "\n\n";
  }
  std::cout << ReportToText(report, MaxTextRows());
  if (!FLAGS_out_dir.empty()) {
    std::cout << "\nwrote " << FLAGS_out_dir
              << "/handeye.yaml, report.json, report.html and the pictures\n";
  }
  return kExitSuccess;
}
}  // namespace
}  // namespace calib

int main(int argc, char** argv) { return calib::Run(argc, argv); }
