#pragma once

// The cost functions of cost_functions.h for a camera model chosen at run
// time. Each model's AutoDiffCostFunction is compiled in its own translation
// unit (corner_costs_<model>.cc): all four in one file took 2 minutes to
// compile in Release and 4 under AddressSanitizer, the longest step of CI.

#include "core/camera/camera_model.h"

#include <Eigen/Core>

namespace ceres {
class CostFunction;
}

namespace calib::intrinsics {

// A new CornerReprojectionResidual<Model> cost function for `type` (the
// caller, or the ceres::Problem it is given to, owns it).
ceres::CostFunction* CreateCornerCost(CameraModelType type,
                                      const Eigen::Vector2d& p_on_board,
                                      const Eigen::Vector2d& observed,
                                      double weight);

// A new RayProjection<Model> cost function for `type`.
ceres::CostFunction* CreateRayProjection(CameraModelType type,
                                         const Eigen::Vector3d& ray);

namespace internal {

// One definition per model, in corner_costs_<model>.cc.
template <typename Model>
ceres::CostFunction* CreateCornerCostFor(const Eigen::Vector2d& p_on_board,
                                         const Eigen::Vector2d& observed,
                                         double weight);
template <typename Model>
ceres::CostFunction* CreateRayProjectionFor(const Eigen::Vector3d& ray);

#define CALIB_DECLARE_CORNER_COSTS(Model)             \
  template <>                                         \
  ceres::CostFunction* CreateCornerCostFor<Model>(    \
      const Eigen::Vector2d& p_on_board,              \
      const Eigen::Vector2d& observed,                \
      double weight);                                 \
  template <>                                         \
  ceres::CostFunction* CreateRayProjectionFor<Model>( \
      const Eigen::Vector3d& ray)

CALIB_DECLARE_CORNER_COSTS(PinholeModel);
CALIB_DECLARE_CORNER_COSTS(Radtan5Model);
CALIB_DECLARE_CORNER_COSTS(Rational8Model);
CALIB_DECLARE_CORNER_COSTS(KannalaBrandt4Model);
#undef CALIB_DECLARE_CORNER_COSTS

}  // namespace internal
}  // namespace calib::intrinsics
