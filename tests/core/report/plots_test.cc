#include "core/report/plots.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool RedDominant(const cv::Vec3b& bgr) {
  return bgr[2] > 150 && bgr[1] < 110 && bgr[0] < 110;
}
bool GreenDominant(const cv::Vec3b& bgr) {
  return bgr[1] > 130 && bgr[2] < 110 && bgr[0] < 110;
}
bool BlueDominant(const cv::Vec3b& bgr) { return bgr[0] > 150 && bgr[2] < 90; }
bool White(const cv::Vec3b& bgr) {
  return bgr[0] > 245 && bgr[1] > 245 && bgr[2] > 245;
}
bool Grey(const cv::Vec3b& bgr) {
  return std::abs(bgr[0] - bgr[1]) <= 12 && std::abs(bgr[1] - bgr[2]) <= 12 &&
         bgr[1] > 120 && bgr[1] < 235;
}

// The index of the nearest colour of OpenCV's viridis, or -1 when the pixel is
// not close to any (text, lines, anti-aliased edges).
int ViridisIndex(const cv::Vec3b& bgr) {
  static const cv::Mat table = [] {
    cv::Mat ramp(256, 1, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<uchar>(i) = static_cast<uchar>(i);
    cv::Mat colours;
    cv::applyColorMap(ramp, colours, cv::COLORMAP_VIRIDIS);
    return colours;
  }();
  int best = -1;
  int best_distance = 3 * 5 * 5;
  for (int i = 0; i < 256; ++i) {
    const cv::Vec3b c = table.at<cv::Vec3b>(i);
    int distance = 0;
    for (int k = 0; k < 3; ++k) distance += (c[k] - bgr[k]) * (c[k] - bgr[k]);
    if (distance < best_distance) {
      best_distance = distance;
      best = i;
    }
  }
  return best;
}

// The (x, viridis index) of the leftmost stretch of viridis-coloured pixels
// on `row` with gaps of at most 30 px (contour lines) and at least
// `min_pixels` such pixels: the field of a scalar-field chart (its colour bar
// is narrow and farther away). The rows used avoid the contour labels.
std::vector<std::pair<int, int>> FirstViridisRun(const cv::Mat& chart,
                                                 int row,
                                                 size_t min_pixels) {
  std::vector<std::pair<int, int>> run;
  for (int x = 0; x < chart.cols; ++x) {
    const int index = ViridisIndex(chart.at<cv::Vec3b>(row, x));
    if (index < 0) continue;
    if (!run.empty() && x - run.back().first > 30) {
      if (run.size() >= min_pixels) return run;
      run.clear();
    }
    run.emplace_back(x, index);
  }
  return run.size() >= min_pixels ? run : std::vector<std::pair<int, int>>{};
}

void ExpectChart(const cv::Mat& chart) {
  EXPECT_EQ(chart.type(), CV_8UC3);
  EXPECT_EQ(chart.cols, 800);
  EXPECT_EQ(chart.rows, 500);
}

TEST(DrawViewResiduals, SizeAndTypeFollowTheImageScaledToAtMost1280) {
  const cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(128));
  const cv::Mat view =
      DrawViewResiduals(gray, {640, 480}, {}, {}, {}, 10.0, "left02.jpg");
  EXPECT_EQ(view.type(), CV_8UC3);
  EXPECT_EQ(view.cols, 640);
  EXPECT_GT(view.rows, 480);
  EXPECT_LT(view.rows, 480 + 80);

  const cv::Mat big(3000, 4000, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat scaled =
      DrawViewResiduals(big, {4000, 3000}, {}, {}, {}, 10.0, "big");
  EXPECT_EQ(scaled.type(), CV_8UC3);
  EXPECT_EQ(scaled.cols, 1280);
  EXPECT_GT(scaled.rows, 960);
  EXPECT_LT(scaled.rows, 960 + 80);

  const cv::Mat depth16(100, 200, CV_16UC1, cv::Scalar(4000));
  const cv::Mat narrow =
      DrawViewResiduals(depth16, {200, 100}, {}, {}, {}, 1.0, "16 bit");
  EXPECT_EQ(narrow.type(), CV_8UC3);
  EXPECT_EQ(narrow.cols, 480);  // at least 480 wide for the band
}

TEST(DrawViewResiduals, ResidualArrowsColourTheirPixels) {
  // White canvas (no image): an outlier at (100, 100) with residual (1, 0)
  // and an inlier at (300, 200) with residual (0, 1), both x20.
  const std::vector<Eigen::Vector2d> observed = {{100, 100}, {300, 200}};
  const std::vector<Eigen::Vector2d> residuals = {{1, 0}, {0, 1}};
  const cv::Mat view = DrawViewResiduals(cv::Mat(),
                                         {400, 300},
                                         observed,
                                         residuals,
                                         {true, false},
                                         20.0,
                                         "view: RMS 1.00 px");
  ASSERT_EQ(view.type(), CV_8UC3);
  ASSERT_EQ(view.cols, 480);
  const int band = view.rows - 300;
  ASSERT_GT(band, 0);
  // Halfway along each arrow, and on the outlier's ring.
  EXPECT_TRUE(RedDominant(view.at<cv::Vec3b>(band + 100, 110)))
      << view.at<cv::Vec3b>(band + 100, 110);
  EXPECT_TRUE(RedDominant(view.at<cv::Vec3b>(band + 100 - 5, 100)))
      << view.at<cv::Vec3b>(band + 95, 100);
  EXPECT_TRUE(GreenDominant(view.at<cv::Vec3b>(band + 210, 300)))
      << view.at<cv::Vec3b>(band + 210, 300);
  // Away from the marks the canvas stays white.
  EXPECT_TRUE(White(view.at<cv::Vec3b>(band + 250, 50)));
  EXPECT_TRUE(White(view.at<cv::Vec3b>(band + 100, 140)));
}

TEST(PlotResidualScatter, InliersBlueOutliersRedAndClipped) {
  std::vector<Eigen::Vector2d> residuals = {{0.2, -0.1}, {-0.3, 0.25}};
  std::vector<bool> outlier = {false, false};
  residuals.push_back({50.0, 0.0});  // far beyond the inliers' range
  outlier.push_back(true);
  const cv::Mat chart =
      PlotResidualScatter(residuals, outlier, 0.5, "3 sigma", "residuals");
  ExpectChart(chart);
  int blue = 0;
  int red = 0;
  for (int y = 0; y < chart.rows; ++y) {
    for (int x = 0; x < chart.cols; ++x) {
      blue += BlueDominant(chart.at<cv::Vec3b>(y, x));
      red += RedDominant(chart.at<cv::Vec3b>(y, x));
    }
  }
  EXPECT_GT(blue, 10);  // two dots and the legend dot
  EXPECT_GT(red, 20);   // the clipped triangle, legend dot and triangle
}

TEST(PlotBars, TallestBarIsHighestAndRedAboveTheThreshold) {
  const std::vector<std::string> labels = {"a.png", "b.png", "c.png", "d.png"};
  const std::vector<double> values = {1.0, 2.0, 5.0, 1.5};
  const cv::Mat chart =
      PlotBars(labels, values, "px", 2.4, "overall RMS", 3.0, "RMS per view");
  ExpectChart(chart);
  // Bars are runs of columns with at least 20 bar-coloured pixels in a row;
  // for each, its top row and whether it is red.
  struct Bar {
    int top = 1 << 30;
    bool red = false;
  };
  std::vector<Bar> bars;
  bool in_bar = false;
  for (int x = 0; x < chart.cols; ++x) {
    // The longest vertical run of bar colour in this column (the legend
    // swatch above the plot is short).
    int count = 0;
    int top = -1;
    bool red = false;
    for (int y = 0, length = 0; y < chart.rows; ++y) {
      const cv::Vec3b c = chart.at<cv::Vec3b>(y, x);
      length = RedDominant(c) || BlueDominant(c) ? length + 1 : 0;
      if (length > count) {
        count = length;
        top = y - length + 1;
        red = RedDominant(chart.at<cv::Vec3b>(top, x));
      }
    }
    if (count >= 20) {
      if (!in_bar) bars.emplace_back();
      bars.back().top = std::min(bars.back().top, top);
      bars.back().red = bars.back().red || red;
    }
    in_bar = count >= 20;
  }
  ASSERT_EQ(bars.size(), 4u);
  for (int i : {0, 1, 3}) {
    EXPECT_LT(bars[2].top, bars[i].top) << i;
    EXPECT_FALSE(bars[i].red) << i;
  }
  EXPECT_TRUE(bars[2].red);
  EXPECT_LT(bars[1].top, bars[3].top);
  EXPECT_LT(bars[3].top, bars[0].top);
}

TEST(PlotBars, ManyViewsStillDraw) {
  std::vector<std::string> labels;
  std::vector<double> values;
  for (int i = 0; i < 300; ++i) {
    labels.push_back("view_" + std::to_string(i) + ".png");
    values.push_back(0.2 + 0.01 * (i % 17));
  }
  ExpectChart(PlotBars(labels, values, "px", 0.3, "RMS", 0.35, "many"));
  labels.resize(40);
  values.resize(40);
  ExpectChart(PlotBars(labels, values, "px", 0.3, "RMS", 0.35, "rotated"));
}

TEST(PlotCoverage, CellWithPointsDiffersFromEmptyCell) {
  // Ten points in the top-left 100 px cell of a 400x300 image, or ten in the
  // bottom-right one: where the first chart has colour the second is white.
  std::vector<Eigen::Vector2d> top_left;
  std::vector<Eigen::Vector2d> bottom_right;
  for (int k = 0; k < 10; ++k) {
    top_left.push_back({10.0 + 8 * k, 20.0 + 5 * k});
    bottom_right.push_back({310.0 + 8 * k, 220.0 + 5 * k});
  }
  const cv::Mat a = PlotCoverage({400, 300}, top_left, 100, "coverage");
  const cv::Mat b = PlotCoverage({400, 300}, bottom_right, 100, "coverage");
  ExpectChart(a);
  ExpectChart(b);
  int a_only = 0;
  int b_only = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      const cv::Vec3b pa = a.at<cv::Vec3b>(y, x);
      const cv::Vec3b pb = b.at<cv::Vec3b>(y, x);
      a_only += ViridisIndex(pa) >= 0 && White(pb);
      b_only += ViridisIndex(pb) >= 0 && White(pa);
    }
  }
  EXPECT_GT(a_only, 5000);
  EXPECT_GT(b_only, 5000);
}

