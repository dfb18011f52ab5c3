// ros/bag_reader.cc (core/io/bag.h over librosbag): bags written by
// calib_test_write_bag (tests/ros/write_bag.cc) from images made here, read
// back through OpenBag. Decoded pixels equal the source (exactly for the
// lossless encodings; Bayer within what bilinear demosaicing does), and every
// bad input is an error naming the bag, the topic and the stamp.
#include "core/io/bag.h"
#include "core/io/camera_yaml.h"
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;

constexpr int kWidth = 64;
constexpr int kHeight = 48;

// A smooth colour image (gradients: demosaicing is near exact there) with a
// few hard edges.
cv::Mat ColourImage() {
  cv::Mat image(kHeight, kWidth, CV_8UC3);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uint8_t>(3 * x),
                    static_cast<uint8_t>(4 * y + 20),
                    static_cast<uint8_t>(200 - 2 * x - y));
    }
  }
  cv::rectangle(
      image, cv::Rect(40, 30, 10, 8), cv::Scalar(255, 255, 255), cv::FILLED);
  return image;
}

cv::Mat Gray16Image() {
  cv::Mat image(kHeight, kWidth, CV_16UC1);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      image.at<uint16_t>(y, x) = static_cast<uint16_t>(1000 + 700 * x + 13 * y);
    }
  }
  return image;
}

CameraInfo TestCameraInfo() {
  CameraInfo info;
  info.camera_name = "cam";
  info.image_width = kWidth;
  info.image_height = kHeight;
  info.camera_matrix << 50, 0, 31.5, 0, 51, 23.5, 0, 0, 1;
  info.distortion_coefficients = {-0.1, 0.02, 0.001, -0.002, 0.0};
  info.projection_matrix = ProjectionFromCameraMatrix(info.camera_matrix);
  return info;
}

double MaxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  double max = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max);
  return max;
}

class BagReaderTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    colour_path_ = (folder_ / "colour.png").string();
    gray16_path_ = (folder_ / "gray16.png").string();
    jpeg_path_ = (folder_ / "colour.jpg").string();
    ASSERT_TRUE(cv::imwrite(colour_path_, ColourImage()));
    ASSERT_TRUE(cv::imwrite(gray16_path_, Gray16Image()));
    ASSERT_TRUE(
        cv::imwrite(jpeg_path_, ColourImage(), {cv::IMWRITE_JPEG_QUALITY, 95}));
    ost_path_ = (folder_ / "ost.yaml").string();
    testing::WriteAll(ost_path_, CameraInfoToRosYaml(TestCameraInfo()));
  }

  // Writes `spec` with calib_test_write_bag; the bag's path.
  std::string WriteBag(const std::string& spec,
                       const std::string& name = "test.bag") {
    const std::string spec_path = (folder_ / (name + ".spec")).string();
    const std::string bag_path = (folder_ / name).string();
    testing::WriteAll(spec_path, spec);
    const testing::RunResult run =
        testing::RunApp({CALIB_TEST_WRITE_BAG_BIN, spec_path, bag_path});
    EXPECT_EQ(run.status, 0) << run.err;
    return bag_path;
  }

  std::unique_ptr<Bag> Open(const std::string& path) {
    std::string error;
    std::unique_ptr<Bag> bag = OpenBag(path, &error);
    EXPECT_NE(bag, nullptr) << error;
    return bag;
  }

  // Every image of `topic`; fails the test on an error.
  std::vector<BagImage> ReadAll(Bag& bag, const std::string& topic) {
    std::vector<BagImage> images;
    std::string error;
    EXPECT_TRUE(bag.ReadImages(
        topic,
        nullptr,
        [&](BagImage&& image) {
          images.push_back(std::move(image));
          return true;
        },
        &error))
        << error;
    return images;
  }

  // The error of reading `topic`'s images ("" when they read).
  std::string ReadError(Bag& bag, const std::string& topic) {
    std::string error;
    const bool ok = bag.ReadImages(
        topic, nullptr, [](BagImage&&) { return true; }, &error);
    return ok ? "" : error;
  }

  std::string colour_path_, gray16_path_, jpeg_path_, ost_path_;
};

