// ReadThermalBag (apps/thermal_bag_input.h) on a fake calib::Bag: pairing,
// ROS's selection rule, the images it decodes, the camera_info topics and
// each error's message. Drawn chessboards (fronto-parallel, a few ms each);
// the end-to-end run on a real bag is tests/apps/calib_thermal_bag_test.cc.
#include "apps/thermal_bag_input.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;

struct FakeTopic {
  std::string type = "sensor_msgs/Image";
  std::vector<BagImage> images;
  std::vector<BagCameraInfo> infos;
};

// A bag held in memory; counts the images it hands out per topic.
class FakeBag : public Bag {
 public:
  explicit FakeBag(std::map<std::string, FakeTopic> topics)
      : data_(std::move(topics)) {
    for (const auto& [name, t] : data_) {
      topics_.push_back(
          {name,
           t.type,
           static_cast<std::int64_t>(t.images.size() + t.infos.size())});
    }
  }
  const std::string& path() const override { return path_; }
  const std::vector<BagTopic>& topics() const override { return topics_; }

  bool ImageStamps(const std::string& topic,
                   std::vector<double>* stamps_s,
                   std::string* error) override {
    const FakeTopic* t = Find(topic, error);
    if (!t) return false;
    stamps_s->clear();
    for (const BagImage& image : t->images) stamps_s->push_back(image.stamp_s);
    return true;
  }
  bool ReadImages(const std::string& topic,
                  const std::function<bool(std::size_t)>& wanted,
                  const std::function<bool(BagImage&&)>& visit,
                  std::string* error) override {
    const FakeTopic* t = Find(topic, error);
    if (!t) return false;
    for (std::size_t i = 0; i < t->images.size(); ++i) {
      if (wanted && !wanted(i)) continue;
      ++decoded[topic];
      BagImage copy = t->images[i];
      copy.index = i;
      copy.image = t->images[i].image.clone();
      if (!visit(std::move(copy))) break;
    }
    return true;
  }
  bool ReadCameraInfos(const std::string& topic,
                       std::vector<BagCameraInfo>* infos,
                       std::string* error) override {
    auto it = data_.find(topic);
    if (it == data_.end() || it->second.type != "sensor_msgs/CameraInfo") {
      *error = path_ + ": " + topic + ": not a camera_info topic";
      return false;
    }
    *infos = it->second.infos;
    return true;
  }
  bool ReadTransforms(std::vector<BagTransform>*, std::string*) override {
    return true;
  }

  std::map<std::string, int> decoded;  // images visited, per topic

 private:
  const FakeTopic* Find(const std::string& topic, std::string* error) const {
    auto it = data_.find(topic);
    if (it == data_.end()) {
      *error = path_ + ": no topic " + topic + "; " + DescribeTopics(topics_);
      return nullptr;
    }
    if (it->second.type != "sensor_msgs/Image") {
      *error = path_ + ": " + topic + " is a " + it->second.type +
               " topic, not an image topic";
      return nullptr;
    }
    return &it->second;
  }
  std::string path_ = "fake.bag";
  std::map<std::string, FakeTopic> data_;
  std::vector<BagTopic> topics_;
};

// A 6x5-inner-corner chessboard (7x6 squares with a white margin of half a
// square) at (x0, y0) with squares of `square_px`, on grey; blurred a little.
cv::Mat DrawBoard(cv::Size size, int x0, int y0, int square_px, bool colour) {
  cv::Mat image(size, CV_8UC1, cv::Scalar(120));
  const int margin = square_px / 2;
  cv::rectangle(image,
                cv::Rect(x0 - margin,
                         y0 - margin,
                         7 * square_px + 2 * margin,
                         6 * square_px + 2 * margin),
                cv::Scalar(235),
                cv::FILLED);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 7; ++c) {
      if ((r + c) % 2) continue;
      cv::rectangle(
          image,
          cv::Rect(
              x0 + c * square_px, y0 + r * square_px, square_px, square_px),
          cv::Scalar(20),
          cv::FILLED);
    }
  }
  cv::GaussianBlur(image, image, cv::Size(0, 0), 0.8);
  if (colour) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  return image;
}