TEST(PlotScalarField, MonotonicValuesGiveMonotonicColoursAlongX) {
  Eigen::MatrixXd values(5, 9);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 9; ++j) values(i, j) = 0.5 * j;
  }
  const cv::Mat chart =
      PlotScalarField({640, 480}, values, "px", "distortion", "", {});
  ExpectChart(chart);
  const auto run = FirstViridisRun(chart, chart.rows / 2 + 60, 200);
  ASSERT_FALSE(run.empty());
  for (size_t k = 1; k < run.size(); ++k) {
    EXPECT_GE(run[k].second, run[k - 1].second - 2) << "x " << run[k].first;
  }
  EXPECT_LT(run.front().second, 20);
  EXPECT_GT(run.back().second, 235);
}

TEST(PlotScalarField, NanCellsAreGrey) {
  // The right column is NaN: the right quarter of the field is grey, the rest
  // coloured.
  Eigen::MatrixXd values(3, 3);
  values << 1.0, 2.0, kNaN, 1.5, 2.5, kNaN, 2.0, 3.0, kNaN;
  const cv::Mat chart = PlotScalarField(
      {600, 450}, values, "px", "uncertainty", "not invertible", {});
  ExpectChart(chart);
  const int row = chart.rows / 2 + 60;
  const auto run = FirstViridisRun(chart, row, 100);
  ASSERT_FALSE(run.empty());
  const int end = run.back().first;
  for (int dx = 4; dx < 40; dx += 3) {
    EXPECT_TRUE(Grey(chart.at<cv::Vec3b>(row, end + dx)))
        << dx << " " << chart.at<cv::Vec3b>(row, end + dx);
  }
  // Without NaN the same place is coloured.
  values.col(2).setConstant(4.0);
  const cv::Mat finite = PlotScalarField(
      {600, 450}, values, "px", "uncertainty", "not invertible", {});
  EXPECT_GE(ViridisIndex(finite.at<cv::Vec3b>(row, end + 20)), 0);
}

TEST(EncodePng, DecodesToTheSamePixels) {
  cv::Mat image(37, 53, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(256));
  const std::string png = EncodePng(image);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::vector<uchar> bytes(png.begin(), png.end());
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(decoded.type(), CV_8UC3);
  ASSERT_EQ(decoded.size(), image.size());
  EXPECT_EQ(cv::norm(decoded, image, cv::NORM_INF), 0.0);
  EXPECT_TRUE(EncodePng(cv::Mat()).empty());
}

