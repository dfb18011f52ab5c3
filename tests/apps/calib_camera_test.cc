// End-to-end tests of calib_camera: the binary is run as a user would run it
// on images rendered by calib_synth --kind=board_images (known ground truth),
// on a synthetic video, on ChArUco views warped here with known homographies,
// on OpenCV's sample images when installed, and on bad input. Exit status,
// messages and the written files (ost.yaml, camera.yaml, report.json,
// report.html, pictures) are checked; estimates are compared with the truth
// within a multiple of the sigmas the app reports.
//
// The synthetic chessboard views (20 views, ~5-10 s to render) and their
// calibration are made once for the whole binary (SharedData()).
#include "core/detect/board.h"
#include "core/detect/charuco.h"
#include "core/io/camera_yaml.h"
#include "core/io/corners_io.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

using calib::testing::ReadAll;
using calib::testing::WriteAll;

namespace fs = std::filesystem;
using calib::testing::RunApp;
using calib::testing::RunResult;
using ::testing::HasSubstr;
using ::testing::Not;

// Estimates must be within this many of the app's reported 1-sigma of the
// truth: a wrong model, convention (pixel centre, corner order) or a biased
// detector is many sigmas off, while an honest fit is within 4 sigma with
// probability 0.99994 per parameter.
constexpr double kSigmas = 4.0;

RunResult RunCamera(std::vector<std::string> args) {
  args.insert(args.begin(), CALIB_CAMERA_BIN);
  return RunApp(args);
}

RunResult RunSynth(std::vector<std::string> args) {
  args.insert(args.begin(), CALIB_SYNTH_BIN);
  return RunApp(args);
}

std::string Flag(const std::string& name, const fs::path& value) {
  return "--" + name + "=" + value.string();
}

// True when `folder` holds no file (or does not exist).
bool NoFilesIn(const fs::path& folder) {
  std::error_code ec;
  return !fs::exists(folder, ec) || fs::is_empty(folder, ec);
}

// The model parameters calib_synth rendered with (ground_truth.yaml).
std::map<std::string, double> ReadTruth(const fs::path& ground_truth) {
  const YAML::Node root = YAML::LoadFile(ground_truth.string());
  const auto names = root["calib_param_names"].as<std::vector<std::string>>();
  const auto values = root["calib_params"].as<std::vector<double>>();
  std::map<std::string, double> truth;
  for (size_t i = 0; i < names.size() && i < values.size(); ++i) {
    truth[names[i]] = values[i];
  }
  return truth;
}

// What one calibration run wrote.
struct Fit {
  bool ok = false;
  nlohmann::json report;
  CameraInfo ost;
  // report.json "values" by name ("fx", "k1"; " (fixed)" removed).
  std::map<std::string, double> refined;
  std::map<std::string, double> sigma;  // refined_sigma; absent when fixed
  double Metric(const std::string& name) const {
    for (const auto& metric : report["metrics"]) {
      if (metric["name"] == name && metric["value"].is_number())
        return metric["value"].get<double>();
    }
    ADD_FAILURE() << "report.json has no metric " << name;
    return NAN;
  }
  // The report.json "views" table rows: view name -> column -> value.
  std::map<std::string, std::map<std::string, double>> Views() const {
    std::map<std::string, std::map<std::string, double>> views;
    for (const auto& table : report["tables"]) {
      if (table["name"] != "views") continue;
      const auto columns = table["columns"].get<std::vector<std::string>>();
      for (const auto& row : table["rows"]) {
        for (size_t c = 0; c < columns.size(); ++c) {
          if (row["values"][c].is_number()) {
            views[row["label"].get<std::string>()][columns[c]] =
                row["values"][c].get<double>();
          }
        }
      }
    }
    return views;
  }
};

// `camera_file`: "ost.yaml" (ROS reader) or "camera.yaml" (OpenCV reader),
// read into Fit::ost.
Fit ReadFit(const fs::path& out_dir,
            const std::string& camera_file = "ost.yaml") {
  Fit fit;
  std::string error;
  const fs::path camera_path = out_dir / camera_file;
  const bool read =
      camera_file == "ost.yaml"
          ? CameraInfoFromRosYaml(
                ReadAll(camera_path), camera_path.string(), &fit.ost, &error)
          : CameraInfoFromOpenCvYaml(ReadAll(camera_path),
                                     camera_path.string(),
                                     &fit.ost,
                                     nullptr,
                                     &error);
  if (!read) {
    ADD_FAILURE() << error;
    return fit;
  }
  try {
    fit.report = nlohmann::json::parse(ReadAll(out_dir / "report.json"));
  } catch (const std::exception& e) {
    ADD_FAILURE() << "report.json: " << e.what();
    return fit;
  }
  for (const auto& value : fit.report["values"]) {
    std::string name = value["name"].get<std::string>();
    name = name.substr(0, name.find(' '));
    if (value["refined"].is_number())
      fit.refined[name] = value["refined"].get<double>();
    if (value["refined_sigma"].is_number())
      fit.sigma[name] = value["refined_sigma"].get<double>();
  }
  fit.ok = true;
  return fit;
}

// Every parameter of `truth` within kSigmas reported sigmas (each sigma > 0).
void ExpectWithinSigmas(const Fit& fit,
                        const std::map<std::string, double>& truth,
                        const std::vector<std::string>& names,
                        double sigmas = kSigmas) {
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    ASSERT_EQ(fit.refined.count(name), 1u);
    ASSERT_EQ(fit.sigma.count(name), 1u);
    ASSERT_EQ(truth.count(name), 1u);
    const double sigma = fit.sigma.at(name);
    EXPECT_GT(sigma, 0.0);
    EXPECT_LT(std::abs(fit.refined.at(name) - truth.at(name)), sigmas * sigma)
        << "refined " << fit.refined.at(name) << " truth " << truth.at(name)
        << " sigma " << sigma;
  }
}

