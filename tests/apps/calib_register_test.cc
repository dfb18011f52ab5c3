// End-to-end tests of calib_register (docs/register.md): clouds made by
// calib_synth --kind=clouds are registered by the built binary, and the exit
// status, the printed 4x4 and 1-sigma, and the written files are checked
// against the ground truth. The binaries are CALIB_REGISTER_BIN and
// CALIB_SYNTH_BIN, set by tests/apps/CMakeLists.txt.
//
// Covered: the plain command (and --overlap with outliers at 30 deg) within
// the printed 1-sigma of the truth; every --out_dir file; known pairs against
// point-to-point ICP; --step=ceres, --invert, --init (4x4 file, 7 numbers);
// the plane's warning; bad flags and malformed files (status, message,
// nothing written).
//
// Each process start costs 0.5-1 s here, so the runs are few: the clouds are
// made once per suite and shared, and some runs go side by side.
#include "core/geometry/point_cloud.h"
#include "core/geometry/rigid3.h"
#include "core/io/point_cloud_io.h"
#include "core/io/text_parsing.h"
#include "core/io/transform_yaml.h"
#include "tests/testing/printed_matrix.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::ParsePrintedMatrix;
using calib::testing::ReadAll;
using calib::testing::RunResult;
using calib::testing::ShellQuote;
using calib::testing::WriteAll;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;
constexpr double kDegToRad = kPi / 180.0;

// Points per synthetic cloud: small, so that each run takes well under a
// second.
constexpr int kNumPoints = 4000;
// Noise of every coordinate of every point (calib_synth's default, given
// explicitly so that the bounds below follow it).
constexpr double kNoiseM = 0.001;
// The paired clouds' noise: low, so that nearly every nearest neighbour is the
// true partner and ICP solves the same problem as the known pairs. The
// partner is ~2.4 sigma away, the points ~12 mm apart: at 1 mm ~10 % of the
// nearest neighbours are another point, at 0.1 mm ~0.1 % (the closed forms
// then differ by <= 0.45 and <= 0.13 sigma over seeds 3-9).
constexpr double kPairedNoiseM = 0.0001;

// An estimate within this many of its printed 1-sigma of the truth, per
// component: a normal deviate exceeds 4.5 with probability 7e-6, so the ~50
// components checked here fail by chance once in ~3000 runs. (The ICP
// covariance treats the matches as fixed; the errors seen here, over seeds,
// are <= 2.8 sigma.)
constexpr double kMaxSigmas = 4.5;
// The printed sigmas must be small for the check above to mean something:
// 1 mm noise over N ~ 2000-4000 matches gives a translation sigma of about
// sqrt(2) mm / sqrt(N f), f >= 0.05 the share of normals along an axis on the
// structured shape (<= 0.15 mm), and a rotation sigma of that over the ~0.3 m
// radius (<= 0.03 deg). The bounds are 3x those.
constexpr double kMaxTranslationSigmaMm = 0.5;
constexpr double kMaxRotationSigmaDeg = 0.1;
// Known pairs and point-to-point ICP on the same paired clouds: their closed
// forms (both Arun/Umeyama, over the pairs and over the nearest-neighbour
// matches) within this fraction of the known-pairs sigma of each other, per
// component: they differ only by the few nearest neighbours that are not the
// partner, and by the cut-off. (The ICP refinement is point-to-plane whatever
// --metric, docs/register.md: a different residual, checked against the truth
// instead.)
constexpr double kSameAnswerSigmas = 0.25;
// The printed 4x4 has 8 decimals: comparisons with it allow half a unit of
// the last digit and a little for products of rounded entries.
constexpr double kPrintedMatrixTol = 1e-7;

// [rotation vector of R_est R_true^-1 (deg, about the target axes),
// t_est - t_true (mm)]: the error in the convention of the printed
// covariance (R_est = exp(w) R_true, t_est = t_true + v).
Vector6d PoseErrorDegMm(const Rigid3& estimate, const Rigid3& truth) {
  Vector6d e;
  e.head<3>() = RotationVectorFromQuaternion(estimate.rotation *
                                             truth.rotation.conjugate()) *
                kRadToDeg;
  e.tail<3>() = (estimate.translation - truth.translation) * 1e3;
  return e;
}

std::vector<std::string> SplitColumns(const std::string& line) {
  std::vector<std::string> columns;
  std::istringstream in(line);
  std::string column;
  while (std::getline(in, column, '|')) columns.push_back(column);
  return columns;
}

// The line of `out` that starts with `prefix` at or after `from`; "" if none.
std::string LineStartingWith(const std::string& out,
                             const std::string& prefix,
                             size_t from = 0) {
  size_t start = out.find("\n" + prefix, from);
  if (start == std::string::npos) return "";
  ++start;
  return out.substr(start, out.find('\n', start) - start);
}

// A printed metric row "name | value | unit | description".
std::optional<double> PrintedMetric(const std::string& out,
                                    const std::string& name) {
  const std::vector<std::string> columns =
      SplitColumns(LineStartingWith(out, name + " "));
  const auto tokens = columns.size() > 1 ? TokenizeNumericLine(columns[1])
                                         : std::vector<std::string_view>();
  double v;
  if (tokens.size() != 1 || !ParseFiniteDouble(tokens[0], &v))
    return std::nullopt;
  return v;
}

