<?xml version="1.0"?>
<package format="3">
  <name>calib</name>
  <version>0.1.0</version>
  <description>
    Camera intrinsics, thermal-to-RGB and hand-eye calibration: a closed-form seed, a robust
    Ceres refinement and honest uncertainty, with reports. C++17 library and command-line apps;
    builds with or without ROS (docs/ros.md).
  </description>
  <maintainer email="calib@example.org">calib developers</maintainer>
  <!-- The repository has no license file yet; this says so rather than guess one. -->
  <license>TBD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>sensor_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>tf2_ros</depend>

  <!-- The other dependencies (Ceres, Eigen, OpenCV, yaml-cpp, ...) are Debian packages that
       scripts/install-deps installs; catkin does not resolve them. -->

  <export>
    <build_type>catkin</build_type>
  </export>
</package>
