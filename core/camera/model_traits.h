#pragma once

// What every camera model struct of core/camera declares besides Project and
// Unproject, so that code outside core/camera never switches on the model
// (camera_model_list.h says how to add a model). The traits, by name:
//
//   kNumParams        number of parameters; [fx, fy, cx, cy] (px) come first
//   kName             calib's name, the value of --model ("radtan5")
//   kRosName          ROS sensor_msgs/CameraInfo distortion_model, or nullptr
//                     when ROS has none (then files carry kName)
//   kParamNames       parameter names in parameter order (reports, --fix)
//   kOpenCvLengths    distortion-vector lengths the OpenCV reader accepts
//                     (coefficients beyond the model's must be zero); empty =
//                     any length, every coefficient zero (pinhole)
//   kOpenCvMinLength  the written distortion vector is padded with zeros to
//                     this length (pinhole writes plumb_bob's five zeros)
//   kPerspective      true: p -> (X / Z, Y / Z) -> Distort(params, xy, xy_d)
//                     -> K; such a model has Distort and Unproject returns
//                     rays with z = 1. false: Unproject returns unit rays
//   kSeed             the closed form a calibration starts from
//                     (CameraSeed), converted by ParamsFromSeed
//   kTypicalParams640x480   a plausible lens on a 640x480 sensor (calib_synth
//                     defaults, tests)
//   DistortedRadius(params, r)   the radial part of the lens alone: the
//                     distorted normalized radius at undistorted radius r,
//                     r = tan(field angle) when kPerspective, the field angle
//                     (rad) otherwise; NaN where the model is undefined. Used
//                     to check that the lens is monotonic over the image.
//   kMaxRadius        the r up to which DistortedRadius is walked
//   ParamsFromSeed(seed, image_size, params)   the model's parameters from
//                     the seed's (CameraSeed says their layout); false when no
//                     such parameters exist.

namespace calib {

// The closed-form seeds of a calibration (core/solvers/zhang.h), and the layout
// of the parameter vector ParamsFromSeed receives from each:
//   kZhang:          [fx, fy, cx, cy, k1, k2] (SeedIntrinsics: Zhang's K and
//                    radial k1, k2);
//   kKannalaBrandt:  [fx, fy, cx, cy, k1, k2, k3, k4] (SeedKannalaBrandt: a
//                    KannalaBrandt4Model fit).
enum class CameraSeed { kZhang, kKannalaBrandt };

// The number of parameters ParamsFromSeed receives for `seed`.
constexpr int NumSeedParams(CameraSeed seed) {
  return seed == CameraSeed::kZhang ? 6 : 8;
}

}  // namespace calib