TEST(Plots, EmptyAndOddInputsDoNotCrash) {
  EXPECT_EQ(DrawViewResiduals(cv::Mat(), {0, 0}, {}, {}, {}, 0.0, "").type(),
            CV_8UC3);
  EXPECT_EQ(DrawViewResiduals(cv::Mat(),
                              {-5, 100000000},
                              {{1, 2}, {kNaN, 3}},
                              {{kNaN, 1}},
                              {true, true, true},
                              kNaN,
                              std::string(500, 'x'))
                .type(),
            CV_8UC3);
  ExpectChart(PlotResidualScatter({}, {}, 0.0, "", ""));
  ExpectChart(PlotResidualScatter({{kNaN, 1}, {0, 0}}, {true}, kNaN, "c", "t"));
  ExpectChart(PlotBars({}, {}, "", std::nullopt, "", std::nullopt, ""));
  ExpectChart(PlotBars({"a"}, {kNaN, 1e300, -2}, "px", kNaN, "", 0.0, "t"));
  ExpectChart(PlotCoverage({0, 0}, {}, 0, ""));
  ExpectChart(PlotCoverage({640, 480}, {{kNaN, 1}, {-10, 5}, {1e9, 1}}, 1, ""));
  ExpectChart(PlotScalarField({0, 0}, Eigen::MatrixXd(), "", "", "", {}));
  ExpectChart(PlotScalarField(
      {640, 480}, Eigen::MatrixXd::Constant(4, 4, kNaN), "px", "", "", {}));
  ExpectChart(PlotScalarField(
      {640, 480}, Eigen::MatrixXd::Constant(1, 1, 2.0), "px", "", "", {}));
  ExpectChart(PlotScalarField(
      {1, 1}, Eigen::MatrixXd::Constant(3, 2, 2.0), "px", "", "", {{0, 0}}));
}

// Sample pictures for looking at, written only when CALIB_PLOTS_PREVIEW_DIR
// names an existing folder.
TEST(Plots, WritesPreviewsWhenAsked) {
  const char* folder = std::getenv("CALIB_PLOTS_PREVIEW_DIR");
  if (folder == nullptr) GTEST_SKIP() << "CALIB_PLOTS_PREVIEW_DIR not set";
  const std::string dir = folder;
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.3);

  // A synthetic checkerboard view with corners and residuals.
  cv::Mat board(480, 640, CV_8UC1, cv::Scalar(200));
  std::vector<Eigen::Vector2d> corners;
  std::vector<Eigen::Vector2d> residuals;
  std::vector<bool> outlier;
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 10; ++c) {
      if ((r + c) % 2 == 0) {
        cv::rectangle(board,
                      cv::Rect(80 + c * 48, 60 + r * 48, 48, 48),
                      cv::Scalar(20),
                      cv::FILLED);
      }
      if (r > 0 && c > 0) {
        corners.push_back({80.0 + c * 48, 60.0 + r * 48});
        residuals.push_back({noise(random), noise(random)});
        outlier.push_back(false);
      }
    }
  }
  residuals[10] = {1.8, -1.2};
  outlier[10] = true;
  residuals[30] = {-6.0, 4.0};
  outlier[30] = true;
  cv::imwrite(dir + "/view.png",
              DrawViewResiduals(board,
                                {640, 480},
                                corners,
                                residuals,
                                outlier,
                                20.0,
                                "left02.jpg: RMS 0.31 px"));

  cv::Mat small;
  cv::resize(board, small, cv::Size(320, 240));
  std::vector<Eigen::Vector2d> half;
  for (const Eigen::Vector2d& c : corners) half.push_back(c / 2);
  cv::imwrite(
      dir + "/view_small.png",
      DrawViewResiduals(small,
                        {320, 240},
                        half,
                        residuals,
                        outlier,
                        10.0,
                        "a_rather_long_file_name_0001.png: RMS 0.31 px"));

  std::vector<Eigen::Vector2d> all;
  std::vector<bool> all_outlier;
  for (int k = 0; k < 800; ++k) {
    all.push_back({noise(random), noise(random)});
    all_outlier.push_back(false);
  }
  all.push_back({1.5, 1.2});
  all_outlier.push_back(true);
  all.push_back({-12.0, 3.0});
  all_outlier.push_back(true);
  cv::imwrite(
      dir + "/scatter.png",
      PlotResidualScatter(
          all, all_outlier, 0.9, "3 sigma", "All residuals (14 views)"));

  std::vector<std::string> labels;
  std::vector<double> rms;
  for (int i = 0; i < 14; ++i) {
    labels.push_back("left" + std::to_string(i + 1) + ".jpg");
    rms.push_back(0.2 + 0.05 * (i % 5));
  }
  rms[6] = 0.71;
  cv::imwrite(
      dir + "/bars.png",
      PlotBars(labels, rms, "px", 0.33, "overall RMS", 0.5, "RMS per view"));
  for (int i = 14; i < 45; ++i) {
    labels.push_back("camera0_frame_" + std::to_string(i + 1) + ".png");
    rms.push_back(0.2 + 0.03 * (i % 7));
  }
  cv::imwrite(
      dir + "/bars_rotated.png",
      PlotBars(labels, rms, "px", 0.33, "overall RMS", 0.5, "RMS per view"));
  for (int i = 45; i < 240; ++i) {
    labels.push_back("f" + std::to_string(i));
    rms.push_back(0.2 + 0.03 * (i % 11));
  }
  cv::imwrite(
      dir + "/bars_many.png",
      PlotBars(labels, rms, "px", 0.33, "overall RMS", 0.5, "RMS per view"));

  std::vector<Eigen::Vector2d> points;
  std::uniform_real_distribution<double> ux(0.0, 900.0);
  std::uniform_real_distribution<double> uy(100.0, 720.0);
  for (int k = 0; k < 600; ++k) points.push_back({ux(random), uy(random)});
  cv::imwrite(dir + "/coverage.png",
              PlotCoverage({1280, 720}, points, 80, "Corner coverage"));

  Eigen::MatrixXd field(15, 20);
  for (int i = 0; i < 15; ++i) {
    for (int j = 0; j < 20; ++j) {
      const double x = j / 19.0 - 0.5;
      const double y = i / 14.0 - 0.5;
      field(i, j) = 40.0 * (x * x + y * y) * (1 + x);
      if (x > 0.4 && y > 0.3) field(i, j) = kNaN;
    }
  }
  cv::imwrite(dir + "/field.png",
              PlotScalarField({1280, 720},
                              field,
                              "px",
                              "Distortion magnitude",
                              "not invertible",
                              points));
  Eigen::MatrixXd ramp(5, 9);
  for (int j = 0; j < 9; ++j) ramp.col(j).setConstant(0.5 * j);
  cv::imwrite(dir + "/field_ramp.png",
              PlotScalarField({640, 480}, ramp, "px", "Ramp", "", {}));
  Eigen::MatrixXd with_nan(3, 3);
  with_nan << 1.0, 2.0, kNaN, 1.5, 2.5, kNaN, 2.0, 3.0, kNaN;
  cv::imwrite(
      dir + "/field_nan.png",
      PlotScalarField({600, 450}, with_nan, "px", "NaN column", "", {}));
  cv::imwrite(dir + "/empty_scatter.png",
              PlotResidualScatter({}, {}, 0.0, "", "No residuals"));
  cv::imwrite(
      dir + "/empty_field.png",
      PlotScalarField({640, 480}, Eigen::MatrixXd(), "px", "Empty", "", {}));
  cv::imwrite(dir + "/empty_bars.png",
              PlotBars({}, {}, "px", std::nullopt, "", std::nullopt, "Empty"));
}

