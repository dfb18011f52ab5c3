// calib_handeye: hand-eye calibration. --mode=points: a fixed camera's
// robot_from_camera from point pairs seen in both frames (calibration.txt).
// docs/handeye.md is the manual.
#include "apps/app_util.h"
#include "core/io/atomic_file.h"
#include "core/io/point_pairs_io.h"
#include "core/io/transform_yaml.h"
#include "core/optim/loss.h"
#include "core/report/report_writers.h"
#include "problems/registration/registration.h"
#include "problems/registration/registration_report.h"

#include <gflags/gflags.h>

#include <filesystem>
#include <iostream>
#include <sstream>

DEFINE_string(mode,
              "points",
              "points: robot_from_camera from point pairs (calibration.txt). "
              "The pose modes "
              "axxb/axyb are not available yet.");
DEFINE_string(
    input,
    "",
    "calibration.txt: one pair per line, x_cam y_cam z_cam x_robot y_robot "
    "z_robot in metres (docs/formats.md). Required.");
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
    "Robust loss of each pair's 3-D residual: "
    "none|huber|cauchy|soft_l1|tukey|arctan. "
    "cauchy keeps the result within its noise with 10-20 % gross outliers.");
DEFINE_double(loss_scale,
              0.0,
              "Where the loss stops being quadratic, in metres; 0 = 3 x the "
              "estimated point sigma.");
DEFINE_double(sigma_m,
              0.0,
              "Known 1-sigma per coordinate of a pair's residual (m); 0 = "
              "estimate it from the data.");
DEFINE_double(outlier_sigma,
              4.0,
              "A pair is an outlier when its error exceeds this many point "
              "sigmas (4: 0.1 % false "
              "alarms on Gaussian noise).");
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
              "error against it.");
DEFINE_bool(leave_one_out,
            true,
            "Compute the leave-one-out prediction error of every pair.");
DEFINE_int32(max_iterations, 100, "Ceres iterations at most.");
DEFINE_int32(threads, 1, "Threads for the Ceres refinement.");
DEFINE_bool(verbose, false, "Print Ceres' iteration log.");

namespace calib {
namespace {

constexpr char kUsage[] =
    "calib_handeye --mode=points --input=calibration.txt [--out_dir=DIR]\n"
    "Hand-eye calibration of a fixed camera from point pairs: prints the 4x4 "
    "robot_from_camera\n"
    "(p_in_robot = robot_from_camera * p_in_camera), the closed form and the "
    "robust refinement\n"
    "side by side with 1-sigma, the error of every pair and the outliers by "
    "line.";

int Run(int argc, char** argv) {
  const std::string command_line = CommandLineString(argc, argv);
  ParseAppCommandLine(kUsage, &argc, &argv);

  if (FLAGS_mode != "points") {
    if (FLAGS_mode == "axxb" || FLAGS_mode == "axyb") {
      return Fail(kExitUsageError,
                  "--mode=" + FLAGS_mode +
                      " is not available in this version; use --mode=points");
    }
    return Fail(kExitUsageError,
                "--mode must be points, got '" + FLAGS_mode + "'");
  }
  if (FLAGS_input.empty())
    return Fail(kExitUsageError,
                "--input is required (a calibration.txt file)");
  PairColumns columns;
  if (FLAGS_columns == "camera_first") {
    columns = PairColumns::kSourceFirst;
  } else if (FLAGS_columns == "robot_first") {
    columns = PairColumns::kTargetFirst;
  } else {
    return Fail(kExitUsageError,
                "--columns must be camera_first or robot_first, got '" +
                    FLAGS_columns + "'");
  }
  const std::optional<LossType> loss = LossTypeFromName(FLAGS_loss);
  if (!loss)
    return Fail(kExitUsageError,
                "--loss must be one of " + LossTypeNames() + ", got '" +
                    FLAGS_loss + "'");

  // Range checks that name the flag (Options::Check would name the field).
  const auto in_range = [](double v, double lo, double hi) {
    return v == 0.0 || (v >= lo && v <= hi);
  };
  if (!in_range(FLAGS_loss_scale, 1e-9, 1e3)) {
    return Fail(kExitUsageError,
                "--loss_scale must be 0 (automatic) or between 1e-9 and 1000 "
                "metres, got " +
                    std::to_string(FLAGS_loss_scale));
  }
  if (!in_range(FLAGS_sigma_m, 1e-12, 1e3)) {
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
  if (FLAGS_threads < 1) {
    return Fail(kExitUsageError, "--threads must be at least 1");
  }

  registration::Options options;
  options.with_scale = FLAGS_with_scale;
  options.loss = *loss;
  options.loss_scale_m = FLAGS_loss_scale;
  options.sigma_m = FLAGS_sigma_m;
  options.outlier_sigma = FLAGS_outlier_sigma;
  options.leave_one_out = FLAGS_leave_one_out;
  options.solve.max_iterations = FLAGS_max_iterations;
  options.solve.num_threads = FLAGS_threads;
  options.solve.verbose = FLAGS_verbose;
  options.source_name = "camera";
  options.target_name = "robot";
  std::string error;
  if (!options.Check(&error))
    return Fail(kExitUsageError,
                error +
                    " (check --loss_scale, --sigma_m, --outlier_sigma, "
                    "--max_iterations, --threads)");

  std::error_code ec;
  if (!std::filesystem::is_regular_file(FLAGS_input, ec)) {
    return Fail(
        kExitUsageError,
        "--input: " + FLAGS_input +
            (std::filesystem::exists(FLAGS_input, ec) ? " is not a regular file"
                                                      : " does not exist"));
  }
  std::optional<Rigid3> truth;
  if (!FLAGS_ground_truth.empty()) {
    std::string yaml;
    std::vector<TransformRecord> records;
    if (!ReadTextFile(FLAGS_ground_truth, &yaml, &error))
      return Fail(kExitUsageError, "--ground_truth: " + error);
    if (!TransformRecordsFromYaml(yaml, FLAGS_ground_truth, &records, &error))
      return Fail(kExitDataError, error);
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
    return Fail(kExitDataError, parse_error.ToString());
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
    AtomicFileSet files;
    const std::filesystem::path dir(FLAGS_out_dir);
    files.Add((dir / "handeye.yaml").string(),
              TransformRecordsToYaml({refined.record, closed_record}));
    files.Add((dir / "report.json").string(),
              ReportToJson(report).dump(2) + "\n");
    files.Add((dir / "report.html").string(),
              ReportToHtml(report, FLAGS_out_dir));
    if (!files.Commit(&error))
      return Fail(kExitUsageError, "--out_dir: " + error);
  }

  std::cout << FormatMatrixNumpy(refined.matrix, 8) << "\n";
  std::cout << refined.direction << "\n\n";
  std::cout << ReportToText(report);
  if (!FLAGS_out_dir.empty()) {
    std::cout << "\nwrote " << FLAGS_out_dir
              << "/handeye.yaml, report.json, report.html\n";
  }
  return kExitSuccess;
}

}  // namespace
}  // namespace calib

int main(int argc, char** argv) { return calib::Run(argc, argv); }