// The printed 1-sigma of the refined estimate: rotation about the axes of
// `frame` (deg, the rotation_sigma_about_* metrics) and translation (mm, the
// "refined +- 1 sigma" column of the side-by-side table).
std::optional<Vector6d> PrintedSigmas(const std::string& out,
                                      const std::string& frame = "target") {
  Vector6d sigma;
  const char* const axes[3] = {"x", "y", "z"};
  const size_t table = out.find("Closed form vs refined");
  if (table == std::string::npos) return std::nullopt;
  for (int k = 0; k < 3; ++k) {
    const std::optional<double> s = PrintedMetric(
        out, "rotation_sigma_about_" + frame + "_" + axes[k] + "_deg");
    if (!s) return std::nullopt;
    sigma(k) = *s;
    const std::vector<std::string> columns = SplitColumns(
        LineStartingWith(out, std::string("  t") + axes[k] + " ", table));
    // "value +- sigma": tokens value, "+-" (not a number), sigma.
    const auto tokens = columns.size() > 2 ? TokenizeNumericLine(columns[2])
                                           : std::vector<std::string_view>();
    if (tokens.size() != 3 || !ParseFiniteDouble(tokens[2], &sigma(3 + k)))
      return std::nullopt;
  }
  return sigma;
}

// The printed 4x4 as a rigid transform: the first 4 lines, or with `heading`
// the 4 lines after the heading's line and the direction line under it
// ("target_from_source (closed form) (4x4)" in the Matrices section).
std::optional<Rigid3> PrintedTransform(const std::string& out,
                                       const std::string& heading = "") {
  size_t offset = 0;
  if (!heading.empty()) {
    offset = out.find("\n" + heading + "\n");
    if (offset == std::string::npos) return std::nullopt;
    offset = out.find('\n', offset + heading.size() + 2);  // direction line
    if (offset == std::string::npos) return std::nullopt;
    ++offset;
  }
  Eigen::Matrix4d m;
  Rigid3 t;
  if (!ParsePrintedMatrix(out, offset, &m) || !Rigid3FromMatrix4(m, &t, 1e-6))
    return std::nullopt;
  return t;
}

// Checks that `estimate` is within kMaxSigmas of `sigma` (deg, mm) of
// `truth`, with sigmas small enough to mean it.
void ExpectTruthWithinSigmas(const Rigid3& estimate,
                             const Vector6d& sigma,
                             const Rigid3& truth) {
  const Vector6d error = PoseErrorDegMm(estimate, truth);
  const char* const names[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};
  for (int k = 0; k < 6; ++k) {
    SCOPED_TRACE(names[k]);
    EXPECT_GT(sigma(k), 0.0);
    EXPECT_LT(sigma(k), k < 3 ? kMaxRotationSigmaDeg : kMaxTranslationSigmaMm);
    EXPECT_LT(std::abs(error(k)), kMaxSigmas * sigma(k))
        << "error " << error.transpose() << " (deg, mm), sigma "
        << sigma.transpose();
  }
}

// The same for the transform and the sigmas the run printed; returns the
// transform.
Rigid3 ExpectTruthWithinPrintedSigmas(const RunResult& r, const Rigid3& truth) {
  const std::optional<Rigid3> estimate = PrintedTransform(r.out);
  const std::optional<Vector6d> sigma = PrintedSigmas(r.out);
  EXPECT_TRUE(estimate.has_value()) << r.out;
  EXPECT_TRUE(sigma.has_value()) << r.out;
  if (!estimate || !sigma) return Rigid3();
  ExpectTruthWithinSigmas(*estimate, *sigma, truth);
  return *estimate;
}

// The 1-sigma of a registration.yaml record (deg about the target axes, mm).
Vector6d SigmasDegMm(const TransformRecord& record) {
  Vector6d sigma = Vector6d::Constant(std::numeric_limits<double>::infinity());
  if (!record.covariance) return sigma;
  sigma = record.covariance->diagonal().cwiseSqrt();
  sigma.head<3>() *= kRadToDeg;
  sigma.tail<3>() *= 1e3;
  return sigma;
}

std::vector<TransformRecord> ReadRecords(const fs::path& path) {
  const std::string yaml = ReadAll(path);
  std::vector<TransformRecord> records;
  std::string error;
  EXPECT_TRUE(TransformRecordsFromYaml(yaml, path.string(), &records, &error))
      << error;
  return records;
}

Rigid3 ReadTruth(const fs::path& clouds_dir) {
  const std::vector<TransformRecord> records =
      ReadRecords(clouds_dir / "ground_truth.yaml");
  EXPECT_EQ(records.size(), 1u);
  return records.empty() ? Rigid3() : records[0].transform;
}

PointCloud ReadCloud(const fs::path& path) {
  PointCloud cloud;
  std::string error;
  EXPECT_TRUE(
      ReadPointCloud(path.string(), PointCloudFormat::kAuto, &cloud, &error))
      << error;
  return cloud;
}

const nlohmann::json* FindMetric(const nlohmann::json& report,
                                 const std::string& name) {
  if (!report.contains("metrics")) return nullptr;
  for (const nlohmann::json& m : report["metrics"]) {
    if (m.value("name", "") == name) return &m;
  }
  return nullptr;
}

const nlohmann::json* FindTable(const nlohmann::json& report,
                                const std::string& name) {
  if (!report.contains("tables")) return nullptr;
  for (const nlohmann::json& t : report["tables"]) {
    if (t.value("name", "") == name) return &t;
  }
  return nullptr;
}