struct Pose {
  int x0, y0, square_px;
};
// Five views far apart (ROS's distance > 0.2 from each other).
const std::vector<Pose> kPoses = {{60, 60, 40},
                                  {300, 200, 35},
                                  {100, 250, 30},
                                  {300, 40, 40},
                                  {200, 150, 45}};

BagImage Image(double stamp_s, const std::string& encoding, cv::Mat image) {
  BagImage m;
  m.stamp_s = stamp_s;
  m.encoding = encoding;
  m.image = std::move(image);
  return m;
}

CameraInfo Info(int width, int height, double f, double cx, double cy) {
  CameraInfo info;
  info.image_width = width;
  info.image_height = height;
  info.camera_matrix << f, 0, cx, 0, f, cy, 0, 0, 1;
  info.distortion_coefficients = {0, 0, 0, 0, 0};
  info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
  return info;
}

// The test bag: the five views at 1 s apart (stamps jittered by up to 50
// ms), then a sixth triplet of the first view again, a seventh whose RGB
// image shows no board, a thermal message with no partner, and camera_info
// topics for both cameras.
// With num_views < 5: only those views, without the three extras (a bag for
// the error cases, which need no selection: fewer detections).
std::map<std::string, FakeTopic> Topics(std::size_t num_views = 5) {
  std::map<std::string, FakeTopic> topics;
  const double jitter[] = {0.03, -0.05, 0.01, 0.04, -0.02, 0.0, 0.05};
  const bool extras = num_views == kPoses.size();
  std::vector<Pose> poses(kPoses.begin(), kPoses.begin() + num_views);
  if (extras) poses.push_back(kPoses[0]);
  for (std::size_t k = 0; k < poses.size() + (extras ? 1 : 0); ++k) {
    const double t = 100.0 + k;
    const Pose& p = poses[std::min(k, poses.size() - 1)];
    const bool blank = k == poses.size();
    topics["/rgb"].images.push_back(
        Image(t,
              "bgr8",
              blank ? cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 120, 120))
                    : DrawBoard({640, 480}, p.x0, p.y0, p.square_px, true)));
    topics["/depth"].images.push_back(
        Image(t + jitter[k % 7],
              "16UC1",
              cv::Mat(480, 640, CV_16UC1, cv::Scalar(400))));
    topics["/thermal"].images.push_back(Image(
        t - jitter[(k + 3) % 7],
        "mono8",
        // Inverted, as a heated board shows (the detector's first try).
        255 -
            DrawBoard({320, 240}, p.x0 / 2, p.y0 / 2, p.square_px / 2, false)));
  }
  if (extras) {
    topics["/thermal"].images.push_back(
        Image(150.0, "mono8", cv::Mat(240, 320, CV_8UC1, cv::Scalar(90))));
  }
  topics["/rgb_info"].type = "sensor_msgs/CameraInfo";
  topics["/rgb_info"].infos.push_back(
      {99.0, "rgb", Info(640, 480, 600, 320, 240)});
  topics["/thermal_info"].type = "sensor_msgs/CameraInfo";
  topics["/thermal_info"].infos.push_back(
      {99.0, "thermal", Info(320, 240, 300, 160, 120)});
  topics["/chatter"].type = "std_msgs/String";
  return topics;
}

ThermalBagOptions Options() {
  ThermalBagOptions options;
  options.rgb_topic = "/rgb";
  options.depth_topic = "/depth";
  options.thermal_topic = "/thermal";
  options.rgb_info_topic = "/rgb_info";
  options.thermal_info_topic = "/thermal_info";
  std::string error;
  EXPECT_TRUE(ParseBoardSpec("chessboard:6x5:0.0205", &options.board, &error))
      << error;
  return options;
}