// The centroid (x, y) in px of the pixels of `chart` within `rect` that pass
// `is_colour`, and their count.
template <typename Predicate>
std::pair<cv::Point2d, int> Centroid(const cv::Mat& chart,
                                     const cv::Rect& rect,
                                     Predicate is_colour) {
  cv::Point2d sum(0, 0);
  int count = 0;
  for (int y = rect.y; y < rect.br().y; ++y) {
    for (int x = rect.x; x < rect.br().x; ++x) {
      if (!is_colour(chart.at<cv::Vec3b>(y, x))) continue;
      sum += cv::Point2d(x, y);
      ++count;
    }
  }
  return {count > 0 ? sum / count : sum, count};
}

TEST(PlotFrames3d, SizeAndType) {
  const cv::Mat chart = PlotFrames3d({PlotFrame{}}, {}, "one frame");
  EXPECT_EQ(chart.type(), CV_8UC3);
  EXPECT_EQ(chart.cols, 900);
  EXPECT_EQ(chart.rows, 700);
  const cv::Mat small = PlotFrames3d({}, {}, "small", 640, 480);
  EXPECT_EQ(small.cols, 640);
  EXPECT_EQ(small.rows, 480);
  const cv::Mat clamped = PlotFrames3d({}, {}, "clamped", -1, 100000);
  EXPECT_EQ(clamped.type(), CV_8UC3);
  EXPECT_EQ(clamped.cols, 400);
  EXPECT_EQ(clamped.rows, 4000);
}

// A frame turned 90 degrees about world z: its x axis points along world +y,
// its y axis along world -x. In the top view (right half, x right, y up) the
// red axis goes up and the green one left; in the oblique view (left half)
// world +y goes to the upper right, world -x to the upper left, and z (blue)
// straight up. The inverse rotation (or a mirrored view) puts red below or
// left of green.
TEST(PlotFrames3d, AxesPointTheirWayInBothViews) {
  PlotFrame frame;
  frame.world_from_frame = Rigid3(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(0.3, -0.2, 1.0));
  frame.axis_length_m = 0.1;
  const cv::Mat chart = PlotFrames3d({frame}, {}, "turned frame");
  // Below the title and legend rows.
  const cv::Rect left(0, 80, chart.cols / 2, chart.rows - 80);
  const cv::Rect right(chart.cols / 2, 80, chart.cols / 2, chart.rows - 80);

  const auto [top_red, top_red_n] = Centroid(chart, right, RedDominant);
  const auto [top_green, top_green_n] = Centroid(chart, right, GreenDominant);
  ASSERT_GT(top_red_n, 50);
  ASSERT_GT(top_green_n, 50);
  EXPECT_LT(top_red.y, top_green.y - 20);  // red above
  EXPECT_GT(top_red.x, top_green.x + 20);  // green left
  // Both start at the origin, red straight up and green straight left, equally
  // long: their midpoints are as far apart in x as in y.
  EXPECT_NEAR(top_red.x - top_green.x, top_green.y - top_red.y, 4.0);

  const auto [red, red_n] = Centroid(chart, left, RedDominant);
  const auto [green, green_n] = Centroid(chart, left, GreenDominant);
  const auto [blue, blue_n] = Centroid(chart, left, BlueDominant);
  ASSERT_GT(red_n, 30);
  ASSERT_GT(green_n, 30);
  ASSERT_GT(blue_n, 30);
  EXPECT_GT(red.x, green.x + 20);  // +y right of -x
  EXPECT_LT(blue.y, red.y - 10);   // z above both
  EXPECT_LT(blue.y, green.y - 10);
  // z is vertical: its centroid lies between the other two horizontally.
  EXPECT_GT(blue.x, green.x);
  EXPECT_LT(blue.x, red.x);
}

// Two frames, the second at (1, 0.5, 0) m and highlighted: in the top view its
// orange ring sits right of and above the mean of both frames' red axes.
TEST(PlotFrames3d, PositionsKeepTheirOrderInTheTopView) {
  PlotFrame near_origin;
  near_origin.axis_length_m = 0.05;
  PlotFrame far;
  far.world_from_frame.translation = Eigen::Vector3d(1.0, 0.5, 0.0);
  far.highlight = true;
  const cv::Mat chart = PlotFrames3d({near_origin, far}, {}, "two frames");
  const cv::Rect right(chart.cols / 2, 80, chart.cols / 2, chart.rows - 80);
  auto orange = [](const cv::Vec3b& bgr) {
    return bgr[2] > 200 && bgr[1] > 90 && bgr[1] < 170 && bgr[0] < 60;
  };
  const auto [ring, ring_n] = Centroid(chart, right, orange);
  const auto [red, red_n] = Centroid(chart, right, RedDominant);
  ASSERT_GT(ring_n, 20);
  ASSERT_GT(red_n, 20);
  // The red pixels are shared by both frames; the ring is at the far one,
  // right of and above their mean.
  EXPECT_GT(ring.x, red.x + 50);
  EXPECT_LT(ring.y, red.y - 20);
}