TEST_F(BagReaderTest, EveryEncodingDecodesToTheSourcePixels) {
  std::string spec;
  for (const char* encoding : {"bgr8",
                               "rgb8",
                               "bgra8",
                               "rgba8",
                               "mono8",
                               "8UC1",
                               "bayer_rggb8",
                               "bayer_bggr8",
                               "bayer_gbrg8",
                               "bayer_grbg8"}) {
    spec += std::string("image /") + encoding + " 100.5 cam " + encoding + " " +
            colour_path_ + "\n";
  }
  for (const char* encoding : {"mono16", "16UC1", "32FC1"}) {
    spec += std::string("image /") + encoding + " 100.5 cam " + encoding + " " +
            gray16_path_ + "\n";
  }
  const std::string path = WriteBag(spec);
  std::unique_ptr<Bag> bag = Open(path);
  ASSERT_NE(bag, nullptr);
  EXPECT_EQ(bag->path(), path);
  ASSERT_EQ(bag->topics().size(), 13u);
  for (std::size_t i = 1; i < bag->topics().size(); ++i) {
    EXPECT_LT(bag->topics()[i - 1].name, bag->topics()[i].name);
  }

  const cv::Mat colour = ColourImage();
  cv::Mat gray;
  cv::cvtColor(colour, gray, cv::COLOR_BGR2GRAY);
  const cv::Mat gray16 = Gray16Image();
  cv::Mat metres;
  gray16.convertTo(metres, CV_32F, 0.001);
  for (const BagTopic& topic : bag->topics()) {
    SCOPED_TRACE(topic.name);
    EXPECT_EQ(topic.type, "sensor_msgs/Image");
    EXPECT_EQ(topic.message_count, 1);
    const std::vector<BagImage> images = ReadAll(*bag, topic.name);
    ASSERT_EQ(images.size(), 1u);
    const BagImage& image = images[0];
    const std::string encoding = topic.name.substr(1);
    EXPECT_EQ(image.encoding, encoding);
    EXPECT_EQ(image.frame_id, "cam");
    EXPECT_EQ(image.index, 0u);
    EXPECT_DOUBLE_EQ(image.stamp_s, 100.5);
    ASSERT_EQ(image.image.size(), cv::Size(kWidth, kHeight));
    if (encoding == "mono8" || encoding == "8UC1") {
      ASSERT_EQ(image.image.type(), CV_8UC1);
      EXPECT_EQ(MaxAbsDiff(image.image, gray), 0);
    } else if (encoding == "mono16" || encoding == "16UC1") {
      ASSERT_EQ(image.image.type(), CV_16UC1);
      EXPECT_EQ(MaxAbsDiff(image.image, gray16), 0);
    } else if (encoding == "32FC1") {
      ASSERT_EQ(image.image.type(), CV_32FC1);
      EXPECT_EQ(MaxAbsDiff(image.image, metres), 0);
    } else if (encoding.rfind("bayer_", 0) == 0) {
      ASSERT_EQ(image.image.type(), CV_8UC3);
      // The channel each pixel of the mosaic saw is kept as it was (this
      // checks that the pattern is read the right way round); the two others
      // are interpolated: on the smooth part of the image (x < 38, away from
      // the rectangle and the border) bilinear demosaicing is within a few
      // levels of the source.
      const std::string pattern = encoding.substr(6, 4);
      for (int y = 2; y < kHeight - 2; ++y) {
        for (int x = 2; x < kWidth - 2; ++x) {
          const char c = pattern[(y % 2) * 2 + (x % 2)];
          const int channel = c == 'b' ? 0 : c == 'g' ? 1 : 2;
          ASSERT_EQ(image.image.at<cv::Vec3b>(y, x)[channel],
                    colour.at<cv::Vec3b>(y, x)[channel])
              << "at " << x << "," << y;
        }
      }
      const cv::Rect smooth(2, 2, 34, kHeight - 4);
      EXPECT_LE(MaxAbsDiff(image.image(smooth), colour(smooth)), 4);
    } else {
      ASSERT_EQ(image.image.type(), CV_8UC3);
      EXPECT_EQ(MaxAbsDiff(image.image, colour), 0);
    }
  }
}

