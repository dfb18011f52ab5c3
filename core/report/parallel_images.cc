#include "core/report/parallel_images.h"

#include "core/report/report.h"

#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>

namespace calib {

int ResolveNumThreads(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void ParallelFor(int count,
                 int num_threads,
                 const std::function<void(int)>& work) {
  if (count <= 0) return;
  const int workers = std::min(count, ResolveNumThreads(num_threads));
  std::atomic<int> next{0};
  const auto loop = [&]() {
    for (int i = next++; i < count; i = next++) work(i);
  };
  std::vector<std::thread> threads;
  threads.reserve(workers - 1);
  for (int t = 1; t < workers; ++t) threads.emplace_back(loop);
  loop();
  for (std::thread& thread : threads) thread.join();
}

std::string EncodePngAtLevel(const cv::Mat& image, int compression_level) {
  if (image.empty()) return std::string();
  std::vector<int> params;
  if (compression_level >= 0) {
    params = {cv::IMWRITE_PNG_COMPRESSION, std::min(compression_level, 9)};
  }
  try {
    std::vector<uchar> bytes;
    if (!cv::imencode(".png", image, bytes, params)) return std::string();
    return std::string(bytes.begin(), bytes.end());
  } catch (const std::exception& e) {
    LOG(WARNING) << "EncodePngAtLevel failed: " << e.what();
    return std::string();
  }
}

std::vector<std::string> RenderPictures(const std::vector<PictureJob>& jobs,
                                        int num_threads,
                                        int compression_level) {
  std::vector<std::string> pngs(jobs.size());
  ParallelFor(static_cast<int>(jobs.size()), num_threads, [&](int i) {
    // Drawing never throws (plots.h); a caller's own draw might: the picture
    // is then left out, as a failed encoding is.
    try {
      pngs[i] = EncodePngAtLevel(jobs[i].draw(), compression_level);
    } catch (const std::exception& e) {
      LOG(WARNING) << jobs[i].path << ": drawing failed: " << e.what();
    }
  });
  return pngs;
}

void AddRenderedPictures(const std::vector<PictureJob>& jobs,
                         int num_threads,
                         Report* report) {
  const std::vector<std::string> pngs = RenderPictures(jobs, num_threads);
  for (size_t i = 0; i < jobs.size(); ++i) {
    report->images.push_back({jobs[i].path, jobs[i].caption, pngs[i]});
  }
}

}  // namespace calib