TEST(PlotFrames3d, EmptyAndNonFiniteInputsDoNotCrash) {
  const cv::Mat empty = PlotFrames3d({}, {}, "");
  EXPECT_EQ(empty.type(), CV_8UC3);
  EXPECT_EQ(empty.cols, 900);
  // Nothing coloured in the views.
  const cv::Rect views(0, 80, empty.cols, empty.rows - 80);
  EXPECT_EQ(Centroid(empty, views, RedDominant).second, 0);

  PlotFrame nan_frame;
  nan_frame.world_from_frame.translation.x() = kNaN;
  PlotFrame nan_rotation;
  nan_rotation.world_from_frame.rotation.coeffs() << kNaN, 0, 0, 1;
  PlotFrame zero_rotation;
  zero_rotation.world_from_frame.rotation.coeffs().setZero();
  PlotFrame odd_length;
  odd_length.axis_length_m = kNaN;
  PlotFrame huge;
  huge.world_from_frame.translation = Eigen::Vector3d(1e300, -1e300, 1e300);
  PlotSegment nan_segment;
  nan_segment.a.y() = kNaN;
  const cv::Mat only_nan =
      PlotFrames3d({nan_frame, nan_rotation, zero_rotation}, {nan_segment}, "");
  EXPECT_EQ(only_nan.type(), CV_8UC3);
  EXPECT_EQ(only_nan.cols, 900);
  EXPECT_EQ(Centroid(only_nan, views, RedDominant).second, 0);

  // All frames at one point: drawn at the default extent.
  const cv::Mat same_point =
      PlotFrames3d({PlotFrame{}, PlotFrame{}, odd_length}, {PlotSegment{}}, "");
  EXPECT_GT(Centroid(same_point, views, RedDominant).second, 20);
  EXPECT_EQ(PlotFrames3d({huge, PlotFrame{}}, {}, "").type(), CV_8UC3);
}

// A hand-eye layout for looking at, written only when CALIB_PLOTS_PREVIEW_DIR
// names an existing folder.
TEST(PlotFrames3d, WritesPreviewWhenAsked) {
  const char* folder = std::getenv("CALIB_PLOTS_PREVIEW_DIR");
  if (folder == nullptr) GTEST_SKIP() << "CALIB_PLOTS_PREVIEW_DIR not set";
  std::vector<PlotFrame> frames;
  std::vector<PlotSegment> segments;
  PlotFrame base;
  base.label = "base";
  base.axis_length_m = 0.15;
  frames.push_back(base);
  // The camera is fixed in the gripper (eye in hand); the target is on the
  // table in front of the robot.
  const Rigid3 gripper_from_camera(
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
      Eigen::Vector3d(0.0, 0.06, 0.08));
  PlotFrame target;
  target.world_from_frame.translation = Eigen::Vector3d(0.55, 0.1, 0.0);
  target.label = "target";
  target.axis_length_m = 0.1;
  for (int i = 0; i < 12; ++i) {
    const double angle = 2.0 * M_PI * i / 12.0;
    const Eigen::Vector3d position(0.55 + 0.25 * std::cos(angle),
                                   0.1 + 0.25 * std::sin(angle),
                                   0.45 + 0.05 * std::sin(3 * angle));
    // Looking down at the target, tilted a little differently each time.
    const Eigen::Quaterniond rotation =
        Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(0.3 * std::sin(2 * angle), Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
    PlotFrame gripper;
    gripper.world_from_frame = Rigid3(rotation, position);
    gripper.label = "g" + std::to_string(i + 1);
    gripper.highlight = i == 7;
    frames.push_back(gripper);
    const Rigid3 world_from_camera =
        gripper.world_from_frame * gripper_from_camera;
    segments.push_back({gripper.world_from_frame.translation,
                        world_from_camera.translation,
                        false});
    segments.push_back({world_from_camera.translation,
                        target.world_from_frame.translation,
                        true});
    if (i == 0) {
      PlotFrame camera;
      camera.world_from_frame = world_from_camera;
      camera.label = "camera (station 1)";
      camera.axis_length_m = 0.04;
      frames.push_back(camera);
    }
  }
  frames.push_back(target);
  segments.push_back(
      {Eigen::Vector3d::Zero(), frames[1].world_from_frame.translation, true});
  const std::string path = std::string(folder) + "/frames3d.png";
  EXPECT_TRUE(cv::imwrite(
      path,
      PlotFrames3d(
          frames,
          segments,
          "Hand-eye: base, 12 stations (g8 an outlier), camera, target")));
  PlotFrame nan_frame;
  nan_frame.world_from_frame.translation.x() = kNaN;
  PlotFrame lone;
  lone.label = "lone frame";
  EXPECT_TRUE(cv::imwrite(std::string(folder) + "/frames3d_lone.png",
                          PlotFrames3d({lone, nan_frame}, {}, "One frame")));
  EXPECT_TRUE(cv::imwrite(std::string(folder) + "/frames3d_empty.png",
                          PlotFrames3d({}, {}, "No frames", 640, 480)));
}

// Bars of a chart: runs of columns whose longest vertical run of bar colour
// (blue or red) is at least 20 px; for each, its middle column, the bottom row
// of that run, and the blue and red pixels in the middle column's run.
struct Bar {
  int first_column = 0;
  int last_column = 0;
  int bottom = 0;
  int height = 0;
  int blue = 0;
  int red = 0;
};

std::vector<Bar> FindBars(const cv::Mat& chart) {
  std::vector<Bar> bars;
  bool in_bar = false;
  for (int x = 0; x < chart.cols; ++x) {
    int longest = 0;
    int bottom = -1;
    for (int y = 0, length = 0; y < chart.rows; ++y) {
      const cv::Vec3b c = chart.at<cv::Vec3b>(y, x);
      length = RedDominant(c) || BlueDominant(c) ? length + 1 : 0;
      if (length > longest) {
        longest = length;
        bottom = y;
      }
    }
    const bool bar_column = longest >= 20;
    if (bar_column && !in_bar) {
      bars.emplace_back();
      bars.back().first_column = x;
    }
    if (bar_column) {
      bars.back().last_column = x;
      bars.back().bottom = bottom;
    }
    in_bar = bar_column;
  }
  for (Bar& bar : bars) {
    const int x = (bar.first_column + bar.last_column) / 2;
    for (int y = bar.bottom; y >= 0; --y) {
      const cv::Vec3b c = chart.at<cv::Vec3b>(y, x);
      if (BlueDominant(c)) {
        ++bar.blue;
      } else if (RedDominant(c)) {
        ++bar.red;
      } else if (!White(c)) {
        continue;  // an anti-aliased row between the parts
      } else {
        break;
      }
    }
    bar.height = bar.blue + bar.red;
  }
  return bars;
}

// Bins of 1 over [0, 4]: 1, 4, 2 and 1 values (4.0 itself is in range, in
// the last bin), and two beyond the range, stacked in red on the last bar.
TEST(PlotHistogram, BarHeightsFollowTheCounts) {
  const std::vector<double> values = {
      0.5, 1.2, 1.4, 1.6, 1.8, 2.5, 2.7, 4.0, 7.0, 100.0, kNaN};
  const cv::Mat chart =
      PlotHistogram(values, 4, 4.0, "mm", 3.0, "cut-off", "residuals");
  ExpectChart(chart);
  const std::vector<Bar> bars = FindBars(chart);
  ASSERT_EQ(bars.size(), 4u);
  // The 4-value bar spans the plot's height (the count axis ends at 4).
  const double px_per_count = bars[1].height / 4.0;
  EXPECT_GT(px_per_count, 60.0);
  // Anti-aliased ends: within 2 px of the count times the scale.
  constexpr double kEdgePx = 2.0;
  const int totals[4] = {1, 4, 2, 3};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(bars[i].height, totals[i] * px_per_count, kEdgePx) << i;
    EXPECT_NEAR(bars[i].bottom, bars[1].bottom, 1) << i;
    // Equal widths, in order from left to right.
    EXPECT_NEAR(bars[i].last_column - bars[i].first_column,
                bars[1].last_column - bars[1].first_column,
                2)
        << i;
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bars[i].red, 0) << i;
  // The last bar: one in-range value in blue under the two beyond it in red.
  EXPECT_NEAR(bars[3].blue, 1 * px_per_count, kEdgePx);
  EXPECT_NEAR(bars[3].red, 2 * px_per_count, kEdgePx);
  EXPECT_GT(bars[3].first_column, bars[2].last_column);

  // One value among 2000 in each of two bins still gets a bar (2 px).
  std::vector<double> many(2000, 0.5);
  many.insert(many.end(), 2000, 1.5);
  many.push_back(3.5);
  const cv::Mat lone = PlotHistogram(many, 4, 4.0, "mm", std::nullopt, "", "");
  const std::vector<Bar> big = FindBars(lone);
  ASSERT_EQ(big.size(), 2u);
  const int bin_px = big[1].first_column - big[0].first_column;
  const int lone_column = big[0].first_column + bin_px * 3 + bin_px / 2;
  // The row next to the axis line is blended with it; the one above is not.
  const int row = big[0].bottom - 1;
  EXPECT_TRUE(BlueDominant(lone.at<cv::Vec3b>(row, lone_column)));
  EXPECT_TRUE(White(lone.at<cv::Vec3b>(row - 2, lone_column)));
  EXPECT_TRUE(White(lone.at<cv::Vec3b>(row, lone_column - bin_px)));

  // Without range_max the range ends at the highest value (100): the two
  // high values are their own bins and there is no red.
  const cv::Mat automatic =
      PlotHistogram(values, 50, 0.0, "mm", std::nullopt, "", "auto");
  ExpectChart(automatic);
  for (const Bar& bar : FindBars(automatic)) EXPECT_EQ(bar.red, 0);
}