// The files in `dir` (none when it does not exist).
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    names.push_back(entry.path().filename().string());
  return names;
}

// `m` in calib_register's own numpy layout, every digit kept.
std::string NumpyText(const Eigen::Matrix4d& m) {
  std::string text = "[";
  char number[32];
  for (int row = 0; row < 4; ++row) {
    text += row == 0 ? "[" : " [";
    for (int col = 0; col < 4; ++col) {
      std::snprintf(number, sizeof(number), "%.17g", m(row, col));
      text += std::string(number) + (col < 3 ? ", " : "]");
    }
    text += row < 3 ? ",\n" : "]\n";
  }
  return text;
}

// A rough guess near `truth`: off by `angle_deg` about `axis` and by `shift`
// (m), inside the automatic cut-off (10 % of the ~1.2 m diagonal).
Rigid3 Perturbed(const Rigid3& truth,
                 double angle_deg,
                 const Eigen::Vector3d& axis,
                 const Eigen::Vector3d& shift) {
  return Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg * kDegToRad,
                                                     axis.normalized())),
                shift) *
         truth;
}

class CalibRegister : public calib::testing::TempDirTest {
 protected:
  static void SetUpTestSuite() {
    std::string pattern =
        (fs::temp_directory_path() / "calib_register_suite_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    suite_folder_ = pattern;
  }
  static void TearDownTestSuite() {
    fs::remove_all(suite_folder_);
    plain_run_.reset();
  }

  static std::string Quoted(const fs::path& path) {
    return ShellQuote(path.string());
  }
  static std::string Register(const std::string& args) {
    return ShellQuote(CALIB_REGISTER_BIN) + " " + args;
  }
  static RunResult RunRegister(const std::string& args) {
    return calib::testing::RunApp(Register(args));
  }
  static std::string Clouds(const fs::path& dir) {
    return "--source=" + Quoted(dir / "source.ply") +
           " --target=" + Quoted(dir / "target.ply");
  }

  // calib_synth --kind=clouds --num_points=kNumPoints `args` into `dir`.
  static void Synth(const fs::path& dir, const std::string& args) {
    const RunResult r = calib::testing::RunApp(
        ShellQuote(CALIB_SYNTH_BIN) + " --kind=clouds --num_points=" +
        std::to_string(kNumPoints) + " " + args + " --out_dir=" + Quoted(dir));
    EXPECT_EQ(r.status, 0) << r.err;
  }
  // Clouds several tests share, made on first use in the suite's folder.
  static fs::path SharedClouds(const std::string& name,
                               const std::string& args) {
    const fs::path dir = suite_folder_ / name;
    if (!fs::exists(dir / "ground_truth.yaml")) Synth(dir, args);
    return dir;
  }
  // The structured shape under the default transform, 1 mm noise.
  static fs::path StructuredClouds() {
    return SharedClouds("structured",
                        "--noise_m=" + std::to_string(kNoiseM) + " --seed=1");
  }
  // The plain command on StructuredClouds(), with --out_dir and
  // --write_aligned (the files are checked by one test, the printed matrix is
  // the reference of --invert in another): run once.
  static const RunResult& PlainRun() {
    if (!plain_run_) {
      const fs::path out = suite_folder_ / "plain_out";
      fs::create_directories(out);
      plain_run_ =
          RunRegister(Clouds(StructuredClouds()) + " --out_dir=" + Quoted(out) +
                      " --write_aligned");
    }
    return *plain_run_;
  }

  // Runs the shell command lines side by side (a few at a time: each process
  // start is mostly waiting), results in order.
  static std::vector<RunResult> RunAll(
      const std::vector<std::string>& command_lines,
      const std::string& working_dir) {
    std::vector<RunResult> results(command_lines.size());
    std::atomic<size_t> next{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([&] {
        for (size_t i = next++; i < command_lines.size(); i = next++)
          results[i] = calib::testing::RunApp(command_lines[i], working_dir);
      });
    }
    for (std::thread& thread : threads) thread.join();
    return results;
  }

  static inline fs::path suite_folder_;
  static inline std::optional<RunResult> plain_run_;
};

TEST_F(CalibRegister, PlainCommandRecoversTheTruthAndWritesEveryFile) {
  const fs::path clouds = StructuredClouds();
  const RunResult& r = PlainRun();
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  // The 4x4 first, then its direction.
  EXPECT_THAT(r.out, StartsWith("[["));
  EXPECT_THAT(r.out,
              HasSubstr("1.00000000]]\n"
                        "p_in_target = target_from_source * p_in_source\n"));
  const Rigid3 truth = ReadTruth(clouds);
  const Rigid3 estimate = ExpectTruthWithinPrintedSigmas(r, truth);
  EXPECT_THAT(r.out, Not(HasSubstr("Warnings")));
  const fs::path out = suite_folder_ / "plain_out";
  EXPECT_THAT(r.out,
              HasSubstr("/registration.yaml, report.json, report.html, "
                        "residual_histogram.png, clouds_before.png, "
                        "clouds_after.png, source_aligned.ply\n"));

  // registration.yaml: the printed transform (to its 8 decimals) and the
  // closed form's, each with a covariance whose sigmas are the printed ones.
  const std::vector<TransformRecord> records =
      ReadRecords(out / "registration.yaml");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].name, "target_from_source");
  EXPECT_EQ(records[1].name, "target_from_source_closed_form");
  EXPECT_LT((records[0].transform.ToMatrix4() - estimate.ToMatrix4())
                .cwiseAbs()
                .maxCoeff(),
            kPrintedMatrixTol);
  const std::optional<Vector6d> printed_sigma = PrintedSigmas(r.out);
  ASSERT_TRUE(printed_sigma.has_value());
  for (const TransformRecord& record : records) {
    SCOPED_TRACE(record.name);
    ASSERT_TRUE(record.covariance.has_value());
    const Vector6d sigma = SigmasDegMm(record);
    // Rounded to 4 (deg) and 3 (mm) decimals when printed.
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(sigma(k), (*printed_sigma)(k), k < 3 ? 6e-5 : 6e-4) << k;
    // Both within the bound of the truth too.
    const Vector6d error = PoseErrorDegMm(record.transform, truth);
    EXPECT_LT(error.cwiseQuotient(sigma).cwiseAbs().maxCoeff(), kMaxSigmas);
  }

  // report.json: fitness, the iterations and what stopped them, consistent
  // with the iteration table.
  const nlohmann::json report = nlohmann::json::parse(
      ReadAll(out / "report.json"), nullptr, /*allow_exceptions=*/false);
  ASSERT_FALSE(report.is_discarded());
  EXPECT_TRUE(report.contains("schema_version"));
  const nlohmann::json* fitness = FindMetric(report, "fitness");
  ASSERT_NE(fitness, nullptr);
  // Full overlap, no outliers: all but the source points past the target's
  // rim find a target point within the cut-off.
  EXPECT_GT((*fitness)["value"].get<double>(), 0.95);
  EXPECT_LE((*fitness)["value"].get<double>(), 1.0);
  EXPECT_NEAR((*fitness)["value"].get<double>(),
              *PrintedMetric(r.out, "fitness"),
              1e-4);
  const nlohmann::json* iterations = FindMetric(report, "iterations");
  const nlohmann::json* table = FindTable(report, "iterations");
  ASSERT_NE(iterations, nullptr);
  ASSERT_NE(table, nullptr);
  const int num_iterations = (*iterations)["value"].get<int>();
  EXPECT_GE(num_iterations, 2);
  EXPECT_LT(num_iterations, 60);  // converged: the default cap not reached
  ASSERT_EQ((*table)["rows"].size(), static_cast<size_t>(num_iterations));
  const std::string description = (*iterations).value("description", "");
  const std::vector<double> last = (*table)["rows"].back()["values"];
  const std::vector<double> previous =
      (*table)["rows"][num_iterations - 2]["values"];
  // Columns: max_distance_mm, correspondences, fitness, rmse_mm,
  // rotation_change_deg, translation_change_mm.
  // The default tolerances (docs/register.md): relative RMSE 1e-5; 6e-5 deg
  // and 1e-6 m.
  if (description == "ICP iterations; stopped by relative_rmse") {
    EXPECT_EQ(last[0], previous[0]);  // counted at a settled cut-off only
    EXPECT_LE(std::abs(previous[3] - last[3]), 1e-5 * previous[3]);
  } else {
    EXPECT_EQ(description, "ICP iterations; stopped by transform_change");
    EXPECT_LE(last[4], 6e-5);
    EXPECT_LE(last[5], 1e-3);
  }
  EXPECT_NE(FindTable(report, "starting_guesses"), nullptr);

  // report.html with the three pictures; the PNGs decode.
  const std::string html = ReadAll(out / "report.html");
  EXPECT_THAT(html, StartsWith("<!DOCTYPE html>"));
  for (const char* png :
       {"residual_histogram.png", "clouds_before.png", "clouds_after.png"}) {
    SCOPED_TRACE(png);
    const cv::Mat image = cv::imread((out / png).string());
    ASSERT_FALSE(image.empty());
    EXPECT_GE(image.cols, 200);
    EXPECT_GE(image.rows, 200);
  }
  size_t embedded = 0;
  for (size_t at = html.find("data:image/png;base64,"); at != std::string::npos;
       at = html.find("data:image/png;base64,", at + 1))
    ++embedded;
  EXPECT_EQ(embedded, 3u);

  // source_aligned.ply: the source under the printed transform (the clouds
  // are independent samplings here; the paired test below checks the
  // distances to the target).
  const PointCloud source = ReadCloud(clouds / "source.ply");
  const PointCloud aligned = ReadCloud(out / "source_aligned.ply");
  ASSERT_EQ(aligned.size(), source.size());
  double worst = 0.0;
  for (int i = 0; i < source.size(); ++i) {
    worst = std::max(worst,
                     (aligned.points[i] - estimate * source.points[i]).norm());
  }
  // 8 printed decimals of entries, points within ~1 m.
  EXPECT_LT(worst, 4 * kPrintedMatrixTol);
  EXPECT_THAT(Listing(out),
              ::testing::UnorderedElementsAre("registration.yaml",
                                              "report.json",
                                              "report.html",
                                              "residual_histogram.png",
                                              "clouds_before.png",
                                              "clouds_after.png",
                                              "source_aligned.ply"));
}

