// calib_synth --kind=clouds: a source and a target point cloud of one shape and
// their true target_from_source, for calib_register (docs/formats.md,
// "Synthetic point clouds").

#include "apps/app_util.h"
#include "apps/calib_synth/synth_kinds.h"
#include "core/io/atomic_file.h"
#include "core/io/point_cloud_io.h"
#include "core/io/transform_yaml.h"
#include "core/io/yaml_text.h"
#include "core/synthetic/clouds.h"

#include <gflags/gflags.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

DECLARE_bool(binary);
DECLARE_string(format);
DECLARE_double(noise_m);
DECLARE_int32(num_points);
DECLARE_string(out_dir);
DECLARE_double(outlier_fraction);
DECLARE_double(overlap);
DECLARE_bool(paired);
DECLARE_double(scale);
DECLARE_uint64(seed);
DECLARE_string(shape);
DECLARE_string(truth);

namespace calib {
namespace synth {

const char kCloudsUsage[] =
    "calib_synth --kind=clouds --out_dir=DIR [--shape=structured "
    "--num_points=20000 --overlap=1 --paired\n"
    "--noise_m=0.001 --outlier_fraction=0 --format=ply --binary ...]\n"
    "Writes DIR/source.ply and DIR/target.ply (or .xyz: point clouds of one "
    "shape, noisy, with\n"
    "outliers), DIR/ground_truth.yaml (the true target_from_source) and "
    "DIR/source_outliers.txt,\n"
    "DIR/target_outliers.txt (0-based indices of the outliers).";

namespace {

std::string IndexList(const std::vector<bool>& flags) {
  std::string text;
  for (size_t i = 0; i < flags.size(); ++i) {
    if (flags[i]) text += std::to_string(i) + "\n";
  }
  return text;
}

}  // namespace

int RunClouds() {
  if (const int status = RefuseGivenFlags({"num_pairs",
                                           "outlier_min_m",
                                           "outlier_max_m",
                                           "num_views",
                                           "noise",
                                           "num_stations"},
                                          " is not used by --kind=clouds (see "
                                          "--num_points, --noise_m and "
                                          "--outlier_fraction)"))
    return status;
  SyntheticCloudsOptions options;
  if (FLAGS_shape == "structured") {
    options.shape = CloudShape::kStructured;
  } else if (FLAGS_shape == "plane") {
    options.shape = CloudShape::kPlane;
  } else if (FLAGS_shape == "cylinder") {
    options.shape = CloudShape::kCylinder;
  } else {
    return Fail(kExitUsageError,
                "--shape must be structured, plane or cylinder, got '" +
                    FLAGS_shape + "'");
  }
  if (FLAGS_num_points < 1 || FLAGS_num_points > 10000000) {
    return Fail(kExitUsageError,
                "--num_points must be between 1 and 10000000, got " +
                    std::to_string(FLAGS_num_points));
  }
  if (!(FLAGS_overlap > 0.0 && FLAGS_overlap <= 1.0)) {
    return Fail(
        kExitUsageError,
        "--overlap must be in (0, 1], got " + FormatDouble(FLAGS_overlap));
  }
  if (FLAGS_paired && FLAGS_overlap != 1.0) {
    return Fail(kExitUsageError,
                "--paired needs --overlap=1 (the same samples in both clouds), "
                "got --overlap=" +
                    FormatDouble(FLAGS_overlap));
  }
  if (!(FLAGS_noise_m >= 0.0 && FLAGS_noise_m <= 1.0)) {
    return Fail(kExitUsageError,
                "--noise_m must be between 0 and 1 metre, got " +
                    FormatDouble(FLAGS_noise_m));
  }
  const double outlier_fraction =
      FlagGiven("outlier_fraction") ? FLAGS_outlier_fraction : 0.0;
  if (!(outlier_fraction >= 0.0 && outlier_fraction <= 0.99)) {
    return Fail(kExitUsageError,
                "--outlier_fraction must be between 0 and 0.99 for "
                "--kind=clouds, got " +
                    FormatDouble(outlier_fraction));
  }
  if (!(FLAGS_scale > 0.0 && FLAGS_scale <= 1000.0)) {
    return Fail(
        kExitUsageError,
        "--scale must be in (0, 1000], got " + FormatDouble(FLAGS_scale));
  }
  if (FLAGS_format != "ply" && FLAGS_format != "xyz") {
    return Fail(kExitUsageError,
                "--format must be ply or xyz, got '" + FLAGS_format + "'");
  }
  if (FLAGS_binary && FLAGS_format != "ply")
    return Fail(kExitUsageError, "--binary needs --format=ply");
  if (!FLAGS_truth.empty()) {
    if (const int status = TruthFromFlag(&options.target_from_source);
        status != kExitSuccess) {
      return status;
    }
  }
  options.num_points = FLAGS_num_points;
  options.overlap = FLAGS_overlap;
  options.paired = FLAGS_paired;
  options.noise_m = FLAGS_noise_m;
  options.outlier_fraction = outlier_fraction;
  options.scale = FLAGS_scale;

  std::mt19937_64 rng(FLAGS_seed);
  const SyntheticClouds clouds = MakeSyntheticClouds(options, &rng);

  std::ostringstream command;
  command << "calib_synth --kind=clouds --shape=" << FLAGS_shape
          << " --num_points=" << FLAGS_num_points
          << " --overlap=" << FormatDouble(FLAGS_overlap)
          << (FLAGS_paired ? " --paired" : "")
          << " --noise_m=" << FormatDouble(FLAGS_noise_m)
          << " --outlier_fraction=" << FormatDouble(outlier_fraction)
          << " --scale=" << FormatDouble(FLAGS_scale)
          << (FLAGS_truth.empty() ? "" : " --truth=" + FLAGS_truth)
          << " --seed=" << FLAGS_seed;
  const std::string extension = FLAGS_format == "ply" ? ".ply" : ".xyz";
  auto cloud_text = [&](const PointCloud& cloud, const std::string& what) {
    const std::string comment =
        what + " cloud made by " + command.str() +
        "; truth target_from_source in ground_truth.yaml";
    if (FLAGS_format == "ply")
      return PointCloudToPly(cloud, FLAGS_binary, comment);
    return "# " + comment + "\n" + PointCloudToXyz(cloud);
  };

  TransformRecord truth;
  truth.name = "target_from_source";
  truth.description =
      "p_in_target = target_from_source * p_in_source (ground truth of "
      "source" +
      extension + " and target" + extension + ")";
  truth.transform = clouds.target_from_source;

  const std::filesystem::path dir(FLAGS_out_dir);
  AtomicFileSet files;
  files.Add((dir / ("source" + extension)).string(),
            cloud_text(clouds.source, "source"));
  files.Add((dir / ("target" + extension)).string(),
            cloud_text(clouds.target, "target"));
  files.Add((dir / "ground_truth.yaml").string(),
            TransformRecordsToYaml({truth}));
  files.Add((dir / "source_outliers.txt").string(),
            IndexList(clouds.source_is_outlier));
  files.Add((dir / "target_outliers.txt").string(),
            IndexList(clouds.target_is_outlier));
  std::string error;
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  const auto count = [](const std::vector<bool>& flags) {
    return std::count(flags.begin(), flags.end(), true);
  };
  std::cout << "wrote " << clouds.source.size() << " source points ("
            << count(clouds.source_is_outlier) << " outliers) and "
            << clouds.target.size() << " target points ("
            << count(clouds.target_is_outlier) << " outliers) of the "
            << FLAGS_shape << " shape (size " << FormatDouble(clouds.size_m)
            << " m) to " << dir.string() << ": source" << extension
            << ", target" << extension
            << ", ground_truth.yaml, source_outliers.txt, "
               "target_outliers.txt\n";
  return kExitSuccess;
}

}  // namespace synth
}  // namespace calib