TEST(ReadThermalBag, PairsSelectsAndDecodesOnlyWhatItNeeds) {
  FakeBag bag(Topics());
  ThermalBagData data;
  std::string error;
  ASSERT_TRUE(ReadThermalBag(bag, Options(), &data, &error)) << error;
  EXPECT_EQ(data.num_triplets, 7u);  // the lone thermal message pairs with none
  ASSERT_EQ(data.frames.size(),
            5u);  // the repeated view and the blank left out
  for (std::size_t f = 0; f < 5; ++f) {
    const ThermalBagFrame& frame = data.frames[f];
    EXPECT_DOUBLE_EQ(frame.rgb_stamp_s, 100.0 + f);
    EXPECT_LE(std::abs(frame.depth_stamp_s - frame.rgb_stamp_s), 0.05 + 1e-9);
    EXPECT_LE(std::abs(frame.thermal_stamp_s - frame.rgb_stamp_s), 0.05 + 1e-9);
    EXPECT_EQ(frame.rgb.type(), CV_8UC3);
    EXPECT_EQ(frame.depth.type(), CV_16UC1);
    EXPECT_EQ(frame.thermal.type(), CV_8UC1);
    EXPECT_EQ(frame.rgb_px.size(), 30u);
    EXPECT_EQ(frame.thermal_px.size(), 30u);
    // The first corner at the board's first inner corner (either end: the
    // detectors' order is geometric).
    const Pose& p = kPoses[f];
    EXPECT_EQ(frame.rgb_label,
              "fake.bag: /rgb at " + std::to_string(100 + f) + ".000000 s");
    const double x = frame.rgb_px[0].x(), y = frame.rgb_px[0].y();
    const bool near_first = std::abs(x - (p.x0 + p.square_px)) < 2 &&
                            std::abs(y - (p.y0 + p.square_px)) < 2;
    const bool near_last = std::abs(x - (p.x0 + 6 * p.square_px)) < 2 &&
                           std::abs(y - (p.y0 + 5 * p.square_px)) < 2;
    EXPECT_TRUE(near_first || near_last) << x << " " << y;
    EXPECT_EQ(frame.name,
              "frame " + std::to_string(f) + " (/rgb at " +
                  std::to_string(100 + f) + ".000000 s)");
  }
  // Skipped: the blank RGB image and the repeated view.
  ASSERT_EQ(data.skipped.size(), 2u);
  EXPECT_THAT(data.skipped[0],
              HasSubstr("fake.bag: /rgb at 106.000000 s: no board in the RGB"));
  EXPECT_THAT(data.skipped[1], HasSubstr("1 triplet(s) whose board view"));
  // Decoded: the 7 paired RGB images and the 5 kept again; the 6 thermal
  // images whose RGB image shows the board and the 5 kept again; the 5 kept
  // depth images only.
  EXPECT_EQ(bag.decoded["/rgb"], 7 + 5);
  EXPECT_EQ(bag.decoded["/thermal"], 6 + 5);
  EXPECT_EQ(bag.decoded["/depth"], 5);
  // The cameras of the camera_info topics.
  ASSERT_TRUE(data.rgb_camera);
  EXPECT_EQ(data.rgb_camera->params[0], 600.0);
  EXPECT_EQ(data.rgb_camera->image_size, Eigen::Vector2i(640, 480));
  ASSERT_TRUE(data.thermal_camera);
  EXPECT_EQ(data.thermal_camera->type, CameraModelType::kRadtan5);
  EXPECT_EQ(data.thermal_camera->params.size(), 9u);
  EXPECT_EQ(data.rgb_size, Eigen::Vector2i(640, 480));
  EXPECT_EQ(data.thermal_size, Eigen::Vector2i(320, 240));
  EXPECT_THAT(data.log.front(),
              HasSubstr("7 triplets within --max_sync_dt=0.2"));
  EXPECT_THAT(data.log.front(), HasSubstr("1 thermal"));  // not paired
}