TEST_F(CalibRegister, PartialOverlapOutliersAndThirtyDegrees) {
  // 60 % overlap, 10 % outliers in each cloud, 30 deg and 27 cm
  // (rotation vector (10, -20, 20) deg), told --overlap=0.6.
  const fs::path clouds = folder_ / "clouds";
  Synth(clouds,
        "--noise_m=" + std::to_string(kNoiseM) +
            " --overlap=0.6 --outlier_fraction=0.1 "
            "--truth=0.1,-0.2,0.15,10,-20,20 --seed=2");
  const RunResult r =
      RunRegister(Clouds(clouds) + " --overlap=0.6 --ground_truth=" +
                  Quoted(clouds / "ground_truth.yaml"));
  ASSERT_EQ(r.status, 0) << r.err;
  const Rigid3 truth = ReadTruth(clouds);
  EXPECT_NEAR(truth.RotationVector().norm() * kRadToDeg, 30.0, 1e-9);
  const Rigid3 estimate = ExpectTruthWithinPrintedSigmas(r, truth);
  // --ground_truth: the printed errors are the ones of the printed transform.
  const std::optional<double> angle_deg =
      PrintedMetric(r.out, "refined_rotation_error_deg");
  const std::optional<double> distance_mm =
      PrintedMetric(r.out, "refined_translation_error_mm");
  ASSERT_TRUE(angle_deg && distance_mm) << r.out;
  EXPECT_NEAR(
      *angle_deg,
      RotationAngleBetween(estimate.rotation, truth.rotation) * kRadToDeg,
      1e-4);
  EXPECT_NEAR(*distance_mm,
              (estimate.translation - truth.translation).norm() * 1e3,
              1e-3);
  // Trimmed to the overlap: ceil(0.6 N) of the N source points are kept, and
  // (no low-fitness warning) nearly all of them within the cut-off.
  const std::optional<double> fitness = PrintedMetric(r.out, "fitness");
  ASSERT_TRUE(fitness.has_value());
  EXPECT_LE(*fitness, 0.6 + 1e-3);
  EXPECT_GT(*fitness, 0.55);
  EXPECT_THAT(r.out,
              Not(HasSubstr("of the source points have a target point")));
}

