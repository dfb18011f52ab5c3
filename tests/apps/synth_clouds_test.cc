// End-to-end tests of calib_synth --kind=clouds: the binary is run as a user
// would run it, and exit status, messages and the written files (source and
// target clouds, ground_truth.yaml, the outlier lists) are checked.
// The binary is CALIB_SYNTH_BIN, set by tests/apps/CMakeLists.txt.
#include "core/geometry/point_cloud.h"
#include "core/geometry/rigid3.h"
#include "core/io/point_cloud_io.h"
#include "core/io/transform_yaml.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace calib {
namespace {

using calib::testing::ReadAll;
using calib::testing::RunResult;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

class SynthClouds : public calib::testing::TempDirTest {
 protected:
  // args is shell text (quoted by the caller).
  RunResult Synth(const std::string& args) {
    return calib::testing::RunApp(calib::testing::ShellQuote(CALIB_SYNTH_BIN) +
                                  " --kind=clouds " + args);
  }
  std::string OutDir(const std::string& name = "out") const {
    return "--out_dir='" + (folder_ / name).string() + "'";
  }
};

PointCloud ReadCloud(const fs::path& path) {
  PointCloud cloud;
  std::string error;
  EXPECT_TRUE(
      ReadPointCloud(path.string(), PointCloudFormat::kAuto, &cloud, &error))
      << error;
  return cloud;
}

std::vector<TransformRecord> ReadTruth(const fs::path& path) {
  std::vector<TransformRecord> records;
  std::string error;
  EXPECT_TRUE(
      TransformRecordsFromYaml(ReadAll(path), path.string(), &records, &error))
      << error;
  return records;
}

std::vector<int> ReadIndices(const fs::path& path) {
  std::istringstream in(ReadAll(path));
  std::vector<int> indices;
  int k;
  while (in >> k) indices.push_back(k);
  return indices;
}

TEST_F(SynthClouds, PlaneCloudsReadBackOnThePlaneOfTheTruth) {
  // The plane (z = 0 in the target frame), 2 mm noise, 10 % outliers, a
  // given truth (rotation vector in degrees), ASCII and binary PLY.
  for (const bool binary : {false, true}) {
    SCOPED_TRACE(binary);
    const std::string name = binary ? "binary" : "ascii";
    const RunResult r = Synth(
        "--shape=plane --num_points=1000 --noise_m=0.002 "
        "--outlier_fraction=0.1 --truth=0.1,-0.2,0.3,10,-20,30 --seed=3 " +
        std::string(binary ? "--binary " : "") + OutDir(name));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("wrote 1000 source points (100 outliers)"));
    const fs::path dir = folder_ / name;
    EXPECT_EQ(ReadAll(dir / "source.ply").substr(0, 4), "ply\n");
    EXPECT_THAT(ReadAll(dir / "source.ply"),
                HasSubstr(binary ? "format binary_little_endian 1.0"
                                 : "format ascii 1.0"));
    const PointCloud source = ReadCloud(dir / "source.ply");
    const PointCloud target = ReadCloud(dir / "target.ply");
    ASSERT_EQ(source.size(), 1000);
    ASSERT_EQ(target.size(), 1000);
    EXPECT_FALSE(source.has_normals());

    const std::vector<TransformRecord> truth =
        ReadTruth(dir / "ground_truth.yaml");
    ASSERT_EQ(truth.size(), 1u);
    EXPECT_EQ(truth[0].name, "target_from_source");
    const Rigid3 expected(
        QuaternionFromRotationVector(Eigen::Vector3d(10.0, -20.0, 30.0) * kDeg),
        Eigen::Vector3d(0.1, -0.2, 0.3));
    EXPECT_LT(
        RotationAngleBetween(truth[0].transform.rotation, expected.rotation),
        1e-12);
    EXPECT_LT((truth[0].transform.translation - expected.translation).norm(),
              1e-12);

    // round(0.1 * 1000) outliers per cloud, 0-based, ascending; every other
    // point of either cloud is within 6 sigma of the plane z = 0 of the target
    // frame once mapped by the truth.
    for (const auto& [cloud, list, to_target] :
         {std::make_tuple(&source, "source_outliers.txt", truth[0].transform),
          std::make_tuple(&target, "target_outliers.txt", Rigid3())}) {
      const std::vector<int> outliers = ReadIndices(dir / list);
      ASSERT_EQ(outliers.size(), 100u) << list;
      std::vector<bool> is_outlier(cloud->size(), false);
      for (size_t k = 0; k < outliers.size(); ++k) {
        ASSERT_GE(outliers[k], 0);
        ASSERT_LT(outliers[k], cloud->size());
        if (k > 0) {
          ASSERT_GT(outliers[k], outliers[k - 1]);
        }
        is_outlier[outliers[k]] = true;
      }
      int far_outliers = 0;
      for (int i = 0; i < cloud->size(); ++i) {
        const double z = (to_target * cloud->points[i]).z();
        if (is_outlier[i]) {
          far_outliers += std::abs(z) > 6.0 * 0.002;
        } else {
          EXPECT_LT(std::abs(z), 6.0 * 0.002) << list << " " << i;
        }
      }
      // Uniform in a box ~0.5 m thick: under 5 % within 12 mm of the plane.
      EXPECT_GE(far_outliers, 85) << list;
    }
  }
}