TEST(PlotHistogram, EmptyAndNonFiniteInputsDrawNoBars) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const std::vector<double>& values :
       {std::vector<double>{}, std::vector<double>{kNaN, inf, -inf}}) {
    const cv::Mat chart =
        PlotHistogram(values, 20, 5.0, "mm", 2.0, "cut-off", "empty");
    ExpectChart(chart);
    EXPECT_TRUE(FindBars(chart).empty());
  }
  // One finite value among non-finite ones: one bar.
  EXPECT_EQ(
      FindBars(PlotHistogram({kNaN, 0.3, inf}, 10, 1.0, "mm", kNaN, "", ""))
          .size(),
      1u);
  // Odd bins, ranges, markers and values.
  ExpectChart(PlotHistogram({1.0, 2.0}, 0, kNaN, "", kNaN, "", ""));
  ExpectChart(PlotHistogram({1.0, 2.0}, 100000, -3.0, "", 1e9, "far", ""));
  ExpectChart(PlotHistogram({-1.0}, 5, 2.0, "mm", -5.0, "below", ""));
  ExpectChart(PlotHistogram({0.0, 0.0}, 5, 0.0, "", std::nullopt, "", ""));
  ExpectChart(PlotHistogram(
      {1e308, -1e308, 3.0}, 10, 0.0, "m", 0.0, "", std::string(300, 'x')));
}

constexpr int kCloudPanelTop = 68;
constexpr int kCloudPanelWidth = 381;
constexpr int kCloudPanelHeight = 380;

// The `view`-th (0, 1, 2) panel of a cloud-view picture, inside its border,
// without its caption line.
cv::Rect CloudPanel(int view) {
  return cv::Rect(16 + view * (kCloudPanelWidth + 12) + 1,
                  kCloudPanelTop + 26,
                  kCloudPanelWidth - 2,
                  kCloudPanelHeight - 27);
}

bool Bluish(const cv::Vec3b& bgr) {
  return bgr[0] > bgr[1] + 30 && bgr[0] > bgr[2] + 60;
}
bool Orangeish(const cv::Vec3b& bgr) {
  return bgr[2] > 150 && bgr[2] > bgr[0] + 80;
}

// The bounding box of the pixels of `rect` that pass `is_colour`.
template <typename Predicate>
cv::Rect Extent(const cv::Mat& image,
                const cv::Rect& rect,
                Predicate is_colour) {
  std::vector<cv::Point> points;
  for (int y = rect.y; y < rect.br().y; ++y) {
    for (int x = rect.x; x < rect.br().x; ++x) {
      if (is_colour(image.at<cv::Vec3b>(y, x))) points.emplace_back(x, y);
    }
  }
  return points.empty() ? cv::Rect() : cv::boundingRect(points);
}

// Points spread over a box, from a fixed seed.
std::vector<Eigen::Vector3d> BoxCloud(int n,
                                      const Eigen::Vector3d& size,
                                      unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    points.push_back(Eigen::Vector3d(unit(random), unit(random), unit(random))
                         .cwiseProduct(size));
  }
  return points;
}

