// calib_handeye --bag's station logic (apps/handeye_bag_input.h) against a
// fake calib::Bag: no ROS, and only the images asked for are rendered, so it
// runs everywhere, the sanitizer pass included. apps/calib_handeye_bag runs
// the same path end to end on a real bag.
#include "apps/handeye_bag_input.h"

#include "apps/app_util.h"
#include "core/synthetic/board_images.h"
#include "core/synthetic/robot_motions.h"

#include <glog/logging.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;

constexpr int kNumStops = 6;
constexpr double kT0 = 1700000000.0;
constexpr double kStopS = 1.0;
constexpr double kMoveS = 0.6;
constexpr double kClockOffsetS = 0.03;  // camera stamp - robot time

double StopBegin(int i) { return kT0 + i * (kStopS + kMoveS); }
double EndS() { return StopBegin(kNumStops - 1) + kStopS; }
int StopAt(double t) {
  for (int i = 0; i < kNumStops; ++i)
    if (t >= StopBegin(i) && t <= StopBegin(i) + kStopS) return i;
  return -1;
}

// A bag of one image topic, one camera_info topic and tf (base -> tool0 at
// 100 Hz); images are rendered when ReadImages asks for them.
class FakeBag : public Bag {
 public:
  FakeBag() {
    camera_.type = CameraModelType::kPinhole;
    camera_.params = {300.0, 300.0, 159.5, 119.5};
    camera_.image_size = Eigen::Vector2i(320, 240);
    RobotMotionOptions options;
    options.num_stations = kNumStops;
    options.camera = camera_;
    options.board = PlanarBoard{9, 6, 0.025};
    options.min_distance_m = 0.35;
    options.max_distance_m = 0.55;
    options.border_margin_px = 12.0;
    std::mt19937_64 rng(3);
    std::string error;
    auto motions = SynthesizeRobotMotions(options, &rng, &error);
    CHECK(motions) << error;
    motions_ = *motions;
    for (double t = kT0 + 0.05; t < EndS(); t += 0.1)
      stamps_.push_back(t + kClockOffsetS);
    info_.info.image_width = 320;
    info_.info.image_height = 240;
    info_.info.distortion_model = "plumb_bob";
    info_.info.camera_matrix = K(camera_.params.data());
    info_.info.distortion_coefficients.assign(5, 0.0);
    info_.stamp_s = kT0;
    topics_ = {{"/cam/image", "sensor_msgs/Image", 0},
               {"/cam/info", "sensor_msgs/CameraInfo", 1},
               {"/tf", "tf2_msgs/TFMessage", 0}};
    topics_[0].message_count = static_cast<int>(stamps_.size());
  }

  // base_from_gripper at robot time t; with never_still the arm turns all the
  // time.
  Rigid3 BaseFromGripper(double t) const {
    const auto& stops = motions_.true_base_from_gripper;
    int i = static_cast<int>(std::floor((t - kT0) / (kStopS + kMoveS)));
    i = std::max(0, std::min(kNumStops - 1, i));
    if (never_still)
      return stops[0] * Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(
                                   0.2 * (t - kT0), Eigen::Vector3d::UnitZ())),
                               Eigen::Vector3d::Zero());
    const double into = t - StopBegin(i);
    if (into <= kStopS || i == kNumStops - 1) return stops[i];
    const double s =
        0.5 - 0.5 * std::cos(M_PI * std::min(1.0, (into - kStopS) / kMoveS));
    return Rigid3(
        stops[i].rotation.slerp(s, stops[i + 1].rotation),
        (1 - s) * stops[i].translation + s * stops[i + 1].translation);
  }

  const std::string& path() const override { return path_; }
  const std::vector<BagTopic>& topics() const override { return topics_; }

  bool ImageStamps(const std::string& topic,
                   std::vector<double>* stamps_s,
                   std::string* error) override {
    if (!HasTopic(topic, "sensor_msgs/Image", error)) return false;
    *stamps_s = stamps_;
    return true;
  }
  bool ReadImages(const std::string& topic,
                  const std::function<bool(std::size_t)>& wanted,
                  const std::function<bool(BagImage&&)>& visit,
                  std::string* error) override {
    if (!HasTopic(topic, "sensor_msgs/Image", error)) return false;
    BoardImageOptions image_options;
    image_options.board = PlanarBoard{9, 6, 0.025};
    image_options.supersampling = 1;
    const BoardRenderer renderer(
        camera_.type, camera_.params, camera_.image_size, image_options);
    for (size_t k = 0; k < stamps_.size(); ++k) {
      if (wanted && !wanted(k)) continue;
      ++num_decoded;
      BagImage image;
      image.index = k;
      image.stamp_s = stamps_[k];
      image.encoding = "mono8";
      const Rigid3 camera_from_target =
          (BaseFromGripper(stamps_[k] - kClockOffsetS) * motions_.x).Inverse() *
          motions_.y;
      image.image = renderer.Render(camera_from_target, nullptr);
      if (!visit(std::move(image))) break;
    }
    return true;
  }
  bool ReadCameraInfos(const std::string& topic,
                       std::vector<BagCameraInfo>* infos,
                       std::string* error) override {
    if (!HasTopic(topic, "sensor_msgs/CameraInfo", error)) return false;
    *infos = {info_};
    return true;
  }
  bool ReadTransforms(std::vector<BagTransform>* transforms,
                      std::string*) override {
    transforms->clear();
    for (double t = kT0; t <= EndS() + 1e-9; t += 0.01) {
      BagTransform tf;
      tf.stamp_s = t;
      tf.parent_frame = "base";
      tf.child_frame = "tool0";
      tf.parent_from_child = BaseFromGripper(t);
      transforms->push_back(tf);
    }
    return true;
  }

  bool never_still = false;
  int num_decoded = 0;
  BagCameraInfo info_;
  RobotMotions motions_;

 private:
  bool HasTopic(const std::string& topic,
                const std::string& type,
                std::string* error) const {
    for (const BagTopic& t : topics_)
      if (t.name == topic && t.type == type) return true;
    *error = path_ + ": no topic " + topic + "; " + DescribeTopics(topics_);
    return false;
  }

  std::string path_ = "fake.bag";
  std::vector<BagTopic> topics_;
  std::vector<double> stamps_;
  CameraSpec camera_;
};