TEST_F(SynthClouds, PairedXyzCorrespondsAndTheDefaultTruthIsWritten) {
  const RunResult r =
      Synth("--num_points=500 --paired --noise_m=0 --format=xyz --scale=2 " +
            OutDir());
  ASSERT_EQ(r.status, 0) << r.err;
  const fs::path dir = folder_ / "out";
  EXPECT_FALSE(fs::exists(dir / "source.ply"));
  const PointCloud source = ReadCloud(dir / "source.xyz");
  const PointCloud target = ReadCloud(dir / "target.xyz");
  ASSERT_EQ(source.size(), 500);
  ASSERT_EQ(target.size(), 500);
  const std::vector<TransformRecord> truth =
      ReadTruth(dir / "ground_truth.yaml");
  ASSERT_EQ(truth.size(), 1u);
  // DefaultCloudTransform(): 20 deg, (0.08, -0.05, 0.06) m.
  EXPECT_NEAR(truth[0].transform.RotationVector().norm(), 20.0 * kDeg, 1e-12);
  EXPECT_LT(
      (truth[0].transform.translation - Eigen::Vector3d(0.08, -0.05, 0.06))
          .norm(),
      1e-12);
  // Noise-free and paired: target i is the truth times source i (the text
  // round-trips exactly); the structured shape at scale 2 spans x in [-1, 1].
  double max_abs_x = 0.0;
  for (int i = 0; i < 500; ++i) {
    ASSERT_LT((truth[0].transform * source.points[i] - target.points[i]).norm(),
              1e-12);
    max_abs_x = std::max(max_abs_x, std::abs(target.points[i].x()));
  }
  EXPECT_LE(max_abs_x, 1.0 + 1e-12);
  EXPECT_GT(max_abs_x, 0.9);
  EXPECT_EQ(ReadAll(dir / "source_outliers.txt"), "");
  EXPECT_EQ(ReadAll(dir / "target_outliers.txt"), "");
}

TEST_F(SynthClouds, OverlapCutsBothCloudsAndTheSeedRepeats) {
  ASSERT_EQ(Synth("--shape=cylinder --num_points=2000 --overlap=0.5 --seed=4 " +
                  OutDir("a"))
                .status,
            0);
  ASSERT_EQ(Synth("--shape=cylinder --num_points=2000 --overlap=0.5 --seed=4 " +
                  OutDir("b"))
                .status,
            0);
  ASSERT_EQ(Synth("--shape=cylinder --num_points=2000 --overlap=0.5 --seed=5 " +
                  OutDir("c"))
                .status,
            0);
  EXPECT_EQ(ReadAll(folder_ / "a/source.ply"),
            ReadAll(folder_ / "b/source.ply"));
  EXPECT_EQ(ReadAll(folder_ / "a/target.ply"),
            ReadAll(folder_ / "b/target.ply"));
  EXPECT_NE(ReadAll(folder_ / "a/target.ply"),
            ReadAll(folder_ / "c/target.ply"));
  // Each keeps (1 + 0.5) / 2 of 2000, up to the binomial spread (~20).
  const PointCloud source = ReadCloud(folder_ / "a/source.ply");
  const PointCloud target = ReadCloud(folder_ / "a/target.ply");
  EXPECT_NEAR(source.size(), 1500, 100);
  EXPECT_NEAR(target.size(), 1500, 100);
}

TEST_F(SynthClouds, BadFlagsAreNamedAndNothingIsWritten) {
  for (const auto& [args, message] :
       std::vector<std::pair<std::string, std::string>>{
           {"--shape=sphere", "--shape must be structured, plane or cylinder"},
           {"--num_points=0", "--num_points"},
           {"--overlap=0", "--overlap"},
           {"--overlap=0.5 --paired", "--paired needs --overlap=1"},
           {"--noise_m=-0.1", "--noise_m"},
           {"--outlier_fraction=1", "--outlier_fraction"},
           {"--scale=0", "--scale"},
           {"--format=pcd", "--format must be ply or xyz"},
           {"--format=xyz --binary", "--binary needs --format=ply"},
           {"--truth=1,2,3", "--truth needs 7 numbers"},
           {"--num_pairs=10", "--num_pairs is not used by --kind=clouds"},
       }) {
    SCOPED_TRACE(args);
    const RunResult r = Synth(args + " " + OutDir("bad"));
    EXPECT_EQ(r.status, 2);
    EXPECT_THAT(r.err, HasSubstr(message));
  }
  EXPECT_FALSE(fs::exists(folder_ / "bad"));
  const RunResult r = Synth("--num_points=10");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--out_dir is required"));
}

}  // namespace
}  // namespace calib
