// The KannalaBrandt4Model cost functions (corner_costs.h says why one file per
// model).
#include "problems/intrinsics/corner_costs.h"
#include "problems/intrinsics/cost_functions.h"

namespace calib::intrinsics::internal {

template <>
ceres::CostFunction* CreateCornerCostFor<KannalaBrandt4Model>(
    const Eigen::Vector2d& p_on_board,
    const Eigen::Vector2d& observed,
    double weight) {
  return CornerReprojectionResidual<KannalaBrandt4Model>::Create(
      p_on_board, observed, weight);
}

template <>
ceres::CostFunction* CreateRayProjectionFor<KannalaBrandt4Model>(
    const Eigen::Vector3d& ray) {
  return RayProjection<KannalaBrandt4Model>::Create(ray);
}

}  // namespace calib::intrinsics::internal
