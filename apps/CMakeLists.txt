# Shared app plumbing: flag validation with exit status 2, error printing.
calib_add_library(NAME app SRCS app_util.cc LINK_LIBS calib::core gflags)
# --max_rows and --max_report_rows, for the apps that write a report (not calib_synth).
calib_add_library(NAME app_report SRCS report_flags.cc LINK_LIBS calib::core gflags)

# handeye_bag_input.cc: --bag's stations (the bag through calib::bag, core/io/bag.h).
add_executable(calib_handeye calib_handeye_main.cc handeye_bag_input.cc)
target_link_libraries(calib_handeye PRIVATE calib::app calib::app_report calib::registration calib::hand_eye
                                            calib::bag opencv_imgproc)

add_executable(calib_register calib_register_main.cc)
target_link_libraries(calib_register PRIVATE calib::app calib::app_report calib::registration)

# camera_archive.cc: --tarfile / --tarfile_out; camera_stream_input.cc: --video and --bag, one
# frame at a time through the frame selection.
add_executable(calib_camera calib_camera_main.cc camera_archive.cc camera_stream_input.cc)
target_link_libraries(calib_camera PRIVATE calib::app calib::app_report calib::intrinsics calib::bag
                                           opencv_videoio)

add_executable(calib_synth calib_synth_main.cc
  calib_synth/synth_board_images.cc calib_synth/synth_clouds.cc calib_synth/synth_common.cc
  calib_synth/synth_point_pairs.cc calib_synth/synth_robot_motions.cc
  calib_synth/synth_thermal_frames.cc)
target_link_libraries(calib_synth PRIVATE calib::app calib::core opencv_videoio)

# --bag input of calib_thermal (thermal_bag_input.h): its own library, for its unit test.
calib_add_library(NAME app_thermal_bag SRCS thermal_bag_input.cc
  LINK_LIBS calib::app calib::bag calib::thermal_rgb gflags)
# thermal_align.cc: the --align mode; thermal_frames.cc: the triplets both modes read.
add_executable(calib_thermal calib_thermal_main.cc thermal_align.cc thermal_frames.cc)
target_link_libraries(calib_thermal PRIVATE calib::app calib::app_report calib::thermal_rgb
                                            calib::app_thermal_bag opencv_videoio)

# In a catkin workspace the apps go where rosrun looks (lib/calib), elsewhere to bin/.
if(CALIB_CATKIN)
  set(calib_apps_destination ${CATKIN_PACKAGE_BIN_DESTINATION})
else()
  set(calib_apps_destination ${CMAKE_INSTALL_BINDIR})
endif()
install(TARGETS calib_camera calib_handeye calib_register calib_synth calib_thermal
        RUNTIME DESTINATION ${calib_apps_destination})