TEST(PlotCloudViews, SizeAndType) {
  const std::vector<Eigen::Vector3d> cloud = BoxCloud(200, {1.0, 0.5, 0.2}, 3);
  for (const cv::Mat& image :
       {PlotCloudViews(cloud, cloud, "target", "source", "clouds"),
        PlotCloudViews({}, {}, "", "", ""),
        PlotCloudViews(cloud, {}, "a", "b", "t", 10)}) {
    EXPECT_EQ(image.type(), CV_8UC3);
    EXPECT_EQ(image.cols, 1200);
    EXPECT_EQ(image.rows, 460);
  }
}

// A flat cloud 1 m x 0.3 m x 0.01 m, turned: seen along its thinnest axis
// (left) it is 1 x 0.3, along its longest (right) 0.3 x 0.01, at one scale.
TEST(PlotCloudViews, ViewsFollowThePrincipalAxesAtOneScale) {
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  std::vector<Eigen::Vector3d> cloud;
  for (const Eigen::Vector3d& p : BoxCloud(4000, {1.0, 0.3, 0.01}, 5)) {
    cloud.push_back(rotation * p + Eigen::Vector3d(2.0, -1.0, 0.5));
  }
  const cv::Mat image = PlotCloudViews(cloud, {}, "flat", "", "flat cloud");
  const cv::Rect thin = Extent(image, CloudPanel(0), Bluish);
  const cv::Rect middle = Extent(image, CloudPanel(1), Bluish);
  const cv::Rect longest = Extent(image, CloudPanel(2), Bluish);
  // The 1 m side fills the left panel's width (less the margins).
  EXPECT_GT(thin.width, 300);
  // Sampling leaves the box up to ~1 % short of its sides, the dots add 2 px.
  constexpr double kRatioTol = 0.04;
  EXPECT_NEAR(static_cast<double>(thin.height) / thin.width, 0.3, kRatioTol);
  EXPECT_NEAR(static_cast<double>(middle.width) / thin.width, 1.0, kRatioTol);
  EXPECT_LT(middle.height, 10);  // 0.01 m: about 3 px and the dots
  EXPECT_NEAR(static_cast<double>(longest.width) / thin.width, 0.3, kRatioTol);
  EXPECT_LT(longest.height, 10);
}

// Two identical clouds, thinned: both get the same subset, so each dot of the
// second lies on a dot of the first. A shifted copy does not.
// Two identical clouds, thinned: both get the same subset, so each dot of the
// second lies on a dot of the first. A shifted copy does not. The first cloud
// has far corners (beyond the shifted copy), so all three pictures have the
// same scale and views.
TEST(PlotCloudViews, IdenticalCloudsGiveIdenticalMarks) {
  std::vector<Eigen::Vector3d> cloud = BoxCloud(3000, {1.0, 0.7, 0.4}, 11);
  for (int k = 0; k < 8; ++k) {
    cloud.push_back(
        {k & 1 ? 0.6 : -0.6, k & 2 ? 0.45 : -0.45, k & 4 ? 0.3 : -0.3});
  }
  std::vector<Eigen::Vector3d> shifted(cloud.begin(), cloud.end() - 8);
  for (Eigen::Vector3d& p : shifted) p += Eigen::Vector3d(0.03, 0.04, 0.05);
  constexpr int kShown = 300;
  const cv::Mat alone = PlotCloudViews(cloud, {}, "a", "b", "t", kShown);
  const cv::Mat both = PlotCloudViews(cloud, cloud, "a", "b", "t", kShown);
  const cv::Mat moved = PlotCloudViews(cloud, shifted, "a", "b", "t", kShown);
  // The second cloud's marks: orange pixels that differ from the picture
  // without it; and how many of them are on a mark of the first.
  auto on_first = [&](const cv::Mat& with_second) {
    int marks = 0;
    int on = 0;
    for (int view = 0; view < 3; ++view) {
      const cv::Rect rect = CloudPanel(view);
      for (int y = rect.y; y < rect.br().y; ++y) {
        for (int x = rect.x; x < rect.br().x; ++x) {
          const cv::Vec3b c = with_second.at<cv::Vec3b>(y, x);
          if (c == alone.at<cv::Vec3b>(y, x) || !Orangeish(c)) continue;
          ++marks;
          on += !White(alone.at<cv::Vec3b>(y, x));
        }
      }
    }
    return std::make_pair(marks, on);
  };
  // No orange without the second cloud.
  for (int view = 0; view < 3; ++view) {
    EXPECT_EQ(Extent(alone, CloudPanel(view), Orangeish).area(), 0) << view;
  }
  // Where a first dot is drawn after its twin it hides it: about half show.
  const auto [marks, on] = on_first(both);
  EXPECT_GT(marks, 500);  // ~150 dots of ~4 px in three views
  EXPECT_EQ(on, marks);
  const auto [moved_marks, moved_on] = on_first(moved);
  EXPECT_GT(moved_marks, 1000);
  EXPECT_LT(moved_on, 0.6 * moved_marks);
}

TEST(PlotCloudViews, ThinningIsDeterministicAndBounded) {
  const std::vector<Eigen::Vector3d> cloud =
      BoxCloud(5000, {1.0, 0.7, 0.4}, 13);
  const cv::Mat a = PlotCloudViews(cloud, cloud, "a", "b", "t", 200);
  const cv::Mat b = PlotCloudViews(cloud, cloud, "a", "b", "t", 200);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  // Fewer dots cover fewer pixels than all of them.
  const cv::Mat all = PlotCloudViews(cloud, cloud, "a", "b", "t", 5000);
  auto coloured = [](const cv::Mat& image) {
    int count = 0;
    for (int view = 0; view < 3; ++view) {
      const cv::Rect rect = CloudPanel(view);
      for (int y = rect.y; y < rect.br().y; ++y) {
        for (int x = rect.x; x < rect.br().x; ++x) {
          const cv::Vec3b c = image.at<cv::Vec3b>(y, x);
          count += Bluish(c) || Orangeish(c);
        }
      }
    }
    return count;
  };
  EXPECT_GT(coloured(a), 300);
  EXPECT_LT(coloured(a), coloured(all) / 5);
  // A non-positive limit draws all points.
  EXPECT_EQ(
      cv::norm(
          PlotCloudViews(cloud, cloud, "a", "b", "t", 0), all, cv::NORM_INF),
      0.0);
}

