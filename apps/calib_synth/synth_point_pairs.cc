// calib_synth --kind=point_pairs: a calibration.txt of camera and robot points
// of known robot_from_camera, and its ground truth (docs/handeye.md).

#include "apps/app_util.h"
#include "apps/calib_synth/synth_kinds.h"
#include "core/io/atomic_file.h"
#include "core/io/point_pairs_io.h"
#include "core/io/text_parsing.h"
#include "core/io/transform_yaml.h"
#include "core/synthetic/point_pairs.h"

#include <gflags/gflags.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

DECLARE_double(noise_m);
DECLARE_int32(num_pairs);
DECLARE_string(out_dir);
DECLARE_double(outlier_fraction);
DECLARE_double(outlier_max_m);
DECLARE_double(outlier_min_m);
DECLARE_uint64(seed);
DECLARE_string(truth);

namespace calib {
namespace synth {

const char kPointPairsUsage[] =
    "calib_synth --kind=point_pairs --out_dir=DIR [--num_pairs=40 "
    "--noise_m=0.001 ...]\n"
    "Writes DIR/calibration.txt (camera and robot points of known "
    "robot_from_camera, with noise\n"
    "and gross outliers) and DIR/calibration_ground_truth.yaml.";

int RunPointPairs() {
  if (FLAGS_num_pairs < 1)
    return Fail(kExitUsageError, "--num_pairs must be at least 1");
  if (FLAGS_num_pairs > 10000000)
    return Fail(kExitUsageError, "--num_pairs must be at most 10000000");
  if (!(FLAGS_noise_m >= 0.0 && FLAGS_noise_m <= 1.0))
    return Fail(kExitUsageError, "--noise_m must be between 0 and 1 metre");
  if (!(FLAGS_outlier_fraction >= 0.0 && FLAGS_outlier_fraction <= 1.0)) {
    return Fail(kExitUsageError, "--outlier_fraction must be between 0 and 1");
  }
  if (!(FLAGS_outlier_min_m >= 0.0 &&
        FLAGS_outlier_max_m >= FLAGS_outlier_min_m &&
        FLAGS_outlier_max_m <= 100.0)) {
    return Fail(kExitUsageError,
                "--outlier_min_m and --outlier_max_m must satisfy 0 <= min <= "
                "max <= 100 metres");
  }
  SyntheticPointPairsOptions options;
  options.num_pairs = FLAGS_num_pairs;
  if (!FLAGS_truth.empty()) {
    if (const int status = TruthFromFlag(&options.target_from_source);
        status != kExitSuccess) {
      return status;
    }
  }
  PointPairNoiseOptions noise;
  noise.noise_sigma_m = FLAGS_noise_m;
  noise.outlier_fraction = FLAGS_outlier_fraction;
  noise.outlier_min_m = FLAGS_outlier_min_m;
  noise.outlier_max_m = FLAGS_outlier_max_m;

  std::mt19937_64 rng(FLAGS_seed);
  PointPairs pairs = SynthesizePointPairs(options, &rng);
  std::vector<bool> is_outlier;
  SynthesizePointPairNoise(noise, &rng, &pairs, &is_outlier);

  std::ostringstream header;
  header
      << "calibration.txt made by calib_synth --kind=point_pairs --num_pairs="
      << FLAGS_num_pairs << " --noise_m=" << FLAGS_noise_m
      << " --outlier_fraction=" << FLAGS_outlier_fraction
      << " --outlier_min_m=" << FLAGS_outlier_min_m
      << " --outlier_max_m=" << FLAGS_outlier_max_m << " --seed=" << FLAGS_seed
      << (FLAGS_truth.empty() ? "" : " --truth=" + FLAGS_truth) << "\n"
      << "Columns: camera point (m), then the same point in the robot frame "
         "(m).\n"
      << "Ground truth: calibration_ground_truth.yaml next to this file.";
  // Write once to learn each pair's line, then name the outlier lines in the
  // header.
  std::string text = FormatPointPairs(
      pairs, header.str() + "\nGross outliers at lines: (below)");
  PointPairs reread;
  ParseError parse_error;
  if (!ParsePointPairs(text,
                       "calibration.txt",
                       PairColumns::kSourceFirst,
                       &reread,
                       &parse_error)) {
    return Fail(kExitDataError, "internal: " + parse_error.ToString());
  }
  // Every outlier's line in the file's header; the first kMaxPrintedLines on
  // the terminal.
  constexpr int kMaxPrintedLines = 20;
  std::string lines, printed_lines;
  int num_outliers = 0;
  for (int i = 0; i < pairs.size(); ++i) {
    if (!is_outlier[i]) continue;
    const std::string line = std::to_string(reread.line_numbers[i]);
    lines += (lines.empty() ? "" : " ") + line;
    if (++num_outliers <= kMaxPrintedLines)
      printed_lines += (printed_lines.empty() ? "" : " ") + line;
  }
  if (num_outliers > kMaxPrintedLines) {
    printed_lines += " ... (" +
                     std::to_string(num_outliers - kMaxPrintedLines) +
                     " more, all in the file's header)";
  }
  text = FormatPointPairs(pairs,
                          header.str() + "\nGross outliers at lines: " +
                              (lines.empty() ? "none" : lines));

  TransformRecord truth;
  truth.name = "robot_from_camera";
  truth.description =
      "p_in_robot = robot_from_camera * p_in_camera (ground truth)";
  truth.transform = options.target_from_source;

  AtomicFileSet files;
  const std::filesystem::path dir(FLAGS_out_dir);
  files.Add((dir / "calibration.txt").string(), text);
  files.Add((dir / "calibration_ground_truth.yaml").string(),
            TransformRecordsToYaml({truth}));
  std::string error;
  if (!files.Commit(&error))
    return Fail(kExitUsageError, "--out_dir: " + error);
  std::cout << "wrote " << (dir / "calibration.txt").string() << " ("
            << pairs.size() << " pairs, " << num_outliers
            << " gross outliers at lines "
            << (printed_lines.empty() ? "none" : printed_lines) << ") and "
            << (dir / "calibration_ground_truth.yaml").string() << "\n";
  return kExitSuccess;
}

}  // namespace synth
}  // namespace calib