// ost.yaml's parameters in the model's order (fx, fy, cx, cy, distortion).
std::vector<double> Params(const CameraInfo& info) {
  std::vector<double> p = {info.camera_matrix(0, 0),
                           info.camera_matrix(1, 1),
                           info.camera_matrix(0, 2),
                           info.camera_matrix(1, 2)};
  p.insert(p.end(),
           info.distortion_coefficients.begin(),
           info.distortion_coefficients.end());
  return p;
}

// The number after `prefix` in `text`, NAN when absent.
double NumberAfter(const std::string& text, const std::string& prefix) {
  const size_t pos = text.find(prefix);
  if (pos == std::string::npos) return NAN;
  return std::strtod(text.c_str() + pos + prefix.size(), nullptr);
}

const std::vector<std::string> kRadtanChecked = {
    "fx", "fy", "cx", "cy", "k1", "k2"};

// ---- Data shared by the whole binary ---------------------------------------

// 20 chessboard views of calib_synth's default radtan5 camera and their
// calibration with calib_camera's defaults (--save_corners too).
struct SharedData {
  fs::path root;
  fs::path images;       // root/images: view_*.png, ground_truth.yaml
  fs::path out;          // root/out: calib_camera --images=images
  fs::path corners;      // root/corners/corners.vnl (no image next to it)
  RunResult synth, run;  // what the two apps printed
  std::string error;     // why the data could not be made; empty = fine
  ~SharedData() {
    std::error_code ec;
    if (!root.empty()) fs::remove_all(root, ec);
  }
};

const SharedData& Shared() {
  static const std::unique_ptr<SharedData> data = [] {
    auto d = std::make_unique<SharedData>();
    std::string pattern =
        (fs::temp_directory_path() / "calib_camera_test_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      d->error = "mkdtemp failed";
      return d;
    }
    d->root = pattern;
    d->images = d->root / "images";
    d->out = d->root / "out";
    d->corners = d->root / "corners" / "corners.vnl";
    fs::create_directories(d->corners.parent_path());
    d->synth = RunSynth({"--kind=board_images",
                         "--num_views=20",
                         "--seed=11",
                         Flag("out_dir", d->images)});
    if (d->synth.status != 0) {
      d->error = "calib_synth failed: " + d->synth.err;
      return d;
    }
    d->run = RunCamera({Flag("images", d->images),
                        "--board=chessboard:9x6:0.025",
                        Flag("save_corners", d->corners),
                        Flag("out_dir", d->out)});
    if (d->run.status != 0) {
      d->error = "calib_camera --images failed (" +
                 std::to_string(d->run.status) + "): " + d->run.err;
    }
    return d;
  }();
  return *data;
}

// A fixture whose suite makes the shared data first (SetUpTestSuite), and a
// fresh temporary folder per test.
class CalibCamera : public calib::testing::TempDirTest {
 protected:
  static void SetUpTestSuite() { Shared(); }
  void SetUp() override {
    calib::testing::TempDirTest::SetUp();
    ASSERT_EQ(Shared().error, "");
  }
  const SharedData& shared() const { return Shared(); }
};

// ---- 1. Images end to end
// ----------------------------------------------------

// The top-level keys of a YAML text, in order.
std::vector<std::string> TopLevelKeys(const std::string& yaml) {
  std::vector<std::string> keys;
  std::istringstream in(yaml);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == ' ' || line[0] == '#' || line[0] == '%')
      continue;
    const size_t colon = line.find(':');
    if (colon != std::string::npos) keys.push_back(line.substr(0, colon));
  }
  return keys;
}

TEST_F(CalibCamera, ImagesRecoverTheTruthAndWriteEveryFile) {
  const RunResult& r = shared().run;
  EXPECT_THAT(r.out, HasSubstr("Closed form vs refined"));
  EXPECT_THAT(r.out, HasSubstr("wrote"));
  const fs::path out = shared().out;
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  const auto truth = ReadTruth(shared().images / "ground_truth.yaml");
  ExpectWithinSigmas(fit, truth, kRadtanChecked);
  // The sigmas are those of a well-constrained fit (20 views, ~0.05 px
  // corners): far below a pixel for fx, so "within 4 sigma" means something.
  EXPECT_LT(fit.sigma.at("fx"), 1.0);
  EXPECT_EQ(fit.Views().size(), 20u);

  // ost.yaml: the same numbers as report.json, ROS keys in ROS order.
  const std::string ost_text = ReadAll(out / "ost.yaml");
  EXPECT_EQ(TopLevelKeys(ost_text),
            (std::vector<std::string>{"image_width",
                                      "image_height",
                                      "camera_name",
                                      "camera_matrix",
                                      "distortion_model",
                                      "distortion_coefficients",
                                      "rectification_matrix",
                                      "projection_matrix"}));
  const CameraInfo& ost = fit.ost;
  EXPECT_EQ(ost.image_width, 640);
  EXPECT_EQ(ost.image_height, 480);
  EXPECT_EQ(ost.camera_name, "camera");
  EXPECT_EQ(ost.distortion_model, "plumb_bob");
  ASSERT_EQ(ost.distortion_coefficients.size(), 5u);
  EXPECT_EQ(ost.camera_matrix(0, 0), fit.refined.at("fx"));
  EXPECT_EQ(ost.camera_matrix(1, 1), fit.refined.at("fy"));
  EXPECT_EQ(ost.camera_matrix(0, 2), fit.refined.at("cx"));
  EXPECT_EQ(ost.camera_matrix(1, 2), fit.refined.at("cy"));
  EXPECT_EQ(ost.distortion_coefficients[0], fit.refined.at("k1"));
  EXPECT_EQ(ost.distortion_coefficients[1], fit.refined.at("k2"));
  EXPECT_EQ(ost.rectification_matrix, Eigen::Matrix3d::Identity());
  Eigen::Matrix<double, 3, 4> projection = Eigen::Matrix<double, 3, 4>::Zero();
  projection.leftCols<3>() = ost.camera_matrix;
  EXPECT_EQ(ost.projection_matrix, projection);

  // camera.yaml: OpenCV reads it, same K.
  cv::FileStorage storage((out / "camera.yaml").string(),
                          cv::FileStorage::READ);
  ASSERT_TRUE(storage.isOpened());
  cv::Mat camera_matrix;
  storage["camera_matrix"] >> camera_matrix;
  ASSERT_EQ(camera_matrix.rows, 3);
  ASSERT_EQ(camera_matrix.cols, 3);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_DOUBLE_EQ(camera_matrix.at<double>(i, j), ost.camera_matrix(i, j))
          << i << "," << j;
    }
  }
  EXPECT_GT(static_cast<double>(storage["avg_reprojection_error"]), 0.0);

  // report.html embeds the pictures; each picture decodes.
  EXPECT_THAT(ReadAll(out / "report.html"),
              HasSubstr("data:image/png;base64,"));
  std::vector<std::string> pictures = {"residuals.png",
                                       "per_view_rms.png",
                                       "coverage.png",
                                       "distortion.png",
                                       "uncertainty.png"};
  for (const auto& image : fit.report["images"]) {
    pictures.push_back(image["path"].get<std::string>());
  }
  int view_pictures = 0;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("view_", 0) == 0 && entry.path().extension() == ".png") {
      ++view_pictures;
      pictures.push_back(name);
    }
  }
  EXPECT_GT(view_pictures, 0);
  for (const std::string& name : pictures) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(fs::is_regular_file(out / name));
    EXPECT_FALSE(
        cv::imread((out / name).string(), cv::IMREAD_UNCHANGED).empty());
  }
}