BagStationsRequest Request() {
  BagStationsRequest request;
  request.bag_path = "fake.bag";
  request.image_topic = "/cam/image";
  request.camera_info_topic = "/cam/info";
  request.base_frame = "base";
  request.gripper_frame = "tool0";
  request.board_text = "chessboard:9x6:0.025";
  std::string error;
  EXPECT_TRUE(ParseBoardSpec(request.board_text, &request.board, &error));
  return request;
}

TEST(HandeyeBagInput, OneStationPerStopFromTheStillImages) {
  FakeBag bag;
  ImageStations out;
  ::testing::internal::CaptureStderr();
  const int status = ReadBagStationsFrom(&bag, Request(), &out);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(status, kExitSuccess) << err;
  EXPECT_THAT(err, HasSubstr("6 stations (still images) of 90 images"));
  // Only the stations' images were decoded.
  EXPECT_EQ(bag.num_decoded, kNumStops);
  ASSERT_EQ(out.stations.poses.size(), kNumStops);
  ASSERT_EQ(out.stamps_s.size(), static_cast<size_t>(kNumStops));
  for (int i = 0; i < kNumStops; ++i) {
    EXPECT_EQ(StopAt(out.stamps_s[i] - kClockOffsetS), i);
    EXPECT_LT((out.stations.poses.base_from_gripper[i].translation -
               bag.motions_.true_base_from_gripper[i].translation)
                  .norm(),
              1e-9);
    EXPECT_THAT(out.stations.poses.labels[i], HasSubstr("/cam/image image "));
  }
  EXPECT_EQ(out.camera.image_size, Eigen::Vector2i(320, 240));
  EXPECT_GT(out.still.num_moving, 0);
}

TEST(HandeyeBagInput, NoStillStation) {
  FakeBag bag;
  bag.never_still = true;
  ImageStations out;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ReadBagStationsFrom(&bag, Request(), &out), kExitDataError);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err,
              HasSubstr("fake.bag: no still station among the 90 images "
                        "on /cam/image: "));
  EXPECT_THAT(err, HasSubstr("were taken while 'tool0' moved in 'base'"));
  EXPECT_EQ(bag.num_decoded, 0);
}

TEST(HandeyeBagInput, CameraInfoOfAnotherSize) {
  FakeBag bag;
  bag.info_.info.image_width = 640;
  bag.info_.info.image_height = 480;
  ImageStations out;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ReadBagStationsFrom(&bag, Request(), &out), kExitDataError);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err,
              HasSubstr("image is 320x240 but the camera_info on "
                        "/cam/info is for 640x480"));
}

TEST(HandeyeBagInput, MissingTopicsAndFrames) {
  FakeBag bag;
  ImageStations out;
  BagStationsRequest request = Request();
  request.camera_info_topic = "/cam/nope";
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ReadBagStationsFrom(&bag, request, &out), kExitDataError);
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err, HasSubstr("no topic /cam/nope; the bag's topics: "));

  request = Request();
  request.base_frame = "world";
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ReadBagStationsFrom(&bag, request, &out), kExitDataError);
  err = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(err,
              HasSubstr("fake.bag: cannot look up 'world' from 'tool0' at "
                        "1700000000.080 s (the first image on /cam/image): "
                        "frame 'world' is not in the tf data"));
}

}  // namespace
}  // namespace calib