// --align --bag's reading: every paired triplet (no board, no selection),
// each decoded when asked and nothing else.
TEST(ThermalBagTriplets, EveryPairedTripletDecodedOneAtATime) {
  FakeBag bag(Topics());
  ThermalBagTriplets triplets;
  std::vector<std::string> log;
  std::string error;
  ASSERT_TRUE(triplets.Open(&bag, Options(), &log, &error)) << error;
  ASSERT_EQ(log.size(), 1u);
  EXPECT_THAT(log[0], HasSubstr("7 triplets within --max_sync_dt=0.2"));
  ASSERT_EQ(triplets.size(), 7u);    // the blank and the repeat included
  EXPECT_TRUE(bag.decoded.empty());  // only the stamps so far
  for (std::size_t k = 0; k < triplets.size(); ++k) {
    EXPECT_DOUBLE_EQ(triplets.rgb_stamp_s(k), 100.0 + k);
    ThermalBagFrame frame;
    ASSERT_TRUE(triplets.Read(k, &frame, &error)) << error;
    EXPECT_EQ(bag.decoded["/rgb"], static_cast<int>(k + 1));
    EXPECT_EQ(bag.decoded["/depth"], static_cast<int>(k + 1));
    EXPECT_EQ(bag.decoded["/thermal"], static_cast<int>(k + 1));
    EXPECT_DOUBLE_EQ(frame.rgb_stamp_s, 100.0 + k);
    EXPECT_LE(std::abs(frame.depth_stamp_s - frame.rgb_stamp_s), 0.05 + 1e-9);
    EXPECT_LE(std::abs(frame.thermal_stamp_s - frame.rgb_stamp_s), 0.05 + 1e-9);
    EXPECT_EQ(frame.rgb.type(), CV_8UC3);
    EXPECT_EQ(frame.depth.type(), CV_16UC1);
    EXPECT_EQ(frame.thermal.size(), cv::Size(320, 240));
    EXPECT_EQ(frame.name,
              "frame " + std::to_string(k) + " (/rgb at " +
                  std::to_string(100 + k) + ".000000 s)");
    EXPECT_THAT(frame.thermal_label, HasSubstr("fake.bag: /thermal at "));
  }
}

TEST(ThermalBagTriplets, Errors) {
  std::string error;
  std::vector<std::string> log;
  {
    FakeBag bag(Topics());
    ThermalBagOptions options = Options();
    options.thermal_topic = "/nope";
    ThermalBagTriplets triplets;
    EXPECT_FALSE(triplets.Open(&bag, options, &log, &error));
    EXPECT_THAT(error, HasSubstr("no topic /nope"));
    EXPECT_THAT(error, HasSubstr("/thermal (sensor_msgs/Image"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    topics["/depth"].images[1].image = cv::Mat(240, 320, CV_16UC1);
    FakeBag bag(topics);
    ThermalBagTriplets triplets;
    ASSERT_TRUE(triplets.Open(&bag, Options(), &log, &error)) << error;
    ThermalBagFrame frame;
    ASSERT_TRUE(triplets.Read(0, &frame, &error)) << error;
    EXPECT_FALSE(triplets.Read(1, &frame, &error));
    EXPECT_THAT(error, HasSubstr("fake.bag: /depth at "));
    EXPECT_THAT(error, HasSubstr("the depth images before it 640x480"));
  }
}

TEST(ReadThermalBag, MetricDepthBecomesDepthUnits) {
  std::map<std::string, FakeTopic> topics = Topics(2);
  for (BagImage& m : topics["/depth"].images) {
    m.encoding = "32FC1";
    m.image = cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.4004f));
    m.image.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
    m.image.at<float>(0, 1) = -1.0f;
    m.image.at<float>(0, 2) = 100.0f;  // past 65535 mm
  }
  FakeBag bag(topics);
  ThermalBagData data;
  std::string error;
  ASSERT_TRUE(ReadThermalBag(bag, Options(), &data, &error)) << error;
  ASSERT_FALSE(data.frames.empty());
  const cv::Mat& depth = data.frames[0].depth;
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.at<std::uint16_t>(10, 10), 400);
  EXPECT_EQ(depth.at<std::uint16_t>(0, 0), 0);
  EXPECT_EQ(depth.at<std::uint16_t>(0, 1), 0);
  EXPECT_EQ(depth.at<std::uint16_t>(0, 2), 0);
}