TEST_F(CalibRegister, KnownCorrespondencesGiveTheAnswerOfIcpOnPairedClouds) {
  const fs::path clouds = SharedClouds(
      "paired",
      "--paired --noise_m=" + std::to_string(kPairedNoiseM) + " --seed=3");
  const fs::path out = folder_ / "known";
  fs::create_directories(out);
  const std::vector<RunResult> runs =
      RunAll({Register(Clouds(clouds) + " --correspondences=known --out_dir=" +
                       Quoted(out) + " --write_aligned"),
              Register(Clouds(clouds) + " --metric=point_to_point")},
             "");
  const RunResult& known = runs[0];
  const RunResult& icp = runs[1];
  ASSERT_EQ(known.status, 0) << known.err;
  ASSERT_EQ(icp.status, 0) << icp.err;
  EXPECT_THAT(known.out, HasSubstr("calib_register --correspondences=known"));
  EXPECT_THAT(icp.out, HasSubstr("closed form: ICP, point-to-point"));
  const Rigid3 truth = ReadTruth(clouds);
  ExpectTruthWithinPrintedSigmas(icp, truth);
  // The known pairs' result and sigmas at full precision (registration.yaml:
  // the printed sigmas have 1-2 digits at this noise).
  const std::vector<TransformRecord> records =
      ReadRecords(out / "registration.yaml");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].name, "target_from_source");
  EXPECT_EQ(records[1].name, "target_from_source_closed_form");
  ASSERT_TRUE(records[0].covariance && records[1].covariance);
  const std::optional<Rigid3> known_estimate = PrintedTransform(known.out);
  ASSERT_TRUE(known_estimate.has_value());
  EXPECT_LT((records[0].transform.ToMatrix4() - known_estimate->ToMatrix4())
                .cwiseAbs()
                .maxCoeff(),
            kPrintedMatrixTol);
  ExpectTruthWithinSigmas(records[0].transform, SigmasDegMm(records[0]), truth);

  // The same answer: the two closed forms (the Matrices section of each).
  const std::string closed_form = "target_from_source (closed form) (4x4)";
  const std::optional<Rigid3> known_closed_form =
      PrintedTransform(known.out, closed_form);
  const std::optional<Rigid3> icp_closed_form =
      PrintedTransform(icp.out, closed_form);
  ASSERT_TRUE(known_closed_form && icp_closed_form);
  const Vector6d sigma = SigmasDegMm(records[1]);
  const Vector6d apart = PoseErrorDegMm(*icp_closed_form, *known_closed_form);
  EXPECT_LT(apart.cwiseQuotient(sigma).cwiseAbs().maxCoeff(), kSameAnswerSigmas)
      << "apart " << apart.transpose() << " (deg, mm), sigma "
      << sigma.transpose();

  // Known pairs write registration.yaml, the report (no cloud pictures) and
  // the aligned source, whose points lie on their partners within the noise:
  // each coordinate differs by the two points' noise (variance 2 sigma^2), so
  // the 3-D RMS is sqrt(6) sigma, to ~1 % over 4000 points.
  const PointCloud aligned = ReadCloud(out / "source_aligned.ply");
  const PointCloud target = ReadCloud(clouds / "target.ply");
  ASSERT_EQ(aligned.size(), target.size());
  double sum_squares = 0.0;
  for (int i = 0; i < target.size(); ++i)
    sum_squares += (aligned.points[i] - target.points[i]).squaredNorm();
  const double rms = std::sqrt(sum_squares / target.size());
  EXPECT_NEAR(rms / (std::sqrt(6.0) * kPairedNoiseM), 1.0, 0.05);
  EXPECT_THAT(Listing(out),
              ::testing::UnorderedElementsAre("registration.yaml",
                                              "report.json",
                                              "report.html",
                                              "source_aligned.ply"));
}

