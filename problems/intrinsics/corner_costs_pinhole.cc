// The PinholeModel cost functions (corner_costs.h says why one file per model).
#include "problems/intrinsics/corner_costs.h"
#include "problems/intrinsics/cost_functions.h"

namespace calib::intrinsics::internal {

template <>
ceres::CostFunction* CreateCornerCostFor<PinholeModel>(
    const Eigen::Vector2d& p_on_board,
    const Eigen::Vector2d& observed,
    double weight) {
  return CornerReprojectionResidual<PinholeModel>::Create(
      p_on_board, observed, weight);
}

template <>
ceres::CostFunction* CreateRayProjectionFor<PinholeModel>(
    const Eigen::Vector3d& ray) {
  return RayProjection<PinholeModel>::Create(ray);
}

}  // namespace calib::intrinsics::internal
