# ROS 1 adapters (docs/ros.md); this folder is built only where calib is built with ROS
# (CALIB_HAVE_ROS, cmake/CalibRos.cmake).

# calib::bag: core/io/bag.h over librosbag and cv_bridge. The apps link it and include only
# core/io/bag.h; without ROS core/CMakeLists.txt makes calib::bag of the stub instead. The
# ROS headers and libraries are private to it (calib_ros_deps is exported as
# calib::ros_deps only so that a static calib_bag can name what it links).
calib_add_library(NAME bag SRCS bag_reader.cc
  LINK_LIBS calib::core_io calib::core_geometry opencv_core opencv_imgproc opencv_imgcodecs)
target_link_libraries(calib_bag PRIVATE calib_ros_deps)