TEST_F(CalibRegister, InvertPrintsTheInverse) {
  const RunResult& forward = PlainRun();
  ASSERT_EQ(forward.status, 0) << forward.err;
  const RunResult r = RunRegister(Clouds(StructuredClouds()) + " --invert");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out,
              HasSubstr("1.00000000]]\n"
                        "p_in_source = source_from_target * p_in_target\n"));
  Eigen::Matrix4d a, b;
  ASSERT_TRUE(ParsePrintedMatrix(forward.out, 0, &a));
  ASSERT_TRUE(ParsePrintedMatrix(r.out, 0, &b));
  // The same registration, printed the other way round.
  EXPECT_LT((a * b - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(),
            kPrintedMatrixTol)
      << a << "\n"
      << b;
  EXPECT_TRUE(PrintedMetric(r.out, "rotation_sigma_about_source_x_deg"));
}

TEST_F(CalibRegister, CeresStepsFromA4x4InitFileAndTheSevenNumberInit) {
  const fs::path clouds = StructuredClouds();
  const Rigid3 truth = ReadTruth(clouds);
  // The 4x4 in the numpy layout calib_register prints, so that one run's
  // output can start another.
  const Rigid3 init_a = Perturbed(truth,
                                  5.0,
                                  Eigen::Vector3d(1, -2, 1),
                                  Eigen::Vector3d(0.02, -0.015, 0.015));
  const fs::path init_file = folder_ / "init.txt";
  WriteAll(init_file, NumpyText(init_a.ToMatrix4()));
  const Rigid3 init_b = Perturbed(truth,
                                  4.0,
                                  Eigen::Vector3d(-1, 1, 2),
                                  Eigen::Vector3d(-0.015, 0.02, 0.01));
  char seven[256];
  std::snprintf(seven,
                sizeof(seven),
                "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
                init_b.translation.x(),
                init_b.translation.y(),
                init_b.translation.z(),
                init_b.rotation.x(),
                init_b.rotation.y(),
                init_b.rotation.z(),
                init_b.rotation.w());
  const std::vector<RunResult> runs = RunAll(
      {Register(Clouds(clouds) + " --step=ceres --init=" + Quoted(init_file)),
       Register(Clouds(clouds) + " --init=" + ShellQuote(seven))},
      "");
  for (const RunResult& r : runs) {
    ASSERT_EQ(r.status, 0) << r.err;
    ExpectTruthWithinPrintedSigmas(r, truth);
    // The guess was used: no automatic starting guesses were tried.
    EXPECT_THAT(r.out, HasSubstr(", started from --init; stopped by "));
    EXPECT_THAT(r.out, Not(HasSubstr("starting_guesses")));
  }
  EXPECT_THAT(runs[0].out, HasSubstr("each a robust Ceres solve"));
  EXPECT_THAT(runs[1].out, HasSubstr("each a linearised 6x6 solve"));
}

TEST_F(CalibRegister, PlaneWarnsOfItsUnconstrainedDirections) {
  // The plane z = 0 of the target frame fixes its tilt and the offset along
  // its normal; it leaves the rotation about the normal and the two in-plane
  // translations free.
  const fs::path clouds = folder_ / "plane";
  Synth(clouds, "--shape=plane --noise_m=" + std::to_string(kNoiseM));
  const RunResult r = RunRegister(Clouds(clouds));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string warning = LineStartingWith(r.out, "  ! the geometry");
  EXPECT_THAT(warning, HasSubstr("leaves 3 directions unconstrained"));
  // "rotation about the axis (0.00, 0.00, -1.00) through (...)" and
  // "translation along (a, b, c)" twice: check the axes against z.
  const auto direction_after = [&](const std::string& key, size_t* from) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    const size_t at = warning.find(key, *from);
    if (at == std::string::npos) return v;
    *from = at + key.size();
    const size_t close = warning.find(')', *from);
    const std::string inside = warning.substr(*from, close - *from);
    const auto tokens = TokenizeNumericLine(inside);
    for (int k = 0; k < 3 && k < static_cast<int>(tokens.size()); ++k)
      ParseFiniteDouble(tokens[k], &v(k));
    return v;
  };
  size_t from = 0;
  const Eigen::Vector3d axis =
      direction_after("rotation about the axis (", &from);
  EXPECT_GT(std::abs(axis.z()), 0.99) << warning;
  from = 0;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d along = direction_after("translation along (", &from);
    EXPECT_GT(along.norm(), 0.99) << warning;
    EXPECT_LT(std::abs(along.z()), 0.05) << warning;
  }
  // What the plane does fix is right: its normal and its offset (1 mm noise
  // over 4000 points: ~0.005 deg and ~0.02 mm; bounds 10x those). The normal
  // up to its sign: a half turn about an in-plane axis maps the plane onto
  // itself, so ICP may land on either side (which one depends on the guess).
  const std::optional<Rigid3> estimate = PrintedTransform(r.out);
  ASSERT_TRUE(estimate.has_value());
  const Rigid3 error = *estimate * ReadTruth(clouds).Inverse();
  const Eigen::Vector3d normal = error.rotation * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, std::abs(normal.z()))) * kRadToDeg, 0.05);
  EXPECT_LT(std::abs(error.translation.z()) * 1e3, 0.25);
}