TEST(ReadThermalBag, ZeroCameraMatrixInTheThermalInfoMeansNoGuess) {
  std::map<std::string, FakeTopic> topics = Topics(2);
  topics["/thermal_info"].infos[0].info.camera_matrix.setZero();
  FakeBag bag(topics);
  ThermalBagData data;
  std::string error;
  ASSERT_TRUE(ReadThermalBag(bag, Options(), &data, &error)) << error;
  EXPECT_FALSE(data.thermal_camera);
  EXPECT_THAT(data.thermal_info_note, HasSubstr("no calibration"));
}

// Each failure: false, the message naming the bag (and topic and stamp).
std::string Fails(std::map<std::string, FakeTopic> topics,
                  ThermalBagOptions options = Options()) {
  FakeBag bag(std::move(topics));
  ThermalBagData data;
  std::string error;
  EXPECT_FALSE(ReadThermalBag(bag, options, &data, &error));
  EXPECT_THAT(error, HasSubstr("fake.bag"));
  return error;
}

TEST(ReadThermalBag, Errors) {
  {
    ThermalBagOptions options = Options();
    options.thermal_topic = "/lepton";
    const std::string error = Fails(Topics(), options);
    EXPECT_THAT(error, HasSubstr("no topic /lepton"));
    EXPECT_THAT(error, HasSubstr("/thermal (sensor_msgs/Image, 8 messages)"));
  }
  {
    ThermalBagOptions options = Options();
    options.depth_topic = "/chatter";
    EXPECT_THAT(Fails(Topics(2), options), HasSubstr("not an image topic"));
  }
  {
    ThermalBagOptions options = Options();
    options.rgb_info_topic = "/rgb";
    EXPECT_THAT(Fails(Topics(2), options), HasSubstr("not a camera_info"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    for (BagImage& m : topics["/thermal"].images) m.stamp_s += 1.5;
    const std::string error = Fails(topics);
    EXPECT_THAT(error,
                HasSubstr("no RGB frame has both a depth and a thermal "
                          "message within --max_sync_dt=0.2 s"));
    EXPECT_THAT(error, HasSubstr("the nearest thermal message 0.460 s"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    topics["/depth"].images[0].encoding = "mono8";
    topics["/depth"].images[0].image = cv::Mat(480, 640, CV_8UC1);
    EXPECT_THAT(Fails(topics),
                HasSubstr("fake.bag: /depth at 100.030000 s: the depth image "
                          "is mono8"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    topics["/depth"].images[0].image = cv::Mat(240, 320, CV_16UC1);
    EXPECT_THAT(Fails(topics),
                HasSubstr("fake.bag: /depth at 100.030000 s: the depth image "
                          "is 320x240, its RGB image fake.bag: /rgb at "
                          "100.000000 s is 640x480"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    cv::resize(topics["/rgb"].images[1].image,
               topics["/rgb"].images[1].image,
               cv::Size(800, 600));
    EXPECT_THAT(Fails(topics),
                HasSubstr("fake.bag: /rgb at 101.000000 s: the RGB image is "
                          "800x600, the RGB images before it 640x480"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    topics["/thermal"].images[1].encoding = "32FC1";
    topics["/thermal"].images[1].image = cv::Mat(240, 320, CV_32FC1);
    EXPECT_THAT(Fails(topics), HasSubstr("the thermal image is 32FC1"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    topics["/rgb_info"].infos[0].info.image_width = 1280;
    topics["/rgb_info"].infos[0].info.image_height = 720;
    EXPECT_THAT(Fails(topics),
                HasSubstr("fake.bag: /rgb_info at 99.000000 s: the camera_info "
                          "is for 1280x720 images, the RGB images are "
                          "640x480"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    topics["/rgb_info"].infos.clear();
    EXPECT_THAT(Fails(topics), HasSubstr("/rgb_info has no camera_info"));
  }
  {
    std::map<std::string, FakeTopic> topics = Topics(2);
    topics["/rgb_info"].infos[0].info.camera_matrix.setZero();
    EXPECT_THAT(Fails(topics), HasSubstr("give --rgb_intrinsics"));
  }
}

}  // namespace
}  // namespace calib
