#pragma once

// Rendering and PNG-encoding a report's pictures over several threads, with
// output that does not depend on the thread count.

#include <opencv2/core.hpp>

#include <functional>
#include <string>
#include <vector>

namespace calib {

struct Report;  // core/report/report.h

// The number of worker threads for `requested`: requested itself when
// positive, else std::thread::hardware_concurrency() (at least 1).
int ResolveNumThreads(int requested);

// Calls work(i) once for every i in [0, count), over min(count,
// ResolveNumThreads(num_threads)) threads (the calling thread is one of them;
// each takes the next index from a shared counter). Returns when every call
// has returned. `work` must be safe to call concurrently for different i and
// must not throw. count <= 0 calls nothing.
void ParallelFor(int count,
                 int num_threads,
                 const std::function<void(int)>& work);

// One picture of a report: `draw` renders it (an 8-bit image, as the Plot*
// functions of core/report/plots.h return; it may be called on any thread and
// concurrently with the other jobs' draw, so it must only read shared data).
struct PictureJob {
  std::string path;     // file name relative to the report, "residuals.png"
  std::string caption;  // one line for the report
  std::function<cv::Mat()> draw;
};

// Encodes `image` as PNG with zlib level `compression_level`, or, when it is
// negative, with OpenCV's fastest setting (what EncodePng in
// core/report/plots.h does: the Sub filter, level 1, Z_RLE; on the report
// pictures about 2.5x faster than any explicit level, for files 1.4x larger
// than level 1; docs/benchmarks.md has the table). Empty when the image is
// empty or cannot be encoded (a warning is logged).
std::string EncodePngAtLevel(const cv::Mat& image, int compression_level);

// Renders and encodes every job, over ResolveNumThreads(num_threads) threads:
// result[i] is the PNG bytes of jobs[i].draw() (EncodePngAtLevel with
// `compression_level`), empty when it drew an empty image or could not be
// encoded. The bytes are the same whatever the thread count: each picture is
// drawn and encoded by one thread from the same inputs, and the results keep
// the order of `jobs`. Peak memory is the finished PNGs plus one raw image per
// thread.
std::vector<std::string> RenderPictures(const std::vector<PictureJob>& jobs,
                                        int num_threads,
                                        int compression_level = -1);

// RenderPictures(jobs, num_threads) appended to report->images in the order of
// `jobs`: every job's path, caption and PNG bytes (empty bytes when its picture
// could not be drawn or encoded).
void AddRenderedPictures(const std::vector<PictureJob>& jobs,
                         int num_threads,
                         Report* report);

}  // namespace calib
