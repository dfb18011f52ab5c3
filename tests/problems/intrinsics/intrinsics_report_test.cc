#include "problems/intrinsics/intrinsics_report.h"

#include "core/report/plots.h"
#include "core/synthetic/board_images.h"
#include "tests/testing/random.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace calib::intrinsics {
namespace {

using ::testing::ElementsAre;

const Eigen::Vector2i kImageSize(640, 480);
const std::vector<double> kTruth = {
    520.0, 515.0, 322.0, 241.0, -0.25, 0.08, 0.001, -0.0005, 0.0};
constexpr int kNumViews = 12;
constexpr int kMaxViewPictures = 4;

// A calibration of kNumViews synthetic views (0.3 px noise, two corners moved
// by 8 px so that the outlier marks are drawn too).
Result SyntheticResult() {
  const PlanarBoard board{9, 6, 0.025};
  RandomBoardPoseOptions pose_options;
  pose_options.num_poses = kNumViews;
  const auto poses = RandomBoardPoses(CameraModelType::kRadtan5,
                                      kTruth,
                                      kImageSize,
                                      board,
                                      pose_options,
                                      &testing::Random());
  CHECK(poses);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<View> views;
  for (size_t v = 0; v < poses->size(); ++v) {
    std::vector<Eigen::Vector2d> pixels;
    CHECK(ProjectBoardCorners(
        CameraModelType::kRadtan5, kTruth, board, (*poses)[v], &pixels));
    View view;
    view.name = "view" + std::to_string(v) + ".png";
    for (size_t id = 0; id < pixels.size(); ++id) {
      view.ids.push_back(static_cast<int>(id));
      view.pixels.push_back(
          pixels[id] +
          Eigen::Vector2d(noise(testing::Random()), noise(testing::Random())));
    }
    views.push_back(view);
  }
  views[2].pixels[10] += Eigen::Vector2d(8.0, 0.0);
  views[5].pixels[30] += Eigen::Vector2d(0.0, -8.0);
  const Result result = Calibrate(board, views, kImageSize, Options());
  CHECK(result.ok) << result.message;
  return result;
}

// A grey picture per view, different for each, for the even views; the odd
// ones have no image at hand (white canvas).
cv::Mat ImageOf(int v) {
  if (v % 2) return cv::Mat();
  return cv::Mat(kImageSize.y(), kImageSize.x(), CV_8UC1, cv::Scalar(60 + v));
}

struct Pictures {
  std::vector<std::pair<std::string, std::string>> files;
  Report report;
  int loads = 0;
};

Pictures Make(const Result& result, int num_threads) {
  Pictures out;
  std::atomic<int> loads{0};
  out.files = MakeReportPictures(
      result,
      [&](int v) {
        ++loads;
        return ImageOf(v);
      },
      kMaxViewPictures,
      num_threads,
      &out.report);
  out.loads = loads;
  return out;
}

TEST(MakeReportPictures, SameFilesAndBytesWhateverTheThreadCount) {
  const Result result = SyntheticResult();
  ASSERT_GT(result.num_outliers, 0);
  const Pictures one = Make(result, 1);
  // kMaxViewPictures views, then the five charts, in this order.
  std::vector<std::string> names;
  for (const auto& [name, bytes] : one.files) names.push_back(name);
  ASSERT_EQ(names.size(), kMaxViewPictures + 5u);
  for (int i = 0; i < kMaxViewPictures; ++i) {
    EXPECT_EQ(names[i].rfind("view_view", 0), 0u) << names[i];
  }
  EXPECT_THAT(
      std::vector<std::string>(names.begin() + kMaxViewPictures, names.end()),
      ElementsAre("residuals.png",
                  "per_view_rms.png",
                  "coverage.png",
                  "distortion.png",
                  "uncertainty.png"));
  EXPECT_EQ(one.loads, kMaxViewPictures);
  ASSERT_EQ(one.report.images.size(), one.files.size());
  for (size_t i = 0; i < one.files.size(); ++i) {
    EXPECT_EQ(one.report.images[i].path, one.files[i].first);
    EXPECT_EQ(one.report.images[i].bytes, one.files[i].second);
    const std::vector<uchar> bytes(one.files[i].second.begin(),
                                   one.files[i].second.end());
    EXPECT_FALSE(cv::imdecode(bytes, cv::IMREAD_COLOR).empty())
        << one.files[i].first;
  }
  for (int threads : {2, 3, 8, 0}) {
    const Pictures many = Make(result, threads);
    EXPECT_EQ(many.files, one.files) << threads << " threads";
    EXPECT_EQ(many.loads, kMaxViewPictures) << threads << " threads";
    ASSERT_EQ(many.report.images.size(), one.report.images.size());
    for (size_t i = 0; i < one.report.images.size(); ++i) {
      EXPECT_EQ(many.report.images[i].path, one.report.images[i].path);
      EXPECT_EQ(many.report.images[i].caption, one.report.images[i].caption);
      EXPECT_EQ(many.report.images[i].bytes, one.report.images[i].bytes);
    }
  }
}

TEST(MakeReportPictures, ViewPictureIsTheDrawingOfThatView) {
  // The worst view's picture is DrawViewResiduals of that view, encoded as
  // EncodePng does: moving the work to threads changed nothing in a picture.
  const Result result = SyntheticResult();
  const Pictures many = Make(result, 3);
  int worst = 0;
  for (int v = 1; v < static_cast<int>(result.views.size()); ++v) {
    if (result.views[v].rms_error_px > result.views[worst].rms_error_px)
      worst = v;
  }
  std::vector<Eigen::Vector2d> observed, residuals;
  std::vector<bool> outliers;
  for (const CornerResidual& c : result.corners) {
    if (c.view != worst) continue;
    observed.push_back(c.observed);
    residuals.push_back(c.residual);
    outliers.push_back(c.outlier);
  }
  ASSERT_FALSE(many.files.empty());
  const std::string& caption = many.report.images[0].caption;
  const std::string magnification = caption.substr(caption.rfind('x') + 1);
  std::ostringstream rms;
  rms.precision(3);
  rms << result.views[worst].rms_error_px;
  const std::string expected = EncodePng(DrawViewResiduals(
      ImageOf(worst),
      result.image_size,
      observed,
      residuals,
      outliers,
      std::stod(magnification),
      result.views[worst].name + ": RMS " + rms.str() + " px, " +
          std::to_string(result.views[worst].num_outliers) + " outliers"));
  EXPECT_EQ(many.files[0].first,
            "view_view" + std::to_string(worst) + "_png.png");
  EXPECT_EQ(many.files[0].second, expected);
}

}  // namespace
}  // namespace calib::intrinsics
