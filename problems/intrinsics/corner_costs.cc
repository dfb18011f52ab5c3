#include "problems/intrinsics/corner_costs.h"

namespace calib::intrinsics {

ceres::CostFunction* CreateCornerCost(CameraModelType type,
                                      const Eigen::Vector2d& p_on_board,
                                      const Eigen::Vector2d& observed,
                                      double weight) {
  return VisitCameraModel(type, [&](auto model) {
    return internal::CreateCornerCostFor<decltype(model)>(
        p_on_board, observed, weight);
  });
}

ceres::CostFunction* CreateRayProjection(CameraModelType type,
                                         const Eigen::Vector3d& ray) {
  return VisitCameraModel(type, [&](auto model) {
    return internal::CreateRayProjectionFor<decltype(model)>(ray);
  });
}

}  // namespace calib::intrinsics
