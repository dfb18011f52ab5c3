// calib_register: target_from_source between two point clouds, by ICP when the
// correspondences are not known (--correspondences=nearest), or by the closed
// form and robust refinement of calib_handeye's points mode when point i of
// one cloud is point i of the other (--correspondences=known).
// docs/register.md is the manual.
#include "apps/app_util.h"
#include "apps/report_flags.h"
#include "core/io/atomic_file.h"
#include "core/io/point_cloud_io.h"
#include "core/io/text_parsing.h"
#include "core/io/transform_yaml.h"
#include "core/io/yaml_text.h"
#include "core/optim/loss.h"
#include "core/report/report_writers.h"
#include "problems/registration/icp.h"
#include "problems/registration/icp_report.h"
#include "problems/registration/registration.h"
#include "problems/registration/registration_report.h"

#include <gflags/gflags.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

DEFINE_string(source,
              "",
              "The cloud to move: PLY (ASCII or binary little-endian), XYZ "
              "text (x y z [nx ny nz] per line) or CSV. Required.");
DEFINE_string(target, "", "The cloud to align to (same formats). Required.");
DEFINE_string(format,
              "auto",
              "auto (by extension, then content), ply, xyz or csv; applies to "
              "both clouds.");
DEFINE_string(correspondences,
              "nearest",
              "nearest: ICP (correspondences unknown). known: point i of "
              "--source is point i of --target (same point count): the "
              "closed form and robust refinement of calib_handeye's points "
              "mode.");
DEFINE_string(metric,
              "point_to_plane",
              "ICP residual: point_to_plane (target normals, estimated when "
              "the file has none) or point_to_point. The final refinement is "
              "point-to-plane either way.");
DEFINE_string(step,
              "closed_form",
              "How each ICP iteration solves: closed_form (Arun/Umeyama for "
              "point_to_point, a linearised 6x6 solve with robust weights for "
              "point_to_plane) or ceres (a robust Ceres solve).");
DEFINE_string(init,
              "",
              "Initial target_from_source: a file or the text itself, either "
              "a 4x4 matrix (16 numbers, row by row) or x,y,z,qx,qy,qz,qw. "
              "Empty: the best of the centroid and principal-axes "
              "alignments.");
DEFINE_int32(max_iterations, 60, "ICP iterations at most.");
DEFINE_double(max_distance,
              0.0,
              "Correspondence cut-off at the start (m); 0: 10 % of the "
              "target's bounding-box diagonal.");
DEFINE_double(final_max_distance,
              0.0,
              "The cut-off never shrinks below this (m); 0: 3 times the "
              "target's median point spacing (or the voxel size).");
DEFINE_double(shrink_sigmas,
              4.0,
              "The cut-off shrinks towards this many robust sigmas of the "
              "distances; 0: a fixed cut-off.");
DEFINE_double(overlap,
              1.0,
              "Fraction of the source that overlaps the target, in (0, 1]: "
              "each iteration keeps only the best that fraction of the "
              "correspondences (trimmed ICP).");
DEFINE_double(voxel_size,
              0.0,
              "Voxel down-sampling (m); 0: automatic (clouds above 50k points "
              "are brought to about 50k); -1: never.");
DEFINE_int32(normal_neighbors,
             12,
             "Neighbours used to estimate the target normals when the file "
             "has none.");
DEFINE_int32(threads,
             0,
             "Threads of the nearest-neighbour search and the "
             "refinement; " CALIB_THREADS_HELP);
DEFINE_double(relative_rmse,
              1e-5,
              "Stop when the RMSE changes by less than this fraction.");
DEFINE_double(rotation_tolerance_deg,
              6e-5,
              "Stop when an iteration rotates by less than this (deg) and "
              "moves by less than --translation_tolerance.");