TEST(PlotCloudViews, EmptyAndNonFiniteInputsDrawNoDots) {
  const std::vector<Eigen::Vector3d> nan_points = {
      {kNaN, 0, 0}, {0, std::numeric_limits<double>::infinity(), 1}};
  for (const cv::Mat& image :
       {PlotCloudViews({}, {}, "", "", "empty"),
        PlotCloudViews(nan_points, nan_points, "a", "b", "nan")}) {
    ASSERT_EQ(image.type(), CV_8UC3);
    for (int view = 0; view < 3; ++view) {
      EXPECT_EQ(Extent(image, CloudPanel(view), Bluish).area(), 0) << view;
      EXPECT_EQ(Extent(image, CloudPanel(view), Orangeish).area(), 0) << view;
    }
  }
  // Non-finite points among finite ones are skipped; the rest is drawn.
  std::vector<Eigen::Vector3d> mixed = BoxCloud(100, {1.0, 0.5, 0.2}, 17);
  mixed.insert(mixed.begin() + 10, nan_points.begin(), nan_points.end());
  const cv::Mat image = PlotCloudViews(mixed, {}, "a", "b", "mixed");
  EXPECT_GT(Extent(image, CloudPanel(0), Bluish).area(), 10000);
  // A lone point, and far or huge coordinates.
  EXPECT_EQ(PlotCloudViews({{1, 2, 3}}, {{1, 2, 3}}, "", "", "").type(),
            CV_8UC3);
  EXPECT_EQ(
      PlotCloudViews(
          {{1e300, -1e300, 1e300}, {0, 0, 0}}, {{1e5, 1e5, 1e5}}, "", "", "")
          .type(),
      CV_8UC3);
}

// A structured scene (a box standing on a floor patch, with a ball beside
// it), `n` points with 2 mm of noise, from `seed`.
std::vector<Eigen::Vector3d> SceneCloud(int n, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const double pick = unit(random);
    const double a = unit(random);
    const double b = unit(random);
    Eigen::Vector3d p;
    if (pick < 0.45) {  // the floor, 1.2 m x 0.8 m
      p = Eigen::Vector3d(1.2 * a - 0.6, 0.8 * b - 0.4, 0.0);
    } else if (pick < 0.8) {  // the box's top and two sides, 0.4 x 0.3 x 0.25
      const int face = static_cast<int>(unit(random) * 3);
      if (face == 0) {
        p = Eigen::Vector3d(-0.4 + 0.4 * a, -0.25 + 0.3 * b, 0.25);
      } else if (face == 1) {
        p = Eigen::Vector3d(-0.4 + 0.4 * a, -0.25, 0.25 * b);
      } else {
        p = Eigen::Vector3d(0.0, -0.25 + 0.3 * a, 0.25 * b);
      }
    } else {  // the upper half of a ball of 0.12 m radius
      const double z = b;
      const double phi = 2.0 * M_PI * a;
      const double r = std::sqrt(1.0 - z * z);
      p = Eigen::Vector3d(0.3, 0.15, 0.0) +
          0.12 * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
    }
    points.push_back(
        p + Eigen::Vector3d(noise(random), noise(random), noise(random)));
  }
  return points;
}

// Sample pictures for looking at, written only when CALIB_PLOTS_PREVIEW_DIR
// names an existing folder.
TEST(PlotHistogramAndCloudViews, WritePreviewsWhenAsked) {
  const char* folder = std::getenv("CALIB_PLOTS_PREVIEW_DIR");
  if (folder == nullptr) GTEST_SKIP() << "CALIB_PLOTS_PREVIEW_DIR not set";
  const std::string dir = folder;
  std::mt19937 random(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> residuals_mm;
  for (int i = 0; i < 5000; ++i)
    residuals_mm.push_back(std::abs(normal(random)));
  for (double outlier : {4.2, 5.5, 7.0, 9.5, 12.0, 30.0}) {
    residuals_mm.push_back(outlier);
  }
  residuals_mm.push_back(kNaN);
  EXPECT_TRUE(cv::imwrite(dir + "/histogram.png",
                          PlotHistogram(residuals_mm,
                                        40,
                                        5.0,
                                        "mm",
                                        3.0,
                                        "cut-off",
                                        "ICP residuals (point to plane)")));
  EXPECT_TRUE(cv::imwrite(dir + "/histogram_auto.png",
                          PlotHistogram(residuals_mm,
                                        60,
                                        0.0,
                                        "mm",
                                        3.0,
                                        "cut-off",
                                        "ICP residuals, automatic range")));
  EXPECT_TRUE(cv::imwrite(
      dir + "/histogram_empty.png",
      PlotHistogram({}, 40, 5.0, "mm", 3.0, "cut-off", "No residuals")));

  const std::vector<Eigen::Vector3d> target = SceneCloud(20000, 1);
  const std::vector<Eigen::Vector3d> source_in_target = SceneCloud(20000, 2);
  // The source 20 degrees off about (1, 2, 3) and 8 cm away, as before
  // alignment; after alignment it is back on the target.
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(20.0 * M_PI / 180.0,
                        Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  std::vector<Eigen::Vector3d> misaligned;
  for (const Eigen::Vector3d& p : source_in_target) {
    misaligned.push_back(rotation * p + Eigen::Vector3d(0.08, -0.05, 0.06));
  }
  EXPECT_TRUE(cv::imwrite(
      dir + "/clouds_before.png",
      PlotCloudViews(
          target, misaligned, "target", "source", "Before alignment")));
  EXPECT_TRUE(cv::imwrite(dir + "/clouds_after.png",
                          PlotCloudViews(target,
                                         source_in_target,
                                         "target",
                                         "source (aligned)",
                                         "After alignment: RMS 2.1 mm")));
  std::vector<Eigen::Vector3d> with_nan = misaligned;
  with_nan[5].x() = kNaN;
  EXPECT_TRUE(
      cv::imwrite(dir + "/clouds_thinned.png",
                  PlotCloudViews(target,
                                 with_nan,
                                 "scan_2024_06_11_station_03_target.ply",
                                 "scan_2024_06_11_station_04_source.ply",
                                 "Before alignment, 3000 points of each shown",
                                 3000)));
  EXPECT_TRUE(cv::imwrite(
      dir + "/clouds_empty.png",
      PlotCloudViews({}, {{kNaN, 0, 0}}, "target", "source", "No points")));
}

}  // namespace
}  // namespace calib
