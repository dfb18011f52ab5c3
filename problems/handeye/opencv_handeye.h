#pragma once
// OpenCV's hand-eye closed forms on the same data, for --compare_opencv and the
// benchmark.
#include "problems/handeye/handeye_types.h"

#include <vector>

namespace calib::handeye {

// The five cv::calibrateHandEye methods (TSAI, PARK, HORAUD, ANDREFF,
// DANIILIDIS; names "opencv_tsai", ...) on base_from_gripper /
// camera_from_target, mapped to our X (for eye_to_hand OpenCV is given the
// inverted robot poses and returns base_from_camera, our Y); the other unknown
// by SolveYGivenX; errors filled as for our closed forms. A method that throws
// gives ok == false with OpenCV's message.
std::vector<Estimate> OpenCvHandEye(
    HandEyeSetup setup,
    const std::vector<Rigid3>& base_from_gripper,
    const std::vector<Rigid3>& camera_from_target);

}  // namespace calib::handeye