TEST_F(BagReaderTest, CompressedImagesDecode) {
  const std::string path =
      WriteBag("compressed /png 1.25 cam png " + colour_path_ + "\n" +
               "compressed /png16 1.25 cam png " + gray16_path_ + "\n" +
               "compressed /jpeg 1.25 cam jpeg " + jpeg_path_ + "\n");
  std::unique_ptr<Bag> bag = Open(path);
  ASSERT_NE(bag, nullptr);
  const std::vector<BagImage> png = ReadAll(*bag, "/png");
  ASSERT_EQ(png.size(), 1u);
  EXPECT_EQ(png[0].encoding, "png");
  ASSERT_EQ(png[0].image.type(), CV_8UC3);
  EXPECT_EQ(MaxAbsDiff(png[0].image, ColourImage()), 0);
  const std::vector<BagImage> png16 = ReadAll(*bag, "/png16");
  ASSERT_EQ(png16.size(), 1u);
  ASSERT_EQ(png16[0].image.type(), CV_16UC1);
  EXPECT_EQ(MaxAbsDiff(png16[0].image, Gray16Image()), 0);
  const std::vector<BagImage> jpeg = ReadAll(*bag, "/jpeg");
  ASSERT_EQ(jpeg.size(), 1u);
  EXPECT_EQ(jpeg[0].encoding, "jpeg");
  ASSERT_EQ(jpeg[0].image.type(), CV_8UC3);
  EXPECT_EQ(MaxAbsDiff(jpeg[0].image, cv::imread(jpeg_path_)), 0);
  EXPECT_DOUBLE_EQ(jpeg[0].stamp_s, 1.25);
}

TEST_F(BagReaderTest, StampsSelectionAndEarlyStop) {
  // Recorded out of stamp order on purpose: bag order is record order. The
  // third has header.stamp 0, so its stamp is its record time.
  const std::string path =
      WriteBag("image /cam 10.0 cam mono8 " + colour_path_ + "\n" +
               "image /cam 10.1 cam mono8 " + colour_path_ + " receive=0.5\n" +
               "image /cam 0 cam mono8 " + colour_path_ + " receive=10.2\n" +
               "image /cam 10.3 cam mono8 " + colour_path_ + "\n");
  std::unique_ptr<Bag> bag = Open(path);
  ASSERT_NE(bag, nullptr);
  std::vector<double> stamps_s;
  std::string error;
  ASSERT_TRUE(bag->ImageStamps("/cam", &stamps_s, &error)) << error;
  // Record times 10.0, 10.6, 10.201 (write_bag records a zero stamp at 1 ms,
  // plus receive=), 10.3: the bag's order is 10.0, 10.201, 10.3, 10.6.
  ASSERT_EQ(stamps_s.size(), 4u);
  EXPECT_NEAR(stamps_s[0], 10.0, 1e-9);
  EXPECT_NEAR(stamps_s[1], 10.201, 1e-9);  // the record time (header 0)
  EXPECT_NEAR(stamps_s[2], 10.3, 1e-9);
  EXPECT_NEAR(stamps_s[3], 10.1, 1e-9);  // header.stamp, received at 10.6

  std::vector<std::size_t> visited;
  ASSERT_TRUE(bag->ReadImages(
      "/cam",
      [](std::size_t index) { return index % 2 == 1; },
      [&](BagImage&& image) {
        visited.push_back(image.index);
        EXPECT_NEAR(image.stamp_s, stamps_s[image.index], 1e-9);
        return true;
      },
      &error))
      << error;
  EXPECT_EQ(visited, (std::vector<std::size_t>{1, 3}));

  visited.clear();
  ASSERT_TRUE(bag->ReadImages(
      "/cam",
      nullptr,
      [&](BagImage&& image) {
        visited.push_back(image.index);
        return visited.size() < 2;
      },
      &error))
      << error;
  EXPECT_EQ(visited, (std::vector<std::size_t>{0, 1}));
}

