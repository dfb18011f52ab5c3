// robot_from_camera of calibration.txt (argv[1]) through the installed library,
// printed as calib_handeye prints it.
#include "core/io/point_pairs_io.h"
#include "core/report/report_writers.h"
#include "problems/registration/registration.h"

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  calib::PointPairs pairs;
  calib::ParseError error;
  if (!calib::ReadPointPairs(
          argv[1], calib::PairColumns::kSourceFirst, &pairs, &error)) {
    std::fprintf(stderr, "%s\n", error.ToString().c_str());
    return 1;
  }
  const calib::registration::Result result =
      calib::registration::Register(pairs, calib::registration::Options());
  if (!result.ok) return 1;
  std::printf(
      "%s\n",
      calib::FormatMatrixNumpy(result.refined.target_from_source.ToMatrix4())
          .c_str());
  return 0;
}