TEST_F(CalibRegister, BadInputExitsWithItsStatusAndMessageAndWritesNothing) {
  const fs::path clouds = StructuredClouds();
  const fs::path paired = SharedClouds(
      "paired",
      "--paired --noise_m=" + std::to_string(kPairedNoiseM) + " --seed=3");
  const std::string good = Clouds(clouds);
  const std::string source = (clouds / "source.ply").string();
  const std::string target = (clouds / "target.ply").string();

  // A binary PLY of 10 float vertices cut in the 5th (50 of 120 body bytes):
  // the reader names the byte where the file ends.
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 10\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n";
  const fs::path truncated = folder_ / "truncated.ply";
  WriteAll(truncated, header + std::string(50, '\0'));
  // An XYZ with a bad 3rd line.
  const fs::path bad_xyz = folder_ / "bad.xyz";
  WriteAll(bad_xyz, "0 0 0\n1 0 0\n0 1 zero\n0 0 1\n");
  // A transform YAML without target_from_source.
  TransformRecord other;
  other.name = "robot_from_camera";
  const fs::path other_yaml = folder_ / "other.yaml";
  WriteAll(other_yaml, TransformRecordsToYaml({other}));
  // 100 of the paired target's points: not the source's count.
  PointCloud few = ReadCloud(paired / "target.ply");
  few.points.resize(100);
  const fs::path few_xyz = folder_ / "few.xyz";
  WriteAll(few_xyz, PointCloudToXyz(few));

  struct Case {
    std::string args;  // shell text, before --out_dir
    int status;
    std::vector<std::string> messages;
  };
  const std::vector<Case> cases = {
      {"--target=" + ShellQuote(target), 2, {"--source is required"}},
      {"--source=" + Quoted(folder_ / "nope.ply") +
           " --target=" + ShellQuote(target),
       2,
       {"--source: '" + (folder_ / "nope.ply").string() + "' does not exist"}},
      {good + " --metric=foo",
       2,
       {"--metric must be point_to_plane or point_to_point, got 'foo'"}},
      {good + " --overlap=0", 2, {"--overlap must be in (0, 1]"}},
      {good + " --overlap=1.5", 2, {"--overlap must be in (0, 1]"}},
      {good + " --max_iterations=0", 2, {"--max_iterations"}},
      {good + " --init=garbage", 2, {"--init: ", "'garbage' is not a number"}},
      {good + " --init=1,2,3,4,5",
       2,
       {"--init: expected 16 numbers (a 4x4 matrix) or 7", "found 5"}},
      {"--source=" + Quoted(truncated) + " --target=" + ShellQuote(target),
       1,
       {truncated.string() + ": byte " + std::to_string(header.size() + 50) +
        ": "}},
      {"--source=" + ShellQuote(source) + " --target=" + Quoted(bad_xyz),
       1,
       {bad_xyz.string() + ":3: "}},
      {good + " --ground_truth=" + Quoted(other_yaml),
       1,
       {other_yaml.string() + ": no target_from_source"}},
      {good + " --correspondences=known --metric=point_to_point",
       2,
       {"--metric applies to --correspondences=nearest only"}},
      {"--source=" + Quoted(paired / "source.ply") +
           " --target=" + Quoted(few_xyz) + " --correspondences=known",
       1,
       {"--correspondences=known needs clouds of the same size",
        (paired / "source.ply").string() + " has 4000 points",
        few_xyz.string() + " 100"}},
  };
  // Each run in an empty working folder with its own empty --out_dir; the
  // last, --write_aligned without --out_dir, in the working folder.
  const fs::path cwd = folder_ / "cwd";
  fs::create_directories(cwd);
  std::vector<std::string> command_lines;
  for (size_t i = 0; i < cases.size(); ++i) {
    const fs::path out = folder_ / ("out" + std::to_string(i));
    fs::create_directories(out);
    command_lines.push_back(
        Register(cases[i].args + " --out_dir=" + Quoted(out)));
  }
  command_lines.push_back(Register(good + " --write_aligned"));
  const std::vector<RunResult> runs = RunAll(command_lines, cwd.string());
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].args);
    EXPECT_EQ(runs[i].status, cases[i].status) << runs[i].err;
    for (const std::string& message : cases[i].messages)
      EXPECT_THAT(runs[i].err, HasSubstr(message));
    EXPECT_EQ(runs[i].out, "");
    EXPECT_THAT(Listing(folder_ / ("out" + std::to_string(i))),
                ::testing::IsEmpty());
  }
  EXPECT_EQ(runs.back().status, 2);
  EXPECT_THAT(runs.back().err, HasSubstr("--write_aligned needs --out_dir"));
  EXPECT_EQ(runs.back().out, "");
  EXPECT_THAT(Listing(cwd), ::testing::IsEmpty());
}