DEFINE_double(translation_tolerance, 1e-6, "See --rotation_tolerance_deg (m).");
DEFINE_string(loss,
              "cauchy",
              "Robust loss of the steps and of the refinement: "
              "none|huber|cauchy|soft_l1|tukey|arctan.");
DEFINE_double(loss_scale,
              0.0,
              "Where the loss stops being quadratic (m); 0: 3 robust sigmas.");
DEFINE_string(
    ground_truth,
    "",
    "Optional YAML with the true target_from_source (what calib_synth "
    "--kind=clouds writes): adds the error to the report.");
DEFINE_string(source_frame, "source", "Name of the source frame in output.");
DEFINE_string(target_frame, "target", "Name of the target frame in output.");
DEFINE_bool(invert, false, "Print and write <source>_from_<target> instead.");
DEFINE_string(out_dir,
              "",
              "Writes registration.yaml, report.json, report.html and the "
              "PNGs here (created if needed).");
DEFINE_bool(write_aligned,
            false,
            "Also write source_aligned.ply (the source under the result) to "
            "--out_dir.");
DEFINE_bool(verbose, false, "Print Ceres' iteration log.");

namespace calib {
namespace {

constexpr char kUsage[] =
    "calib_register --source=a.ply --target=b.ply [--metric=point_to_plane] "
    "[--out_dir=DIR]\n"
    "Registers two point clouds: prints the 4x4 target_from_source (it maps "
    "source points onto the target), then the closed-form ICP and the robust "
    "refinement side by side with 1-sigma, fitness, inlier RMSE, iterations "
    "and why they stopped, and warnings (an unconstrained direction).";

int CheckInputFile(const std::string& flag, const std::string& path) {
  if (path.empty())
    return Fail(kExitUsageError, "--" + flag + " is required (a point cloud)");
  return CheckRegularFile("--" + flag, path);
}

// --init when it names a file (else it is the transform's text), or "".
std::string InitFile() {
  std::error_code ec;
  return std::filesystem::is_regular_file(FLAGS_init, ec) ? FLAGS_init : "";
}

// --out_dir's files, every one the run may write whose name is known up
// front (source_aligned.ply with --write_aligned); the pictures' names come
// later (AtomicFileSet still refuses to replace an input with them).
std::vector<NamedPath> FixedOutputs() {
  std::vector<std::string> names = {
      "registration.yaml", "report.json", "report.html"};
  if (FLAGS_write_aligned) names.push_back("source_aligned.ply");
  std::vector<NamedPath> outputs;
  for (const std::string& name : names) {
    outputs.push_back({"--out_dir's " + name,
                       (std::filesystem::path(FLAGS_out_dir) / name).string()});
  }
  return outputs;
}

// --init: a file's content, or the flag's text itself. The exit status:
// a file that does not parse is data (1), text that does not is usage (2).
int ReadInit(Rigid3* init) {
  std::string error;
  const std::string file = InitFile();
  if (!file.empty()) {
    std::string content;
    if (!ReadTextFile(file, &content, &error) ||
        !ParseRigidTransformText(content, "--init: " + file, init, &error)) {
      return FailOnFile(
          file, (error.rfind("--init", 0) == 0 ? "" : "--init: ") + error);
    }
    return kExitSuccess;
  }
  if (!ParseRigidTransformText(FLAGS_init, "--init", init, &error))
    return Fail(kExitUsageError, error);
  return kExitSuccess;
}

// The helpers below return kExitSuccess to go on, or Fail's exit status (the
// message already printed) for Run to return.

// Checks the numeric flags' ranges, and that the ICP-only flags are left at
// their defaults with --correspondences=known.
int CheckRangeFlags(bool known) {
  // Range checks that name the flag.
  const auto positive_or_zero = [](double v) {
    return std::isfinite(v) && v >= 0.0 && v <= 1e6;
  };
  const struct {
    const char* flag;
    double value;
  } distances[] = {{"max_distance", FLAGS_max_distance},
                   {"final_max_distance", FLAGS_final_max_distance},
                   {"loss_scale", FLAGS_loss_scale},
                   {"translation_tolerance", FLAGS_translation_tolerance},
                   {"rotation_tolerance_deg", FLAGS_rotation_tolerance_deg},
                   {"relative_rmse", FLAGS_relative_rmse}};
  for (const auto& d : distances) {
    if (!positive_or_zero(d.value))
      return Fail(kExitUsageError,
                  std::string("--") + d.flag +
                      " must be 0 or a positive number, got " +
                      FormatDouble(d.value));
  }
  if (FLAGS_max_iterations < 1 || FLAGS_max_iterations > 100000)
    return Fail(kExitUsageError,
                "--max_iterations must be between 1 and 100000");
  if (!(FLAGS_overlap > 0.0 && FLAGS_overlap <= 1.0))
    return Fail(
        kExitUsageError,
        "--overlap must be in (0, 1], got " + FormatDouble(FLAGS_overlap));
  if (!std::isfinite(FLAGS_voxel_size) || FLAGS_voxel_size > 1e6)
    return Fail(kExitUsageError,
                "--voxel_size must be a distance in metres (0 automatic, -1 "
                "never)");
  if (FLAGS_normal_neighbors < 3 || FLAGS_normal_neighbors > 1000)
    return Fail(kExitUsageError,
                "--normal_neighbors must be between 3 and 1000");
  if (!std::isfinite(FLAGS_shrink_sigmas))
    return Fail(kExitUsageError, "--shrink_sigmas must be a number");
  if (FLAGS_write_aligned && FLAGS_out_dir.empty())
    return Fail(kExitUsageError, "--write_aligned needs --out_dir");
  if (!FLAGS_out_dir.empty()) {
    if (const int status = CheckOutDirWritable("--out_dir", FLAGS_out_dir))
      return status;
    const std::string clash =
        OutputClash(FixedOutputs(),
                    {{"--source", FLAGS_source},
                     {"--target", FLAGS_target},
                     {"--init", InitFile()},
                     {"--ground_truth", FLAGS_ground_truth}});
    if (!clash.empty()) return Fail(kExitUsageError, clash);
  }
  if (known) {
    for (const char* flag : {"metric",
                             "step",
                             "init",
                             "max_distance",
                             "final_max_distance",
                             "shrink_sigmas",
                             "overlap",
                             "voxel_size",
                             "normal_neighbors",
                             "relative_rmse",
                             "rotation_tolerance_deg",
                             "translation_tolerance",
                             "max_iterations"}) {
      if (!gflags::GetCommandLineFlagInfoOrDie(flag).is_default)
        return Fail(kExitUsageError,
                    std::string("--") + flag +
                        " applies to --correspondences=nearest only");
    }
  }
  return kExitSuccess;
}

// Checks --source, --target, --format, --correspondences, --metric, --step
// and --loss, then the ranges; fills *format, *known, *loss and *icp's
// metric and step.
int ParseChoiceFlags(PointCloudFormat* format,
                     bool* known_out,
                     LossType* loss_out,
                     registration::IcpOptions* icp_out) {
  registration::IcpOptions& icp = *icp_out;
  if (const int status = CheckInputFile("source", FLAGS_source)) return status;
  if (const int status = CheckInputFile("target", FLAGS_target)) return status;
  if (const int status =
          CheckInputsExist({{"--ground_truth", FLAGS_ground_truth}}))
    return status;
  if (!ParsePointCloudFormat(FLAGS_format, format) && FLAGS_format != "auto")
    return Fail(
        kExitUsageError,
        "--format must be auto, ply, xyz or csv, got '" + FLAGS_format + "'");
  if (FLAGS_format == "auto") *format = PointCloudFormat::kAuto;
  const bool known = FLAGS_correspondences == "known";
  *known_out = known;
  if (!known && FLAGS_correspondences != "nearest")
    return Fail(kExitUsageError,
                "--correspondences must be nearest or known, got '" +
                    FLAGS_correspondences + "'");
  if (FLAGS_metric == "point_to_plane") {
    icp.metric = registration::IcpMetric::kPointToPlane;
  } else if (FLAGS_metric == "point_to_point") {
    icp.metric = registration::IcpMetric::kPointToPoint;
  } else {
    return Fail(kExitUsageError,
                "--metric must be point_to_plane or point_to_point, got '" +
                    FLAGS_metric + "'");
  }
  if (FLAGS_step == "closed_form") {
    icp.step = registration::IcpStep::kClosedForm;
  } else if (FLAGS_step == "ceres") {
    icp.step = registration::IcpStep::kCeres;
  } else {
    return Fail(
        kExitUsageError,
        "--step must be closed_form or ceres, got '" + FLAGS_step + "'");
  }
  const std::optional<LossType> loss = LossTypeFromName(FLAGS_loss);
  if (!loss)
    return Fail(kExitUsageError,
                "--loss must be one of " + LossTypeNames() + ", got '" +
                    FLAGS_loss + "'");
  *loss_out = *loss;
  return CheckRangeFlags(known);
}

// The ICP options from the flags, with --init read when given.
int MakeIcpOptions(LossType loss, registration::IcpOptions* icp_out) {
  registration::IcpOptions& icp = *icp_out;
  std::string error;
  if (!FLAGS_init.empty()) {
    Rigid3 init;
    if (const int status = ReadInit(&init)) return status;
    icp.init = init;
  }
  icp.max_iterations = FLAGS_max_iterations;
  icp.max_distance_m = FLAGS_max_distance;
  icp.final_max_distance_m = FLAGS_final_max_distance;
  icp.shrink_sigmas = FLAGS_shrink_sigmas;
  icp.overlap = FLAGS_overlap;
  icp.voxel_size_m = FLAGS_voxel_size;
  icp.normal_neighbors = FLAGS_normal_neighbors;
  icp.num_threads = FLAGS_threads;
  icp.relative_rmse_tolerance = FLAGS_relative_rmse;
  icp.rotation_tolerance_rad = FLAGS_rotation_tolerance_deg * M_PI / 180.0;
  icp.translation_tolerance_m = FLAGS_translation_tolerance;
  icp.loss = loss;
  icp.loss_scale_m = FLAGS_loss_scale;
  icp.verbose = FLAGS_verbose;
  if (!icp.Check(&error)) return Fail(kExitUsageError, error);

  return kExitSuccess;
}

// The --ground_truth transform named forward_name (or target_from_source),
// when --ground_truth is given.
int ReadTruth(const std::string& forward_name,
              std::optional<Rigid3>* truth_out) {
  std::optional<Rigid3>& truth = *truth_out;
  if (!FLAGS_ground_truth.empty()) {
    std::vector<TransformRecord> records;
    if (const int status = ReadTransformRecordsFile(
            "--ground_truth", FLAGS_ground_truth, &records))
      return status;
    for (const TransformRecord& r : records) {
      if (r.name == forward_name || r.name == "target_from_source")
        truth = r.transform;
    }
    if (!truth)
      return Fail(kExitDataError,
                  FLAGS_ground_truth + ": no " + forward_name +
                      " or target_from_source in it");
  }
  return kExitSuccess;
}

// The report's options: the frames, the truth, the command line and inputs.
registration::ReportOptions MakeReportOptions(
    const std::string& command_line,
    const std::optional<Rigid3>& truth,
    const PointCloud& source,
    const PointCloud& target,
    bool known) {
  registration::ReportOptions report_options;
  report_options.source_frame = FLAGS_source_frame;
  report_options.target_frame = FLAGS_target_frame;
  report_options.invert = FLAGS_invert;
  report_options.truth = truth;
  report_options.title =
      std::string("calib_register --correspondences=") + FLAGS_correspondences;
  report_options.command_line = command_line;
  report_options.inputs = {{"source", FLAGS_source},
                           {"target", FLAGS_target},
                           {"source_points", std::to_string(source.size())},
                           {"target_points", std::to_string(target.size())},
                           {"correspondences", FLAGS_correspondences},
                           {"loss", FLAGS_loss}};
  if (!known) {
    report_options.inputs.insert(
        report_options.inputs.end(),
        {{"metric", FLAGS_metric},
         {"step", FLAGS_step},
         {"init", FLAGS_init.empty() ? "automatic" : FLAGS_init},
         {"max_iterations", std::to_string(FLAGS_max_iterations)},
         {"max_distance_m",
          FLAGS_max_distance > 0 ? FormatDouble(FLAGS_max_distance) : "auto"},
         {"overlap", FormatDouble(FLAGS_overlap)},
         {"voxel_size_m",
          FLAGS_voxel_size != 0 ? FormatDouble(FLAGS_voxel_size) : "auto"}});
  }
  return report_options;
}

// What a registration gives the report, the files and the terminal.
struct Registered {
  Report report;
  registration::PresentedTransform refined, closed;
  Rigid3 aligned_transform;
};

// Registers the clouds, by their known correspondences or by ICP, into *out.
int RegisterClouds(const PointCloud& source,
                   const PointCloud& target,
                   bool known,
                   LossType loss,
                   const registration::IcpOptions& icp,
                   const registration::ReportOptions& report_options,
                   Registered* out) {
  Report& report = out->report;
  registration::PresentedTransform& refined = out->refined;
  registration::PresentedTransform& closed = out->closed;
  Rigid3& aligned_transform = out->aligned_transform;
  if (known) {
    if (source.size() != target.size())
      return Fail(kExitDataError,
                  "--correspondences=known needs clouds of the same size: " +
                      FLAGS_source + " has " + std::to_string(source.size()) +
                      " points, " + FLAGS_target + " " +
                      std::to_string(target.size()));
    PointPairs pairs;
    pairs.source = source.points;
    pairs.target = target.points;
    pairs.line_numbers.assign(source.size(), 0);
    pairs.path = FLAGS_source;
    registration::Options options;
    options.loss = loss;
    options.loss_scale_m = FLAGS_loss_scale;
    options.leave_one_out = source.size() <= 100000;
    options.source_name = FLAGS_source_frame;
    options.target_name = FLAGS_target_frame;
    options.solve.num_threads = FLAGS_threads > 0 ? FLAGS_threads : 1;
    options.solve.verbose = FLAGS_verbose;
    const registration::Result result = registration::Register(pairs, options);
    if (!result.ok)
      return Fail(kExitDataError,
                  FLAGS_source + " -> " + FLAGS_target +
                      ": cannot register: " + result.message);
    report = registration::MakeReport(pairs, result, report_options);
    refined = registration::PresentRefined(result, report_options);
    closed = registration::PresentClosedForm(result, report_options);
    aligned_transform = result.refined.target_from_source;
  } else {
    const registration::IcpResult result =
        registration::RegisterIcp(source, target, icp);
    if (!result.ok)
      return Fail(kExitDataError,
                  FLAGS_source + " -> " + FLAGS_target +
                      ": cannot register: " + result.message);
    report = registration::MakeIcpReport(source,
                                         target,
                                         icp.init.value_or(Rigid3()),
                                         result,
                                         icp,
                                         report_options);
    refined = registration::PresentIcpRefined(result, report_options);
    closed = registration::PresentIcpClosedForm(result, report_options);
    aligned_transform = result.refined.target_from_source;
  }

  return kExitSuccess;
}

// Writes registration.yaml, the report, its pictures and, with
// --write_aligned, source_aligned.ply into --out_dir (nothing without it).
int WriteFiles(const Registered& registered,
               const PointCloud& source,
               const std::string& forward_name) {
  const Report& report = registered.report;
  const registration::PresentedTransform& refined = registered.refined;
  const registration::PresentedTransform& closed = registered.closed;
  const Rigid3& aligned_transform = registered.aligned_transform;
  std::string error;
  if (!FLAGS_out_dir.empty()) {
    TransformRecord closed_record = closed.record;
    closed_record.name += "_closed_form";
    AtomicFileSet files;
    const std::filesystem::path dir(FLAGS_out_dir);
    files.Add((dir / "registration.yaml").string(),
              TransformRecordsToYaml({refined.record, closed_record}));
    files.Add((dir / "report.json").string(),
              ReportToJson(report, MaxReportRows()).dump(2) + "\n");
    files.Add((dir / "report.html").string(),
              ReportToHtml(report, FLAGS_out_dir, MaxReportRows()));
    for (const ReportImage& image : report.images) {
      if (!image.bytes.empty())
        files.Add((dir / image.path).string(), image.bytes);
    }
    if (FLAGS_write_aligned) {
      PointCloud aligned = source;
      for (Eigen::Vector3d& p : aligned.points) p = aligned_transform * p;
      for (Eigen::Vector3d& n : aligned.normals)
        n = aligned_transform.rotation * n;
      files.Add((dir / "source_aligned.ply").string(),
                PointCloudToPly(aligned,
                                /*binary=*/true,
                                FLAGS_source + " under " + forward_name));
    }
    if (!files.Commit(&error))
      return Fail(kExitUsageError, "--out_dir: " + error);
  }

  return kExitSuccess;
}

int Run(int argc, char** argv) {
  const std::string command_line = CommandLineString(argc, argv);
  ParseAppCommandLine(kUsage, &argc, &argv);

  PointCloudFormat format;
  bool known = false;
  LossType loss = LossType::kNone;
  registration::IcpOptions icp;
  int status = ParseChoiceFlags(&format, &known, &loss, &icp);
  if (status != kExitSuccess) return status;
  status = MakeIcpOptions(loss, &icp);
  if (status != kExitSuccess) return status;

  const std::string forward_name =
      FLAGS_target_frame + "_from_" + FLAGS_source_frame;
  std::optional<Rigid3> truth;
  status = ReadTruth(forward_name, &truth);
  if (status != kExitSuccess) return status;

  std::string error;
  PointCloud source, target;
  if (!ReadPointCloud(FLAGS_source, format, &source, &error))
    return FailOnFile(FLAGS_source, error);
  if (!ReadPointCloud(FLAGS_target, format, &target, &error))
    return FailOnFile(FLAGS_target, error);

  const registration::ReportOptions report_options =
      MakeReportOptions(command_line, truth, source, target, known);
  Registered registered;
  status = RegisterClouds(
      source, target, known, loss, icp, report_options, &registered);
  if (status != kExitSuccess) return status;
  const Report& report = registered.report;
  const registration::PresentedTransform& refined = registered.refined;

  // Files first, so that a failure to write is reported before anything is
  // printed as done.
  status = WriteFiles(registered, source, forward_name);
  if (status != kExitSuccess) return status;

  std::cout << FormatMatrixNumpy(refined.matrix, 8) << "\n";
  std::cout << refined.direction << "\n\n";
  std::cout << ReportToText(report, MaxTextRows());
  if (!FLAGS_out_dir.empty()) {
    std::cout << "\nwrote " << FLAGS_out_dir
              << "/registration.yaml, report.json, report.html"
              << (known ? ""
                        : ", residual_histogram.png, clouds_before.png, "
                          "clouds_after.png")
              << (FLAGS_write_aligned ? ", source_aligned.ply" : "") << "\n";
  }
  return kExitSuccess;
}

}  // namespace
}  // namespace calib

int main(int argc, char** argv) { return calib::Run(argc, argv); }