// ---- 2. Corners file
// ----------------------------------------------------------

void ExpectSameParams(const CameraInfo& a, const CameraInfo& b) {
  const std::vector<double> pa = Params(a), pb = Params(b);
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    // Corners read back exactly (shortest round-trip text): the same problem,
    // solved again; only the solver's round-off may differ.
    EXPECT_NEAR(pa[i], pb[i], 1e-9 * std::max(1.0, std::abs(pb[i])))
        << "param " << i;
  }
}

TEST_F(CalibCamera, SavedCornersGiveTheSameIntrinsics) {
  ASSERT_TRUE(fs::is_regular_file(shared().corners));
  EXPECT_THAT(shared().run.err,
              HasSubstr("wrote " + shared().corners.string()));
  const Fit images_fit = ReadFit(shared().out);
  ASSERT_TRUE(images_fit.ok);

  // With --image_size: the images are not needed.
  const fs::path out = folder_ / "out";
  RunResult r = RunCamera({Flag("corners", shared().corners),
                           "--image_size=640x480",
                           "--board=chessboard:9x6:0.025",
                           Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  ExpectSameParams(fit.ost, images_fit.ost);

  // Without it, and no image next to the file: a usage error naming the flag.
  const fs::path out2 = folder_ / "out2";
  r = RunCamera({Flag("corners", shared().corners),
                 "--board=chessboard:9x6:0.025",
                 Flag("out_dir", out2)});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--image_size"));
  EXPECT_TRUE(NoFilesIn(out2));

  // The file next to the images: their size is read from them.
  const fs::path with_images = folder_ / "with_images";
  fs::create_directories(with_images);
  for (const auto& entry : fs::directory_iterator(shared().images)) {
    if (entry.path().extension() == ".png")
      fs::copy_file(entry.path(), with_images / entry.path().filename());
  }
  fs::copy_file(shared().corners, with_images / "corners.vnl");
  const fs::path out3 = folder_ / "out3";
  r = RunCamera({Flag("corners", with_images / "corners.vnl"),
                 "--board=chessboard:9x6:0.025",
                 Flag("out_dir", out3)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit fit3 = ReadFit(out3);
  ASSERT_TRUE(fit3.ok);
  EXPECT_EQ(fit3.ost.image_width, 640);
  EXPECT_EQ(fit3.ost.image_height, 480);
  ExpectSameParams(fit3.ost, images_fit.ost);
}

// The pictures (drawn and encoded over --threads threads, the view pictures
// over the images read on those threads) are the same files, byte for byte,
// on 1 and 3 threads. (The solve itself also runs on --threads: ost.yaml may
// differ in the last digits, so it is compared with the usual tolerance.)
TEST_F(CalibCamera, PicturesAreTheSameBytesOnOneAndThreeThreads) {
  const fs::path with_images = folder_ / "with_images";
  fs::create_directories(with_images);
  for (const auto& entry : fs::directory_iterator(shared().images)) {
    if (entry.path().extension() == ".png")
      fs::copy_file(entry.path(), with_images / entry.path().filename());
  }
  fs::copy_file(shared().corners, with_images / "corners.vnl");
  std::map<std::string, std::string> pictures[2];
  Fit fits[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path out = folder_ / ("out_threads_" + std::to_string(k));
    const RunResult r = RunCamera({Flag("corners", with_images / "corners.vnl"),
                                   "--board=chessboard:9x6:0.025",
                                   k == 0 ? "--threads=1" : "--threads=3",
                                   Flag("out_dir", out)});
    ASSERT_EQ(r.status, 0) << r.err;
    fits[k] = ReadFit(out);
    ASSERT_TRUE(fits[k].ok);
    for (const auto& entry : fs::directory_iterator(out)) {
      if (entry.path().extension() == ".png") {
        pictures[k][entry.path().filename().string()] = ReadAll(entry.path());
      }
    }
  }
  // A picture per view (at most --max_view_pictures) and the 5 charts.
  for (const char* chart : {"residuals.png",
                            "per_view_rms.png",
                            "coverage.png",
                            "distortion.png",
                            "uncertainty.png"}) {
    EXPECT_EQ(pictures[0].count(chart), 1u) << chart;
  }
  EXPECT_GT(pictures[0].size(), 5u);
  ASSERT_EQ(pictures[0].size(), pictures[1].size());
  for (const auto& [name, bytes] : pictures[0]) {
    ASSERT_EQ(pictures[1].count(name), 1u) << name;
    EXPECT_FALSE(bytes.empty()) << name;
    EXPECT_TRUE(bytes == pictures[1].at(name)) << name << " differs";
  }
  ExpectSameParams(fits[1].ost, fits[0].ost);
}

// ---- 4 (second half). --fix
// -----------------------------------------------------

TEST_F(CalibCamera, FixedParametersStayAtZero) {
  // The closed form seeds k1, k2 only (p1, p2, k3 = 0); the truth has
  // p1 = p2 = k3 = 0, so the other parameters still find the truth.
  const fs::path out = folder_ / "out";
  const RunResult r = RunCamera({Flag("images", shared().images),
                                 "--board=chessboard:9x6:0.025",
                                 "--fix=k3,p1,p2",
                                 Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  ASSERT_EQ(fit.ost.distortion_coefficients.size(), 5u);
  EXPECT_EQ(fit.ost.distortion_coefficients[2], 0.0);  // p1
  EXPECT_EQ(fit.ost.distortion_coefficients[3], 0.0);  // p2
  EXPECT_EQ(fit.ost.distortion_coefficients[4], 0.0);  // k3
  EXPECT_EQ(fit.sigma.count("p1"), 0u) << "a fixed parameter has no sigma";
  ExpectWithinSigmas(
      fit, ReadTruth(shared().images / "ground_truth.yaml"), kRadtanChecked);
  // Without --fix they move off zero (the test can fail).
  EXPECT_NE(ReadFit(shared().out).ost.distortion_coefficients[2], 0.0);
}

// A truncated JPEG, a JPEG with corrupt data and a broken link among the
// images are errors naming them (OpenCV alone would decode the JPEGs partly,
// print libjpeg's "Premature end of JPEG file" or "Corrupt JPEG data" naming
// no file, and report "no chessboard found"); with --skip_unreadable the run
// goes on without them, and the report says so.
TEST_F(CalibCamera, UnreadableImagesAreErrorsOrSkippedWithAWarning) {
  const fs::path dir = folder_ / "in";
  fs::create_directories(dir);
  for (const fs::directory_entry& entry :
       fs::directory_iterator(shared().images)) {
    if (entry.path().extension() == ".png")
      fs::copy_file(entry.path(), dir / entry.path().filename());
  }
  std::vector<uchar> jpeg;
  ASSERT_TRUE(
      cv::imencode(".jpg", cv::imread((dir / "view_000.png").string()), jpeg));
  WriteAll(dir / "cut.jpg",
           std::string(jpeg.begin(), jpeg.begin() + jpeg.size() / 2));
  fs::create_symlink(dir / "gone.png", dir / "link.png");
  // Complete by its markers, its image data zeroed from the 100th byte to
  // the end: libjpeg decodes it, grey from the damage on, and prints
  // "Corrupt JPEG data: ..." naming no file.
  std::string corrupt(jpeg.begin(), jpeg.end());
  const size_t scan = corrupt.rfind("\xFF\xDA", std::string::npos, 2);
  const size_t end = corrupt.rfind("\xFF\xD9", std::string::npos, 2);
  ASSERT_LT(scan + 200, end);
  for (size_t i = scan + 100; i < end; ++i) corrupt[i] = 0;
  WriteAll(dir / "zz_corrupt.jpg", corrupt);

  const RunResult refused = RunCamera({Flag("images", dir),
                                       "--board=chessboard:9x6:0.025",
                                       Flag("out_dir", folder_ / "refused")});
  EXPECT_EQ(refused.status, 1);
  EXPECT_THAT(refused.err,
              HasSubstr((dir / "cut.jpg").string() +
                        ": cannot be read as an image: truncated JPEG"));
  EXPECT_THAT(refused.err, HasSubstr("--skip_unreadable"));
  EXPECT_THAT(refused.err, Not(HasSubstr("Premature end of JPEG")));
  EXPECT_TRUE(NoFilesIn(folder_ / "refused"));

  const fs::path out = folder_ / "out";
  const RunResult r = RunCamera({Flag("images", dir),
                                 "--board=chessboard:9x6:0.025",
                                 "--skip_unreadable",
                                 Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr("Premature end of JPEG")));
  EXPECT_THAT("\n" + r.err, Not(HasSubstr("\nCorrupt JPEG data")));
  const nlohmann::json report =
      nlohmann::json::parse(ReadAll(out / "report.json"));
  std::vector<std::string> warnings;
  for (const auto& warning : report.at("warnings"))
    warnings.push_back(warning.get<std::string>());
  EXPECT_THAT(warnings,
              ::testing::Contains(HasSubstr(
                  "skipped unreadable image " + (dir / "cut.jpg").string() +
                  ": cannot be read as an image: truncated JPEG")));
  EXPECT_THAT(warnings,
              ::testing::Contains(HasSubstr(
                  "skipped unreadable image " + (dir / "link.png").string() +
                  ": cannot be read as an image: broken symbolic link")));
  EXPECT_THAT(
      warnings,
      ::testing::Contains(HasSubstr(
          "skipped unreadable image " + (dir / "zz_corrupt.jpg").string() +
          ": cannot be read as an image: the decoder reports: Corrupt "
          "JPEG data")));
  // The same intrinsics as without the two files (to rounding: the solve's
  // threads may sum in another order).
  const Eigen::Matrix3d k = ReadFit(out).ost.camera_matrix;
  const Eigen::Matrix3d k_without = ReadFit(shared().out).ost.camera_matrix;
  EXPECT_LT((k - k_without).cwiseAbs().maxCoeff(), 1e-6) << k << "\n"
                                                         << k_without;
}

// ---- 5. --loss=none
// -----------------------------------------------------------

TEST_F(CalibCamera, NoLossIsCloseToTheDefaultOnCleanData) {
  const fs::path out = folder_ / "out";
  const RunResult r = RunCamera({Flag("images", shared().images),
                                 "--board=chessboard:9x6:0.025",
                                 "--loss=none",
                                 Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit plain = ReadFit(out);
  const Fit robust = ReadFit(shared().out);
  ASSERT_TRUE(plain.ok);
  ASSERT_TRUE(robust.ok);
  // Clean data, no outlier: the robust loss barely down-weights anything, so
  // the two fits differ by much less than their uncertainty.
  for (const std::string& name : kRadtanChecked) {
    SCOPED_TRACE(name);
    EXPECT_LT(std::abs(plain.refined.at(name) - robust.refined.at(name)),
              robust.sigma.at(name));
  }
  ExpectWithinSigmas(
      plain, ReadTruth(shared().images / "ground_truth.yaml"), kRadtanChecked);
}

// ---- 6. --verify
// --------------------------------------------------------------

TEST_F(CalibCamera, VerifyReportsSmallErrorForTheRightCameraOnly) {
  const fs::path out = folder_ / "verify";
  RunResult r = RunCamera({Flag("images", shared().images),
                           "--board=chessboard:9x6:0.025",
                           Flag("verify", shared().out / "ost.yaml"),
                           Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const double good_rms = NumberAfter(r.out, "views: RMS ");
  EXPECT_THAT(r.out, HasSubstr("verified 20 views"));
  EXPECT_LT(good_rms, 0.3) << r.out;
  EXPECT_GT(good_rms, 0.0) << r.out;
  EXPECT_FALSE(fs::exists(out / "ost.yaml")) << "verify calibrates nothing";
  EXPECT_TRUE(fs::is_regular_file(out / "report.json"));

  // The same camera with fx doubled.
  CameraInfo wrong = ReadFit(shared().out).ost;
  wrong.camera_matrix(0, 0) *= 2.0;
  wrong.projection_matrix = ProjectionFromCameraMatrix(wrong.camera_matrix);
  WriteAll(folder_ / "wrong.yaml", CameraInfoToRosYaml(wrong));
  r = RunCamera({Flag("images", shared().images),
                 "--board=chessboard:9x6:0.025",
                 Flag("verify", folder_ / "wrong.yaml"),
                 Flag("out_dir", folder_ / "verify_wrong")});
  ASSERT_EQ(r.status, 0) << r.err;
  const double wrong_rms = NumberAfter(r.out, "views: RMS ");
  EXPECT_GT(wrong_rms, 10 * good_rms) << r.out;
  EXPECT_GT(wrong_rms, 1.0) << r.out;
}

// ---- 9 (part). Wrong board size
// ----------------------------------------------

TEST_F(CalibCamera, WrongBoardSizeFailsSayingSo) {
  // The views show a 9x6 board. An 8x6 grid is part of it: a calibration on
  // it would shift the board frame from view to view. DetectChessboard
  // refuses it ("a 9x6 grid fits too"), so no view is found and the app says
  // why.
  // 3 of the views: a failed search takes ~1.6 s of CPU per image.
  const fs::path in = folder_ / "in";
  fs::create_directories(in);
  for (const char* name : {"view_000.png", "view_001.png", "view_002.png"})
    fs::copy_file(shared().images / name, in / name);
  const fs::path out = folder_ / "out";
  const RunResult r = RunCamera({Flag("images", in),
                                 "--board=chessboard:8x6:0.025",
                                 Flag("out_dir", out)});
  EXPECT_EQ(r.status, 1) << r.err;
  // Observed: neither OpenCV detector accepts the 8x6 part of these views
  // (SB never does; the classic one, with FAST_CHECK, does not either), so
  // the "a 9x6 grid fits too (wrong board size?)" hint of DetectChessboard
  // does not appear; the message still names the board and the flag.
  EXPECT_THAT(r.err,
              HasSubstr("view_000.png: skipped: no 8x6 chessboard found"));
  EXPECT_THAT(r.err,
              HasSubstr("no chessboard:8x6:0.025 board found in any of the 3 "
                        "images"));
  EXPECT_THAT(r.err, HasSubstr("check --board"));
  EXPECT_TRUE(NoFilesIn(out));
}

// ---- 3. Video
// -------------------------------------------------------------------

TEST(CalibCameraVideo, KeepsSomeFramesAndRecoversTheTruth) {
  std::string pattern =
      (fs::temp_directory_path() / "calib_camera_video_XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() { fs::remove_all(dir); }
  } cleanup{dir};
  // 10 still poses, 3 frames each, with moves between them (some fast):
  // 114 frames. Not --supersampling=2 to save time: its aliasing biases fx, fy
  // by about -1 px (-0.2 %, 3 sigma with 12 views; measured on seed 21 with
  // 2 vs 4 and 8).
  const fs::path video = dir / "board.avi";
  const RunResult synth = RunSynth({"--kind=board_images",
                                    "--num_views=10",
                                    "--seed=21",
                                    Flag("video", video),
                                    Flag("out_dir", dir / "views")});
  ASSERT_EQ(synth.status, 0) << synth.err;
  const YAML::Node truth_yaml =
      YAML::LoadFile((dir / "views" / "ground_truth.yaml").string());
  const int total_frames = truth_yaml["video"]["frames"].as<int>();

  const fs::path out = dir / "out";
  const RunResult r = RunCamera({Flag("video", video),
                                 "--board=chessboard:9x6:0.025",
                                 Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  const int kept = static_cast<int>(fit.Views().size());
  EXPECT_GE(kept, 6) << r.err;
  EXPECT_LT(kept, total_frames);
  ExpectWithinSigmas(
      fit, ReadTruth(dir / "views" / "ground_truth.yaml"), kRadtanChecked);
  // The user sees which frames were kept and why the others were skipped.
  EXPECT_THAT(r.err, HasSubstr("kept"));
  EXPECT_THAT(r.err, HasSubstr("skipped"));
  EXPECT_TRUE(r.err.find("similar") != std::string::npos ||
              r.err.find("moving") != std::string::npos)
      << r.err;
}

// ---- 4. Kannala-Brandt
// ------------------------------------------------------------

TEST(CalibCameraKannalaBrandt, RecoversTheTruth) {
  std::string pattern =
      (fs::temp_directory_path() / "calib_camera_kb4_XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() { fs::remove_all(dir); }
  } cleanup{dir};
  const RunResult synth = RunSynth({"--kind=board_images",
                                    "--num_views=16",
                                    "--seed=31",
                                    "--model=kannala_brandt4",
                                    Flag("out_dir", dir / "views")});
  ASSERT_EQ(synth.status, 0) << synth.err;
  const fs::path out = dir / "out";
  const RunResult r = RunCamera({Flag("images", dir / "views"),
                                 "--board=chessboard:9x6:0.025",
                                 "--model=kannala_brandt4",
                                 Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  EXPECT_EQ(fit.ost.distortion_model, "equidistant");
  EXPECT_EQ(fit.ost.distortion_coefficients.size(), 4u);
  ExpectWithinSigmas(fit,
                     ReadTruth(dir / "views" / "ground_truth.yaml"),
                     {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"});
}

// ---- 4b. Double sphere
// ------------------------------------------------------------

// calib_synth renders a double-sphere camera (its default: fx = fy = 250,
// xi = -0.2, alpha = 0.6, about 150 degrees across the diagonal);
// calib_camera --model=double_sphere recovers it within the reported sigmas,
// writes camera.yaml and the report, refuses ost.yaml with a warning (ROS has
// no such distortion_model), and --verify reads the camera.yaml back.
TEST(CalibCameraDoubleSphere, RecoversTheTruthAndWritesNoOstYaml) {
  std::string pattern =
      (fs::temp_directory_path() / "calib_camera_ds_XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() { fs::remove_all(dir); }
  } cleanup{dir};
  const RunResult synth = RunSynth({"--kind=board_images",
                                    "--num_views=16",
                                    "--seed=37",
                                    "--model=double_sphere",
                                    Flag("out_dir", dir / "views")});
  ASSERT_EQ(synth.status, 0) << synth.err;
  const fs::path out = dir / "out";
  const RunResult r =
      RunCamera({Flag("images", dir / "views"),
                 "--board=chessboard:9x6:0.025",
                 "--model=double_sphere",
                 Flag("ground_truth", dir / "views" / "ground_truth.yaml"),
                 Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("no ost.yaml"));
  EXPECT_THAT(r.err, HasSubstr("double_sphere"));
  EXPECT_FALSE(fs::exists(out / "ost.yaml"));
  EXPECT_TRUE(fs::exists(out / "report.html"));
  const Fit fit = ReadFit(out, "camera.yaml");
  ASSERT_TRUE(fit.ok);
  EXPECT_EQ(fit.ost.distortion_model, "double_sphere");
  EXPECT_EQ(fit.ost.distortion_coefficients.size(), 2u);
  ExpectWithinSigmas(fit,
                     ReadTruth(dir / "views" / "ground_truth.yaml"),
                     {"fx", "fy", "cx", "cy", "xi", "alpha"});
  // The --ground_truth comparison ran (same model).
  EXPECT_THAT(r.out, HasSubstr("against the ground truth"));

  const RunResult verify = RunCamera({Flag("images", dir / "views"),
                                      "--board=chessboard:9x6:0.025",
                                      Flag("verify", out / "camera.yaml"),
                                      Flag("out_dir", dir / "verify")});
  ASSERT_EQ(verify.status, 0) << verify.err;
  // The right camera: the RMS is the detector's (0.47 px here, one view's
  // three displaced corners included), well below the several px of a wrong
  // one.
  constexpr double kVerifyRmsPx = 1.0;
  EXPECT_LT(NumberAfter(verify.out, "views: RMS "), kVerifyRmsPx) << verify.out;
}

// ---- 7. ChArUco
// -------------------------------------------------------------------

TEST(CalibCameraCharuco, WarpedBoardsRecoverTheCameraMatrix) {
  std::string pattern =
      (fs::temp_directory_path() / "calib_camera_charuco_XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() { fs::remove_all(dir); }
  } cleanup{dir};
  const std::string spec_text = "charuco:8x6:0.03:0.022:DICT_4X4_50";
  BoardSpec spec;
  std::string error;
  ASSERT_TRUE(ParseBoardSpec(spec_text, &spec, &error)) << error;
  constexpr int kPixelsPerSquare = 80, kMargin = 40;
  const cv::Mat board = DrawCharucoBoard(spec, kPixelsPerSquare, kMargin);

  // S: board-image pixel -> board metres. DrawCharucoBoard puts inner corner
  // (r, c) at pixel margin + (c + 1) * pps - 0.5 (pixel centres at integers,
  // as cv::warpPerspective), and the calibration puts it at (c, r) * square.
  const double s = spec.board.square_m / kPixelsPerSquare;
  const double o = kMargin + kPixelsPerSquare - 0.5;
  Eigen::Matrix3d S;
  S << s, 0, -o * s, 0, s, -o * s, 0, 0, 1;
  Eigen::Matrix3d K;
  K << 610.0, 0, 322.5, 0, 605.0, 236.0, 0, 0, 1;
  const Eigen::Vector3d centre((spec.board.cols - 1) * spec.board.square_m / 2,
                               (spec.board.rows - 1) * spec.board.square_m / 2,
                               0.0);
  // Tilts (deg about x, y, z) and where the board centre goes (m, camera
  // frame). The last one pushes a third of the board out of the image.
  struct Pose {
    double ax, ay, az, x, y, z;
  };
  const std::vector<Pose> poses = {{0, 0, 0, 0.0, 0.0, 0.45},
                                   {25, 0, 5, 0.0, 0.02, 0.45},
                                   {-25, 0, -5, 0.0, -0.02, 0.45},
                                   {0, 30, 0, 0.03, 0.0, 0.45},
                                   {0, -30, 10, -0.03, 0.0, 0.45},
                                   {20, 20, 0, 0.06, 0.05, 0.5},
                                   {-20, 20, 15, -0.06, 0.05, 0.5},
                                   {20, -20, -15, 0.06, -0.05, 0.5},
                                   {-20, -25, 0, -0.06, -0.05, 0.5},
                                   {10, 35, 30, 0.0, 0.0, 0.55},
                                   {35, -10, -30, 0.0, 0.0, 0.55},
                                   {5, 15, 0, 0.16, 0.0, 0.45}};
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 2.0);
  fs::create_directories(dir / "views");
  for (size_t k = 0; k < poses.size(); ++k) {
    const Pose& p = poses[k];
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(p.az * M_PI / 180, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(p.ay * M_PI / 180, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(p.ax * M_PI / 180, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    const Eigen::Vector3d t = Eigen::Vector3d(p.x, p.y, p.z) - R * centre;
    Eigen::Matrix3d Rt;
    Rt << R.col(0), R.col(1), t;
    const Eigen::Matrix3d H = K * Rt * S;
    cv::Mat H_cv(3, 3, CV_64F);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) H_cv.at<double>(i, j) = H(i, j);
    cv::Mat view;
    cv::warpPerspective(board,
                        view,
                        H_cv,
                        cv::Size(640, 480),
                        cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT,
                        cv::Scalar(160));
    // A little optical blur and sensor noise (2 grey levels), as a camera.
    cv::GaussianBlur(view, view, cv::Size(0, 0), 0.7);
    cv::Mat noisy(view.size(), CV_8U);
    for (int y = 0; y < view.rows; ++y) {
      for (int x = 0; x < view.cols; ++x) {
        noisy.at<uint8_t>(y, x) =
            cv::saturate_cast<uint8_t>(view.at<uint8_t>(y, x) + noise(rng));
      }
    }
    char name[32];
    std::snprintf(name, sizeof(name), "charuco_%02zu.png", k);
    ASSERT_TRUE(cv::imwrite((dir / "views" / name).string(), noisy));
  }

  const fs::path out = dir / "out";
  const RunResult r = RunCamera({Flag("images", dir / "views"),
                                 "--board=" + spec_text,
                                 "--model=pinhole",
                                 Flag("out_dir", out)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit fit = ReadFit(out);
  ASSERT_TRUE(fit.ok);
  const auto views = fit.Views();
  EXPECT_EQ(views.size(), poses.size()) << r.err;
  // The cut-off view has fewer corners than the 7 x 5 = 35 of a whole board.
  ASSERT_EQ(views.count("charuco_11.png"), 1u) << r.err;
  EXPECT_LT(views.at("charuco_11.png").at("corners"), 35);
  EXPECT_GE(views.at("charuco_11.png").at("corners"), 6);
  EXPECT_EQ(views.at("charuco_00.png").at("corners"), 35);
  const std::map<std::string, double> truth = {
      {"fx", K(0, 0)}, {"fy", K(1, 1)}, {"cx", K(0, 2)}, {"cy", K(1, 2)}};
  ExpectWithinSigmas(fit, truth, {"fx", "fy", "cx", "cy"});
  EXPECT_EQ(fit.ost.distortion_coefficients,
            (std::vector<double>{0, 0, 0, 0, 0}));
}

// ---- 8. OpenCV's sample images
// -------------------------------------------------

TEST(CalibCameraRealImages, OpenCvSamples) {
  const fs::path data = "/usr/share/doc/opencv-doc/examples/data";
  if (!fs::is_regular_file(data / "left01.jpg")) {
    GTEST_SKIP() << data / "left01.jpg"
                 << " is absent (Debian package opencv-doc): OpenCV's sample "
                    "chessboard images are not tested";
  }
  std::string pattern =
      (fs::temp_directory_path() / "calib_camera_real_XXXXXX").string();
  ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
  const fs::path dir = pattern;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() { fs::remove_all(dir); }
  } cleanup{dir};
  const RunResult r =
      RunCamera({"--images=" + (data / "left[0-9]*.jpg").string(),
                 "--board=chessboard:9x6:0.025",
                 Flag("out_dir", dir)});
  ASSERT_EQ(r.status, 0) << r.err;
  const Fit fit = ReadFit(dir);
  ASSERT_TRUE(fit.ok);
  const auto views = fit.Views();
  EXPECT_EQ(views.size(), 13u);
  EXPECT_LT(fit.Metric("inlier_rms_error_px"), 0.2);
  ASSERT_EQ(views.count("left02.jpg"), 1u);
  // The adaptive sub-pixel window gets left02's corners right (a fixed 11x11
  // window gives ~0.5 px there).
  EXPECT_LT(views.at("left02.jpg").at("rms_px"), 0.3);
  EXPECT_GE(fit.ost.camera_matrix(0, 0), 520.0);
  EXPECT_LE(fit.ost.camera_matrix(0, 0), 545.0);
}

// ---- 9. Bad input
// -------------------------------------------------------------------

enum class Prepare {
  kNothing,
  kGoodImages,      // {dir}: 2 views
  kGarbageImage,    // {dir}: 2 views and broken.png with garbage bytes
  kBlankImages,     // {dir}: 2 white 640x480 images
  kMixedSizes,      // {dir}: a 320x240 a_small.png and a 640x480 view
  kEmptyFolder,     // {dir}: nothing
  kCorruptCorners,  // {dir}/corners.vnl with a bad third line
  kGarbageVideo     // {dir}/garbage.mp4: 4 kB of bytes no video decoder takes
};

struct BadCase {
  const char* name;
  Prepare prepare;
  std::vector<std::string> args;  // "{dir}" is replaced by the input folder
  int status;
  std::vector<std::string> messages;  // each expected in stderr
};

class CalibCameraBadInput : public CalibCamera,
                            public ::testing::WithParamInterface<BadCase> {};

TEST_P(CalibCameraBadInput, ExitStatusMessageAndNoOutput) {
  const BadCase& c = GetParam();
  const fs::path dir = folder_ / "in";
  fs::create_directories(dir);
  auto copy_view = [&](int k, const std::string& name) {
    fs::copy_file(shared().images / ("view_00" + std::to_string(k) + ".png"),
                  dir / name);
  };
  switch (c.prepare) {
    case Prepare::kNothing:
    case Prepare::kEmptyFolder:
      break;
    case Prepare::kGoodImages:
      copy_view(0, "view_000.png");
      copy_view(1, "view_001.png");
      break;
    case Prepare::kGarbageImage:
      copy_view(0, "view_000.png");
      copy_view(1, "view_001.png");
      WriteAll(dir / "broken.png", "this is not a PNG \x01\x02\x03 at all");
      break;
    case Prepare::kBlankImages:
      for (const char* name : {"blank_0.png", "blank_1.png"}) {
        ASSERT_TRUE(cv::imwrite((dir / name).string(),
                                cv::Mat(480, 640, CV_8U, cv::Scalar(255))));
      }
      break;
    case Prepare::kMixedSizes: {
      copy_view(0, "view_000.png");
      cv::Mat small;
      cv::resize(cv::imread((dir / "view_000.png").string()),
                 small,
                 cv::Size(320, 240));
      ASSERT_TRUE(cv::imwrite((dir / "a_small.png").string(), small));
      break;
    }
    case Prepare::kCorruptCorners:
      WriteAll(dir / "corners.vnl",
               "# filename x y level\n"
               "view_000.png 10.5 20.5 0\n"
               "view_000.png 11.5 abc 0\n");
      break;
    case Prepare::kGarbageVideo: {
      std::string bytes(4096, '\0');
      for (size_t i = 0; i < bytes.size(); ++i)
        bytes[i] = static_cast<char>((i * 7919 + 13) % 251);
      WriteAll(dir / "garbage.mp4", bytes);
      break;
    }
  }
  std::vector<std::string> args;
  for (std::string arg : c.args) {
    const size_t pos = arg.find("{dir}");
    if (pos != std::string::npos) arg.replace(pos, 5, dir.string());
    args.push_back(arg);
  }
  const fs::path out = folder_ / "out";
  args.push_back(Flag("out_dir", out));
  const RunResult r = RunCamera(args);
  EXPECT_EQ(r.status, c.status) << r.err;
  for (std::string message : c.messages) {
    const size_t pos = message.find("{dir}");
    if (pos != std::string::npos) message.replace(pos, 5, dir.string());
    EXPECT_THAT(r.err, HasSubstr(message));
  }
  // No decoder's or OpenCV's own text: what they say is in calib's message.
  for (const char* raw : {"[ WARN", "[ERROR", "OpenCV(", "libpng", "\nCorrupt"})
    EXPECT_THAT("\n" + r.err, Not(HasSubstr(raw))) << r.err;
  EXPECT_FALSE(fs::exists(out / "ost.yaml"));
  EXPECT_TRUE(NoFilesIn(out)) << "output written on failure";
}

const char kBoard[] = "--board=chessboard:9x6:0.025";

INSTANTIATE_TEST_SUITE_P(
    Cases,
    CalibCameraBadInput,
    ::testing::Values(
        BadCase{"unreadable_image",
                Prepare::kGarbageImage,
                {"--images={dir}", kBoard},
                1,
                {"{dir}/broken.png", "cannot be read"}},
        BadCase{"save_corners_over_an_image",
                Prepare::kGoodImages,
                {"--images={dir}", kBoard, "--save_corners={dir}/view_001.png"},
                2,
                {"--save_corners '{dir}/view_001.png' is the input --images",
                 "it would be overwritten"}},
        BadCase{"no_board",
                Prepare::kBlankImages,
                {"--images={dir}", kBoard},
                1,
                {"no chessboard:9x6:0.025 board found in any of the 2 images"}},
        BadCase{"mixed_sizes",
                Prepare::kMixedSizes,
                {"--images={dir}", kBoard},
                1,
                {"image sizes differ",
                 "a_small.png is 320x240",
                 "view_000.png is 640x480"}},
        BadCase{"empty_folder",
                Prepare::kEmptyFolder,
                {"--images={dir}", kBoard},
                1,
                {"--images", "no image files", "{dir}"}},
        BadCase{"no_match",
                Prepare::kEmptyFolder,
                {"--images={dir}/*.jpg", kBoard},
                1,
                {"--images: no file matches"}},
        BadCase{"missing_folder",
                Prepare::kEmptyFolder,
                {"--images={dir}/no_such_folder", kBoard},
                2,
                {"--images: '{dir}/no_such_folder' does not exist"}},
        BadCase{"missing_corners_file",
                Prepare::kEmptyFolder,
                {"--corners={dir}/none.vnl", kBoard, "--image_size=640x480"},
                2,
                {"--corners: '{dir}/none.vnl' does not exist"}},
        BadCase{"corrupt_corners",
                Prepare::kCorruptCorners,
                {"--corners={dir}/corners.vnl", kBoard, "--image_size=640x480"},
                1,
                {"{dir}/corners.vnl:3"}},
        BadCase{"garbage_video",
                Prepare::kGarbageVideo,
                {"--video={dir}/garbage.mp4", kBoard},
                1,
                {"--video: cannot open video file '{dir}/garbage.mp4'"}},
        BadCase{"no_source",
                Prepare::kNothing,
                {kBoard},
                2,
                {"--images", "--video", "--corners"}},
        BadCase{"two_sources",
                Prepare::kGoodImages,
                {"--images={dir}", "--corners={dir}/c.vnl", kBoard},
                2,
                {"give exactly one of --images, --video, --corners, --bag, "
                 "--tarfile (got 2)"}},
        BadCase{"no_board_flag",
                Prepare::kGoodImages,
                {"--images={dir}"},
                2,
                {"--board is required"}},
        BadCase{"bad_board",
                Prepare::kGoodImages,
                {"--images={dir}", "--board=chessboard:9x6"},
                2,
                {"--board:"}},
        BadCase{"bad_model",
                Prepare::kGoodImages,
                {"--images={dir}", kBoard, "--model=fisheye"},
                2,
                {"--model must be", "fisheye"}},
        BadCase{"bad_fix",
                Prepare::kGoodImages,
                {"--images={dir}", kBoard, "--fix=k9"},
                2,
                {"--fix", "k9"}},
        BadCase{"bad_image_size",
                Prepare::kGoodImages,
                {"--images={dir}", kBoard, "--image_size=640"},
                2,
                {"--image_size must be WxH", "'640'"}},
        BadCase{"bad_loss",
                Prepare::kGoodImages,
                {"--images={dir}", kBoard, "--loss=l2"},
                2,
                {"--loss must be one of"}}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace calib