TEST_F(BagReaderTest, CameraInfoAndTransforms) {
  const std::string path = WriteBag(
      "camera_info /cam/camera_info 5.0 cam " + ost_path_ + "\n" +
      "tf_static 0 base cam 0.1 0.2 0.3 0 0 0 2\n" +  // a quaternion of norm 2
      "tf 5.5 world base 1 2 3 0 0 0.6 0.8 receive=0.1\n" +
      "tf 0 world base 1 2 4 0 0 0 1 receive=6\n");
  std::unique_ptr<Bag> bag = Open(path);
  ASSERT_NE(bag, nullptr);
  std::vector<BagCameraInfo> infos;
  std::string error;
  ASSERT_TRUE(bag->ReadCameraInfos("/cam/camera_info", &infos, &error))
      << error;
  ASSERT_EQ(infos.size(), 1u);
  EXPECT_DOUBLE_EQ(infos[0].stamp_s, 5.0);
  EXPECT_EQ(infos[0].frame_id, "cam");
  const CameraInfo expected = TestCameraInfo();
  EXPECT_EQ(infos[0].info.image_width, kWidth);
  EXPECT_EQ(infos[0].info.image_height, kHeight);
  EXPECT_EQ(infos[0].info.distortion_model, "plumb_bob");
  EXPECT_EQ(infos[0].info.distortion_coefficients,
            expected.distortion_coefficients);
  EXPECT_EQ(infos[0].info.camera_matrix, expected.camera_matrix);
  EXPECT_EQ(infos[0].info.projection_matrix, expected.projection_matrix);

  std::vector<BagTransform> transforms;
  ASSERT_TRUE(bag->ReadTransforms(&transforms, &error)) << error;
  ASSERT_EQ(transforms.size(), 3u);
  // Bag order: the static one (recorded at 1 ms), then 5.6, then 6.
  EXPECT_TRUE(transforms[0].is_static);
  EXPECT_EQ(transforms[0].parent_frame, "base");
  EXPECT_EQ(transforms[0].child_frame, "cam");
  EXPECT_NEAR(transforms[0].stamp_s, 1e-3, 1e-9);  // header 0: record time
  EXPECT_NEAR(transforms[0].parent_from_child.rotation.w(), 1, 1e-12);
  EXPECT_TRUE(transforms[0].parent_from_child.translation.isApprox(
      Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_FALSE(transforms[1].is_static);
  EXPECT_EQ(transforms[1].parent_frame, "world");
  EXPECT_EQ(transforms[1].child_frame, "base");
  EXPECT_NEAR(transforms[1].stamp_s, 5.5, 1e-9);
  EXPECT_NEAR(transforms[1].parent_from_child.rotation.z(), 0.6, 1e-12);
  EXPECT_NEAR(transforms[1].parent_from_child.rotation.w(), 0.8, 1e-12);
  EXPECT_NEAR(transforms[2].stamp_s, 6.001, 1e-9);  // recorded at 1 ms + 6
  EXPECT_DOUBLE_EQ(transforms[2].parent_from_child.translation.z(), 4);

  // A bag without /tf has no transforms, and that is not an error.
  std::unique_ptr<Bag> no_tf =
      Open(WriteBag("string /chatter 1 hello\n", "no_tf.bag"));
  ASSERT_NE(no_tf, nullptr);
  ASSERT_TRUE(no_tf->ReadTransforms(&transforms, &error)) << error;
  EXPECT_TRUE(transforms.empty());
}

TEST_F(BagReaderTest, FilesThatAreNotBags) {
  std::string error;
  const std::string missing = (folder_ / "missing.bag").string();
  EXPECT_EQ(OpenBag(missing, &error), nullptr);
  EXPECT_EQ(error, missing + ": no such file");

  const std::string text = (folder_ / "text.bag").string();
  testing::WriteAll(text, "this is not a bag\n");
  EXPECT_EQ(OpenBag(text, &error), nullptr);
  EXPECT_EQ(error,
            text +
                ": not a bag file (it does not start with "
                "\"#ROSBAG V2.0\")");

  EXPECT_EQ(OpenBag(folder_.string(), &error), nullptr);
  EXPECT_THAT(error, HasSubstr("is a directory"));

  const std::string empty = (folder_ / "empty.bag").string();
  testing::WriteAll(empty, "");
  EXPECT_EQ(OpenBag(empty, &error), nullptr);
  EXPECT_THAT(error, HasSubstr(empty + ": not a bag file"));
}

TEST_F(BagReaderTest, TruncatedBagsAreErrorsNotCrashes) {
  std::string spec;
  for (int i = 0; i < 6; ++i) {
    spec += "image /cam " + std::to_string(20 + i) + " cam bgr8 " +
            colour_path_ + "\n";
  }
  const std::string path = WriteBag(spec);
  const std::string bytes = testing::ReadAll(path);
  ASSERT_GT(bytes.size(), 6u * kWidth * kHeight * 3);
  // Cut anywhere: in the file header, in the first message, in the middle, in
  // the index at the end.
  for (const double fraction : {0.001, 0.01, 0.1, 0.5, 0.9, 0.99, 0.999}) {
    SCOPED_TRACE(fraction);
    const std::string cut = (folder_ / "cut.bag").string();
    testing::WriteAll(
        cut,
        bytes.substr(0, static_cast<std::size_t>(bytes.size() * fraction)));
    std::string error;
    std::unique_ptr<Bag> bag = OpenBag(cut, &error);
    if (bag == nullptr) {
      EXPECT_THAT(error, HasSubstr(cut + ": "));
      EXPECT_THAT(error, HasSubstr("truncated"));
      continue;
    }
    // Opened (the index survived): reading must then fail, naming the topic.
    const std::string read_error = ReadError(*bag, "/cam");
    EXPECT_THAT(read_error, HasSubstr(cut + ": topic /cam"));
  }
}

TEST_F(BagReaderTest, MissingAndMistypedTopics) {
  const std::string path =
      WriteBag("image /cam 1 cam mono8 " + colour_path_ + "\n" +
               "image /cam 2 cam mono8 " + colour_path_ + "\n" +
               "string /chatter 1 hello\n" +
               "camera_info /cam/camera_info 1 cam " + ost_path_ + "\n");
  std::unique_ptr<Bag> bag = Open(path);
  ASSERT_NE(bag, nullptr);
  std::string error = ReadError(*bag, "/camera");
  EXPECT_EQ(error,
            path +
                ": no topic /camera; the bag's topics: /cam "
                "(sensor_msgs/Image, 2 messages), /cam/camera_info "
                "(sensor_msgs/CameraInfo, 1 message), /chatter "
                "(std_msgs/String, 1 message)");
  std::vector<double> stamps_s;
  EXPECT_FALSE(bag->ImageStamps("/camera", &stamps_s, &error));
  EXPECT_THAT(error, HasSubstr("no topic /camera; the bag's topics: /cam "));

  EXPECT_THAT(ReadError(*bag, "/chatter"),
              HasSubstr(path + ": topic /chatter is std_msgs/String, not an "
                               "image topic"));
  EXPECT_FALSE(bag->ImageStamps("/cam/camera_info", &stamps_s, &error));
  EXPECT_THAT(error,
              HasSubstr("topic /cam/camera_info is "
                        "sensor_msgs/CameraInfo, not an image topic"));
  std::vector<BagCameraInfo> infos;
  EXPECT_FALSE(bag->ReadCameraInfos("/cam", &infos, &error));
  EXPECT_THAT(error,
              HasSubstr(path + ": topic /cam is sensor_msgs/Image, not "
                               "a camera_info topic"));
  EXPECT_FALSE(bag->ReadCameraInfos("/info", &infos, &error));
  EXPECT_THAT(error, HasSubstr(path + ": no topic /info; the bag's topics: "));
}

TEST_F(BagReaderTest, BadMessagesNameBagTopicAndStamp) {
  const std::string text = (folder_ / "not_an_image.jpg").string();
  testing::WriteAll(text, "not a jpeg");
  const std::string path =
      WriteBag("image /yuv 1 cam mono8 " + colour_path_ + "\n" +
               "image /yuv 2.25 cam mono8 " + colour_path_ + " label=yuv422\n" +
               "image /short 3.5 cam bgr8 " + colour_path_ + " drop_bytes=1\n" +
               "image /empty 4.5 cam bgr8 " + colour_path_ +
               " drop_bytes=" + std::to_string(kWidth * kHeight * 3) + "\n" +
               "compressed /corrupt 5.5 cam jpeg " + text + "\n" +
               "camera_info /info 6.5 cam " + ost_path_ + " model=fisheye\n" +
               "tf 7.5 world base 1 2 3 0 0 0 0\n");
  std::unique_ptr<Bag> bag = Open(path);
  ASSERT_NE(bag, nullptr);
  EXPECT_THAT(ReadError(*bag, "/yuv"),
              HasSubstr(path + ": topic /yuv, message 1 (stamp 2.250000): "
                               "unknown encoding 'yuv422' (calib reads mono8"));
  // The first message is read before the bad one, and the selection skips
  // the bad one without decoding it.
  std::string error;
  int visited = 0;
  EXPECT_TRUE(bag->ReadImages(
      "/yuv",
      [](std::size_t index) { return index == 0; },
      [&](BagImage&&) { return ++visited > 0; },
      &error))
      << error;
  EXPECT_EQ(visited, 1);
  EXPECT_THAT(ReadError(*bag, "/short"),
              HasSubstr(path +
                        ": topic /short, message 0 (stamp 3.500000): "
                        "the data does not match the image's size: " +
                        std::to_string(kWidth * kHeight * 3 - 1) +
                        " bytes for 64x48 bgr8"));
  EXPECT_THAT(ReadError(*bag, "/empty"),
              HasSubstr(path + ": topic /empty, message 0 (stamp 4.500000): "
                               "the data does not match"));
  EXPECT_THAT(ReadError(*bag, "/corrupt"),
              HasSubstr(path + ": topic /corrupt, message 0 (stamp "
                               "5.500000): cannot decode its 10 bytes of "
                               "format 'jpeg'"));
  std::vector<BagCameraInfo> infos;
  EXPECT_FALSE(bag->ReadCameraInfos("/info", &infos, &error));
  EXPECT_THAT(error,
              HasSubstr(path + ": topic /info, message 0 (stamp "
                               "6.500000): not a usable camera_info: "));
  EXPECT_THAT(error, HasSubstr("fisheye"));
  std::vector<BagTransform> transforms;
  EXPECT_FALSE(bag->ReadTransforms(&transforms, &error));
  EXPECT_THAT(error,
              HasSubstr(path + ": topic /tf, message 0 (stamp "
                               "7.500000): world from base: not a "
                               "rigid transform"));
}

TEST(BagReader, BuiltWithRos) { EXPECT_TRUE(BagSupportBuiltIn()); }

}  // namespace
}  // namespace calib
