#include "core/report/parallel_images.h"

#include "core/report/plots.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace calib {
namespace {

// A deterministic noisy picture, different for every `seed` (cv::randu with
// a seeded generator, so every job draws its own pixels whatever the thread).
cv::Mat NoisePicture(int seed) {
  cv::Mat image(60 + seed, 90, CV_8UC3);
  cv::RNG rng(1000 + seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

TEST(ResolveNumThreads, ZeroMeansEveryCore) {
  EXPECT_EQ(ResolveNumThreads(3), 3);
  EXPECT_EQ(ResolveNumThreads(1), 1);
  EXPECT_GE(ResolveNumThreads(0), 1);
  EXPECT_EQ(ResolveNumThreads(-2), ResolveNumThreads(0));
}

TEST(ParallelFor, CallsEveryIndexOnce) {
  for (int threads : {1, 2, 7, 0}) {
    for (int count : {0, 1, 5, 100}) {
      std::vector<std::atomic<int>> calls(count);
      ParallelFor(count, threads, [&](int i) { ++calls[i]; });
      for (int i = 0; i < count; ++i) {
        EXPECT_EQ(calls[i].load(), 1)
            << "index " << i << ", count " << count << ", threads " << threads;
      }
    }
  }
}

TEST(ParallelFor, UsesMoreThanOneThreadWhenAsked) {
  // Each call waits until two calls are under way at once, so this returns
  // only when at least two threads work (a hang here means one thread).
  std::atomic<int> running{0};
  std::atomic<int> most{0};
  ParallelFor(2, 2, [&](int) {
    const int now = ++running;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
    while (most.load() < 2) std::this_thread::yield();
    --running;
  });
  EXPECT_EQ(most.load(), 2);
}

TEST(EncodePngAtLevel, DefaultIsEncodePngAndLevelsDecodeToTheSamePixels) {
  const cv::Mat image = NoisePicture(3);
  EXPECT_EQ(EncodePngAtLevel(image, -1), EncodePng(image));
  for (int level : {0, 1, 6, 9}) {
    const std::string png = EncodePngAtLevel(image, level);
    ASSERT_GT(png.size(), 8u) << "level " << level;
    const std::vector<uchar> bytes(png.begin(), png.end());
    const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(decoded.size(), image.size()) << "level " << level;
    EXPECT_EQ(cv::norm(decoded, image, cv::NORM_INF), 0.0) << "level " << level;
  }
  // Level 0 stores the pixels: at least width * height * 3 bytes.
  EXPECT_GE(EncodePngAtLevel(image, 0).size(), image.total() * 3);
  EXPECT_TRUE(EncodePngAtLevel(cv::Mat(), 6).empty());
}

TEST(RenderPictures, SameBytesInJobOrderWhateverTheThreadCount) {
  std::vector<PictureJob> jobs;
  for (int i = 0; i < 9; ++i) {
    jobs.push_back({"p" + std::to_string(i) + ".png", "", [i]() {
                      return NoisePicture(i);
                    }});
  }
  // An empty drawing and a throwing one give no bytes and leave the others.
  jobs.push_back({"empty.png", "", []() { return cv::Mat(); }});
  jobs.push_back({"throws.png", "", []() -> cv::Mat {
                    throw std::runtime_error("no picture");
                  }});
  const std::vector<std::string> one = RenderPictures(jobs, 1);
  ASSERT_EQ(one.size(), jobs.size());
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(one[i], EncodePng(NoisePicture(i))) << jobs[i].path;
  }
  EXPECT_TRUE(one[9].empty());
  EXPECT_TRUE(one[10].empty());
  for (int threads : {2, 3, 16, 0}) {
    EXPECT_EQ(RenderPictures(jobs, threads), one) << threads << " threads";
  }
  const std::vector<std::string> level9 = RenderPictures(jobs, 2, 9);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(level9[i], EncodePngAtLevel(NoisePicture(i), 9)) << i;
  }
  EXPECT_TRUE(RenderPictures({}, 4).empty());
}

}  // namespace
}  // namespace calib