// Degenerate input is named by its geometric condition and its file, not by
// what it makes fail later ("sets that do not correspond", "give --init").
TEST_F(CalibRegister, DegenerateInputNamesTheConditionAndTheCloud) {
  const fs::path clouds = StructuredClouds();
  // 50 points on a line, rounded to 0.1 mm (off the exact line by rounding),
  // and the same points moved: paired, nearly collinear.
  const Eigen::Vector3d direction(0.3, 0.7, 0.2);
  const Rigid3 moved(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(0.1, -0.2, 0.3));
  PointCloud line_source, line_target;
  const auto round = [](const Eigen::Vector3d& p) {
    return Eigen::Vector3d((p * 1e4).array().round() / 1e4);
  };
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p =
        Eigen::Vector3d(0.01, 0, 0.5) + 0.0137 * i * direction;
    line_source.points.push_back(round(p));
    line_target.points.push_back(round(moved * p));
  }
  const fs::path line_xyz = folder_ / "line.xyz";
  const fs::path line_moved_xyz = folder_ / "line_moved.xyz";
  WriteAll(line_xyz, PointCloudToXyz(line_source));
  WriteAll(line_moved_xyz, PointCloudToXyz(line_target));
  const fs::path plane = folder_ / "plane";
  Synth(plane, "--shape=plane --noise_m=" + std::to_string(kNoiseM));

  struct Case {
    std::string args;
    int status;
    std::vector<std::string> messages;  // in stderr (status 1) or stdout
    std::string absent;                 // in neither
  };
  const std::vector<Case> cases = {
      {"--source=" + Quoted(line_xyz) + " --target=" + Quoted(line_moved_xyz) +
           " --correspondences=known",
       1,
       {line_xyz.string() + " -> " + line_moved_xyz.string() +
            ": cannot register: ",
        "points are nearly collinear (principal spreads "},
       "do not correspond"},
      {Clouds(clouds) + " --voxel_size=10",
       1,
       {"the voxel size 10 m ", "give a smaller voxel size"},
       "--init"},
      {"--source=" + Quoted(line_xyz) +
           " --target=" + Quoted(clouds / "target.ply"),
       1,
       {"the source cloud " + line_xyz.string() +
        " is collinear (principal spreads "},
       "correspondences are degenerate"},
      {Clouds(plane) + " --metric=point_to_point",
       0,
       {"  ! the source cloud " + (plane / "source.ply").string() +
        " is planar (principal spreads "},
       ""},
      {Clouds(clouds) + " --metric=point_to_point", 0, {}, "is planar"},
  };
  std::vector<std::string> command_lines;
  for (const Case& c : cases) command_lines.push_back(Register(c.args));
  const std::vector<RunResult> runs = RunAll(command_lines, folder_.string());
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].args);
    EXPECT_EQ(runs[i].status, cases[i].status) << runs[i].err;
    const std::string& text = cases[i].status == 0 ? runs[i].out : runs[i].err;
    for (const std::string& message : cases[i].messages)
      EXPECT_THAT(text, HasSubstr(message));
    if (!cases[i].absent.empty()) {
      EXPECT_THAT(runs[i].out + runs[i].err, Not(HasSubstr(cases[i].absent)));
    }
  }
  EXPECT_THAT(runs.back().out, Not(HasSubstr("collinear")));
}

// --write_aligned would write source_aligned.ply over the --source of that
// name in --out_dir (also through a symbolic link): a usage error before any
// work, the source untouched, nothing written.
TEST_F(CalibRegister, AnOutputThatWouldReplaceAnInputIsRefusedUpFront) {
  const fs::path clouds = StructuredClouds();
  const fs::path out_a = folder_ / "out_a";
  const fs::path out_b = folder_ / "out_b";
  fs::create_directories(out_a);
  fs::create_directories(out_b);
  fs::copy_file(clouds / "source.ply", out_a / "source_aligned.ply");
  fs::create_symlink(clouds / "target.ply", out_b / "registration.yaml");
  const std::string source_bytes = ReadAll(out_a / "source_aligned.ply");
  const std::vector<RunResult> runs =
      RunAll({Register("--source=" + Quoted(out_a / "source_aligned.ply") +
                       " --target=" + Quoted(clouds / "target.ply") +
                       " --write_aligned --out_dir=" + Quoted(out_a)),
              Register(Clouds(clouds) + " --out_dir=" + Quoted(out_b))},
             folder_.string());
  EXPECT_EQ(runs[0].status, 2) << runs[0].err;
  EXPECT_THAT(runs[0].err,
              HasSubstr("--out_dir's source_aligned.ply '" +
                        (out_a / "source_aligned.ply").string() +
                        "' is the input --source"));
  EXPECT_THAT(runs[0].err, HasSubstr("it would be overwritten"));
  EXPECT_EQ(runs[1].status, 2) << runs[1].err;
  EXPECT_THAT(runs[1].err,
              HasSubstr("--out_dir's registration.yaml '" +
                        (out_b / "registration.yaml").string() +
                        "' is the input --target"));
  for (const RunResult& run : runs) EXPECT_EQ(run.out, "");
  EXPECT_EQ(ReadAll(out_a / "source_aligned.ply"), source_bytes);
  EXPECT_TRUE(fs::is_symlink(out_b / "registration.yaml"));
  EXPECT_THAT(Listing(out_a), ::testing::ElementsAre("source_aligned.ply"));
  EXPECT_THAT(Listing(out_b), ::testing::ElementsAre("registration.yaml"));
}

}  // namespace
}  // namespace calib
