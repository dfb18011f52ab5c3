#pragma once

// The cost functions of cost_functions.h for a camera model chosen at run
// time. Each model's AutoDiffCostFunction is compiled in its own translation
// unit: all four in one file took 2 minutes to compile in Release and 4 under
// AddressSanitizer, the longest step of CI. CMake generates one
// corner_costs_<Model>.cc per line of CALIB_CAMERA_MODELS
// (core/camera/camera_model_list.h) from corner_costs_model.cc.in, so adding
// a model needs no file here.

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

// One definition per model, in the generated corner_costs_<Model>.cc.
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

#define CALIB_DECLARE_CORNER_COSTS_OF(kEnum, Model) \
  CALIB_DECLARE_CORNER_COSTS(Model);
CALIB_CAMERA_MODELS(CALIB_DECLARE_CORNER_COSTS_OF)
#undef CALIB_DECLARE_CORNER_COSTS_OF
#undef CALIB_DECLARE_CORNER_COSTS

}  // namespace internal
}  // namespace calib::intrinsics
