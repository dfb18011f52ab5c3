#pragma once

// The camera-model registry: the one list of the camera models calib knows.
// Everything that depends on the model at run time is generated from it: the
// enum CameraModelType (camera_model.h), VisitCameraModel (the only switch
// from the enum to the model struct), the names, parameter names, file
// conversions and Project / Unproject of camera_model.cc, and one translation
// unit of corner cost functions per model (problems/intrinsics/CMakeLists.txt
// reads this file).
//
// How to add a model (docs/camera_models.md, "Adding a model"):
//   1. Write core/camera/<model>.h: a stateless struct with kNumParams, the
//      ParamOffset enum ([fx, fy, cx, cy] first), the traits of model_traits.h
//      (kName, kRosName or nullptr, kParamNames, kOpenCvLengths,
//      kOpenCvMinLength, kPerspective, kSeed, kTypicalParams640x480,
//      kMaxRadius, DistortedRadius, ParamsFromSeed) and
//        template <typename T>
//        static bool Project(const T* params, const T* p_in_camera, T* pixel);
//        static bool Unproject(const double* params, const double* pixel,
//                              double* ray);
//      Project must instantiate with ceres::Jet and float. A perspective model
//      (pinhole + a distortion of the normalized plane) derives from
//      PerspectiveModel<Self> (perspective.h) and writes only Distort().
//   2. Include it below and add one X(kEnumName, ModelStruct) line to
//      CALIB_CAMERA_MODELS, at the end (the enum order is the --help order).
//   3. Test it in tests/core/camera (round trip, Jet, special cases) and
//      tests/problems/intrinsics (recovery from synthetic corners).
// Nothing else changes: calib_camera --model, calib_synth --model, the
// report, camera.yaml and ost.yaml (refused when kRosName is nullptr) follow.
// Keep each X(...) line on one line: CMake matches "^  X(k..., ...Model)".

#include "core/camera/double_sphere.h"
#include "core/camera/kannala_brandt4.h"
#include "core/camera/pinhole.h"
#include "core/camera/radtan5.h"
#include "core/camera/rational8.h"

// clang-format off
#define CALIB_CAMERA_MODELS(X)            \
  X(kPinhole, PinholeModel)               \
  X(kRadtan5, Radtan5Model)               \
  X(kRational8, Rational8Model)           \
  X(kKannalaBrandt4, KannalaBrandt4Model) \
  X(kDoubleSphere, DoubleSphereModel)
// clang-format on
