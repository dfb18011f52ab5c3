#include "problems/registration/icp_checks.h"

#include "core/report/number_format.h"
#include "core/solvers/umeyama.h"
#include "problems/registration/registration_types.h"

#include <glog/logging.h>

#include <string>

namespace calib::registration {
namespace {

// "1 source point (of 2000)", "12 source points (of 2000)".
std::string Points(int used, int total, const char* which) {
  return std::to_string(used) + " " + which +
         (used == 1 ? " point" : " points") + " (of " + std::to_string(total) +
         ")";
}

}  // namespace

bool CheckDownSampledCounts(int num_source_used,
                            int num_target_used,
                            int num_source,
                            int num_target,
                            double voxel_m,
                            double target_diagonal_m,
                            int min_points,
                            std::string* message) {
  CHECK(message != nullptr);
  if (!(voxel_m > 0.0)) return true;
  if (num_source_used >= min_points && num_target_used >= min_points)
    return true;
  *message = "the voxel size " + FormatSignificant(voxel_m, 6) + " m leaves " +
             Points(num_source_used, num_source, "source") + " and " +
             Points(num_target_used, num_target, "target") +
             ", fewer than the " + std::to_string(min_points) +
             " ICP needs: give a smaller voxel size (the target spans " +
             FormatSignificant(target_diagonal_m, 3) + " m)";
  return false;
}

bool CheckSourceShape(const std::vector<Eigen::Vector3d>& source,
                      const std::string& name,
                      IcpMetric metric,
                      std::vector<std::string>* warnings,
                      std::string* message) {
  CHECK(warnings != nullptr);
  CHECK(message != nullptr);
  const Eigen::Vector3d spreads = PrincipalSpreads(source);
  if (!(spreads[0] > 0.0)) return true;  // CheckPointSet's coincident case
  const double line_ratio = spreads[1] / spreads[0];
  const double plane_ratio = spreads[2] / spreads[0];
  if (line_ratio < kCollinearSourceRatio) {
    *message = name + " is collinear (" + DescribeSpreads(spreads) +
               "): a rotation about its line is not determined; register a "
               "cloud with extent in two directions";
    return false;
  }
  if (line_ratio < kNearlyCollinearRatio) {
    warnings->push_back(name + " is nearly collinear (" +
                        DescribeSpreads(spreads) +
                        "): the rotation about its line is weakly determined; "
                        "check the result");
  } else if (metric == IcpMetric::kPointToPoint &&
             plane_ratio < kNearlyCollinearRatio) {
    warnings->push_back(
        name + " is planar (" + DescribeSpreads(spreads) +
        "): point-to-point matches can slide within its plane; check the "
        "result, or use --metric=point_to_plane");
  }
  return true;
}

bool CheckCloudsAsUsed(const PointCloud& source,
                       const PointCloud& target,
                       const std::vector<Eigen::Vector3d>& source_used,
                       const IcpOptions& options,
                       IcpResult* result) {
  return CheckDownSampledCounts(result->num_source_used,
                                result->num_target_used,
                                source.size(),
                                target.size(),
                                result->voxel_size_m,
                                BoundingBoxDiagonal(target.points),
                                kIcpMinCorrespondences,
                                &result->message) &&
         CheckSourceShape(source_used,
                          "the source cloud" +
                              (source.path.empty() ? "" : " " + source.path),
                          options.metric,
                          &result->warnings,
                          &result->message);
}

bool CheckPointSets(const PointCloud& source,
                    const PointCloud& target,
                    std::string* message) {
  CHECK(message != nullptr);
  for (const bool is_source : {false, true}) {
    const PointCloud& cloud = is_source ? source : target;
    if (CheckPointSet(cloud.points, is_source ? "source" : "target", message))
      continue;
    std::string where = cloud.path;
    if (message->find("collinear") != std::string::npos) {
      where += (where.empty() ? "" : ": ") +
               DescribeSpreads(PrincipalSpreads(cloud.points));
    }
    if (!where.empty()) *message += " (" + where + ")";
    return false;
  }
  return true;
}

void BlameCoarseVoxel(double cutoff_m, IcpResult* result) {
  CHECK(result != nullptr);
  if (!(result->voxel_size_m > cutoff_m)) return;
  std::string message = result->message;
  const size_t hint = message.find("; give --init");
  if (hint != std::string::npos) message.resize(hint);
  result->message =
      message + ": the voxel size " +
      FormatSignificant(result->voxel_size_m, 6) + " m is larger than the " +
      FormatSignificant(cutoff_m, 3) + " m matching distance and leaves " +
      Points(result->num_source_used, result->num_source_points, "source") +
      " and " +
      Points(result->num_target_used, result->num_target_points, "target") +
      ": give a smaller voxel size";
}

}  // namespace calib::registration
