# calib as a catkin package, with the downstream examples/hand_eye_calibration (docs/ros.md).
# Where ROS or catkin_make is missing the test is still registered, and says why it skips
# (ctest shows it as skipped, not passed). Not under the sanitizers: it builds calib again
# in its own workspace, and the sanitizer pass runs the same code through the apps' tests.
if(NOT CALIB_SANITIZE)
  find_program(CALIB_CATKIN_MAKE catkin_make)
  if(CALIB_HAVE_ROS AND CALIB_CATKIN_MAKE)
    add_test(NAME ros/catkin_workspace
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/catkin_test.sh ${PROJECT_SOURCE_DIR}
                     $<TARGET_FILE:calib_handeye>)
  else()
    add_test(NAME ros/catkin_workspace
             COMMAND sh -c "echo 'skipped: ROS 1 or catkin_make not found (scripts/install-deps installs them)'; exit 77")
    set_tests_properties(ros/catkin_workspace PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()

# write_bag: bags from a text spec for the apps' --bag tests (write_bag.cc says the spec).
# tf2_msgs and std_msgs are header-only messages in /usr/include; their CMake configs are not
# looked up (cmake/CalibRos.cmake says why).
if(CALIB_HAVE_ROS)
  add_executable(calib_test_write_bag write_bag.cc)
  target_link_libraries(calib_test_write_bag PRIVATE calib::core_io calib_ros_deps opencv_imgproc
                                                     opencv_imgcodecs)
endif()

# calib::bag: the ROS reader over bags written by write_bag where calib is built with ROS;
# the stub's message where it is not. Seconds either way, so also under the sanitizers.
if(CALIB_HAVE_ROS)
  calib_add_test(NAME bag_reader SRCS bag_reader_test.cc
                 LINK_LIBS calib::bag calib::core_io ${OpenCV_LIBS}
                 DEFINITIONS CALIB_TEST_WRITE_BAG_BIN="$<TARGET_FILE:calib_test_write_bag>"
                 DEPENDS calib_test_write_bag)
else()
  calib_add_test(NAME bag_unavailable SRCS bag_unavailable_test.cc LINK_LIBS calib::bag)
endif()
