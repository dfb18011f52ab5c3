// robot_from_camera of a fixed camera from calibration.txt (camera point, then
// the same point in the robot frame, per line), printed as the lab expects:
//   rosrun hand_eye_calibration hand_eye_calibration_node
//       _calibration_file:=/path/to/calibration.txt
#include "core/io/point_pairs_io.h"
#include "core/report/report_writers.h"
#include "problems/registration/registration.h"

#include <ros/ros.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  ros::init(argc, argv, "hand_eye_calibration");
  ros::NodeHandle private_node("~");
  std::string path;
  if (!private_node.getParam("calibration_file", path)) {
    ROS_ERROR("set ~calibration_file to the path of calibration.txt");
    return 2;
  }
  calib::PointPairs pairs;
  calib::ParseError error;
  if (!calib::ReadPointPairs(
          path, calib::PairColumns::kSourceFirst, &pairs, &error)) {
    ROS_ERROR("%s", error.ToString().c_str());
    return 1;
  }
  const calib::registration::Result result =
      calib::registration::Register(pairs, calib::registration::Options());
  if (!result.ok) {
    ROS_ERROR("%s: cannot calibrate: %s", path.c_str(), result.message.c_str());
    return 1;
  }
  // The 4x4 as calib_handeye prints it (numpy layout), then the convention.
  std::printf(
      "%s\np_in_robot = robot_from_camera * p_in_camera\n",
      calib::FormatMatrixNumpy(result.refined.target_from_source.ToMatrix4())
          .c_str());
  return 0;
}
