<?xml version="1.0"?>
<package format="3">
  <name>hand_eye_calibration</name>
  <version>0.1.0</version>
  <description>
    The lab's hand-eye assignment as a downstream user of calib: robot_from_camera of a fixed
    camera from the point pairs of calibration.txt, printed as a 4x4 matrix.
  </description>
  <maintainer email="calib@example.org">calib developers</maintainer>
  <license>TBD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>calib</depend>
</package>
