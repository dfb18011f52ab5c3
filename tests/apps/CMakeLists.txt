# End-to-end tests: run the built apps as a user would and check exit status, output and files.
calib_add_test(NAME apps_end_to_end SRCS apps_end_to_end_test.cc LINK_LIBS calib::core)
target_compile_definitions(apps_apps_end_to_end PRIVATE
  CALIB_HANDEYE_BIN="$<TARGET_FILE:calib_handeye>"
  CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
  CALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(apps_apps_end_to_end calib_handeye calib_synth)

# The same apps after `cmake --install`, run from the install prefix.
add_test(NAME apps/installed
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_test.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})

# The rendering-heavy end-to-end tests run in the Release pass only (label slow): under
# AddressSanitizer calib_camera and synth_board_images take 3 and 2 minutes, so there
# calib_add_test does not even build them. apps/installed still runs calib_synth
# --kind=board_images and calib_camera end to end under the sanitizers.
calib_add_test(NAME synth_board_images SRCS synth_board_images_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS} LABELS slow
               DEFINITIONS CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
               DEPENDS calib_synth)

calib_add_test(NAME calib_camera SRCS calib_camera_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS} LABELS slow
               DEFINITIONS CALIB_CAMERA_BIN="$<TARGET_FILE:calib_camera>"
                           CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
                           CALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
               DEPENDS calib_camera calib_synth)

# calib_camera --tarfile / --tarfile_out (ROS camera_calibration's archive) end to end, on 6
# small calib_synth views (a few seconds): not slow.
calib_add_test(NAME calib_camera_tarfile SRCS calib_camera_tarfile_test.cc
               LINK_LIBS calib::core_io
               DEFINITIONS CALIB_CAMERA_BIN="$<TARGET_FILE:calib_camera>"
                           CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
               DEPENDS calib_camera calib_synth)

# calib_camera --tarfile_out's archive read by ROS's own Python code (python3-camera-calibration's
# MonoCalibrator.do_tarfile_calibration, camera_calibration_parsers' readCalibration of ost.yaml
# and ost.txt); skipped (77) when they are not installed.
add_test(NAME apps/calib_camera_ros_archive
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/calib_camera_ros_archive_test.py
                 $<TARGET_FILE:calib_camera> $<TARGET_FILE:calib_synth>)
set_tests_properties(apps/calib_camera_ros_archive PROPERTIES SKIP_RETURN_CODE 77)

# calib_thermal end to end renders two synthetic sets and detects ~20 thermal boards (1 min in
# Release): Release pass only, like calib_camera's.
calib_add_test(NAME calib_thermal SRCS calib_thermal_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS} LABELS slow
               DEFINITIONS CALIB_THERMAL_BIN="$<TARGET_FILE:calib_thermal>"
                           CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
                           CALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
               DEPENDS calib_thermal calib_synth)

# calib_thermal --align end to end: one render of 3 triplets, one calibration, short --align
# runs (a few seconds): not slow.
calib_add_test(NAME calib_thermal_align SRCS calib_thermal_align_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS}
               DEFINITIONS CALIB_THERMAL_BIN="$<TARGET_FILE:calib_thermal>"
                           CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
               DEPENDS calib_thermal calib_synth)

# Rendering-heavy (five runs of calib_synth), like apps/synth_board_images.
calib_add_test(NAME synth_thermal_frames SRCS synth_thermal_frames_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS} LABELS slow
               DEFINITIONS CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
               DEPENDS calib_synth)

calib_add_test(NAME synth_robot_motions SRCS synth_robot_motions_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS})
target_compile_definitions(apps_synth_robot_motions PRIVATE
  CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>")
add_dependencies(apps_synth_robot_motions calib_synth)

# calib_synth --kind=clouds end to end: 18 short runs of calib_synth on clouds of <= 2000 points
# (a few seconds, most of it process start-up); reads the clouds back with core/io.
calib_add_test(NAME synth_clouds SRCS synth_clouds_test.cc LINK_LIBS calib::core_io)
target_compile_definitions(apps_synth_clouds PRIVATE
  CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>")
add_dependencies(apps_synth_clouds calib_synth)

# calib_handeye --mode=axxb|axyb end to end, on stations made by calib_synth --kind=robot_motions.
calib_add_test(NAME calib_handeye_poses SRCS calib_handeye_poses_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS})
target_compile_definitions(apps_calib_handeye_poses PRIVATE
  CALIB_HANDEYE_BIN="$<TARGET_FILE:calib_handeye>"
  CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
  CALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(apps_calib_handeye_poses calib_handeye calib_synth)

# calib_handeye --images end to end, on board images rendered by calib_synth --kind=robot_motions.
# ~20 s in Release: the wrong-board case waits for the chessboard detector's exhaustive search on
# the first 3 images (5-7 s each). Release pass only.
calib_add_test(NAME calib_handeye_images SRCS calib_handeye_images_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS} LABELS slow
               DEFINITIONS CALIB_HANDEYE_BIN="$<TARGET_FILE:calib_handeye>"
                           CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
               DEPENDS calib_handeye calib_synth)

# calib_register end to end, on clouds made by calib_synth --kind=clouds (4000 points): 26 short
# runs (10-14 s here, most of it process start-up; the bad-input runs go 4 at a time).
calib_add_test(NAME calib_register SRCS calib_register_test.cc
               LINK_LIBS calib::core ${OpenCV_LIBS}
               DEFINITIONS CALIB_REGISTER_BIN="$<TARGET_FILE:calib_register>"
                           CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
               DEPENDS calib_register calib_synth)

# The conventions of every app (docs/conventions.md: exit status, streams, --out_dir and input
# checks before any work), one case per app and failure class: short runs on small synthetic sets
# (3 views, 3 thermal frames; a few seconds).
calib_add_test(NAME app_conventions SRCS app_conventions_test.cc
               LINK_LIBS calib::core
               DEFINITIONS CALIB_CAMERA_BIN="$<TARGET_FILE:calib_camera>"
                           CALIB_THERMAL_BIN="$<TARGET_FILE:calib_thermal>"
                           CALIB_HANDEYE_BIN="$<TARGET_FILE:calib_handeye>"
                           CALIB_REGISTER_BIN="$<TARGET_FILE:calib_register>"
                           CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
                           CALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
               DEPENDS calib_camera calib_thermal calib_handeye calib_register calib_synth)

# The report bounds of every app that writes a report (--max_rows, --max_report_rows):
# calib_handeye on 20,000 point pairs, and --help of the four apps.
calib_add_test(NAME report_limits SRCS report_limits_test.cc
               LINK_LIBS calib::core
               DEFINITIONS CALIB_HANDEYE_BIN="$<TARGET_FILE:calib_handeye>"
                           CALIB_REGISTER_BIN="$<TARGET_FILE:calib_register>"
                           CALIB_CAMERA_BIN="$<TARGET_FILE:calib_camera>"
                           CALIB_THERMAL_BIN="$<TARGET_FILE:calib_thermal>"
                           CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
               DEPENDS calib_handeye calib_register calib_camera calib_thermal calib_synth)

# calib_handeye --bag end to end, on a bag written by calib_test_write_bag (tests/ros) from
# rendered images and a synthetic arm trajectory (a few seconds). Where calib is built without
# ROS it is registered anyway and skips (exit 77) with the reason.
if(CALIB_HAVE_ROS)
  calib_add_test(NAME calib_handeye_bag SRCS calib_handeye_bag_test.cc
                 LINK_LIBS calib::core ${OpenCV_LIBS}
                 DEFINITIONS CALIB_HANDEYE_BIN="$<TARGET_FILE:calib_handeye>"
                             CALIB_WRITE_BAG_BIN="$<TARGET_FILE:calib_test_write_bag>"
                 DEPENDS calib_handeye calib_test_write_bag)
else()
  add_test(NAME apps/calib_handeye_bag
           COMMAND sh -c "echo 'skipped: calib built without ROS 1 (scripts/install-deps installs it)'; exit 77")
  set_tests_properties(apps/calib_handeye_bag PROPERTIES SKIP_RETURN_CODE 77)
endif()

# --bag's station logic against a fake calib::Bag (no ROS needed; renders only 6 images).
calib_add_test(NAME handeye_bag_input
               SRCS handeye_bag_input_test.cc ${PROJECT_SOURCE_DIR}/apps/handeye_bag_input.cc
               LINK_LIBS calib::app calib::hand_eye calib::bag calib::core_synthetic opencv_imgproc)

# calib_camera --bag end to end, on a bag written by calib_test_write_bag from calib_synth's video
# (213 frames of 320x240 at 15 fps; some out of focus), raw and PNG-compressed, and on bad bags
# (~20 s of CPU in Release, most of it detecting the board in every frame of the two
# calibrations). Under the sanitizers the two calibrations are left out (the bad bags still run
# calib_camera --bag), as the other rendering-heavy calib_camera tests are. Where calib is built
# without ROS it is registered anyway and says why it skips.
if(CALIB_HAVE_ROS)
  calib_add_test(NAME calib_camera_bag SRCS calib_camera_bag_test.cc
                 LINK_LIBS calib::core ${OpenCV_LIBS}
                 DEFINITIONS CALIB_CAMERA_BIN="$<TARGET_FILE:calib_camera>"
                             CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
                             CALIB_TEST_WRITE_BAG_BIN="$<TARGET_FILE:calib_test_write_bag>"
                             $<$<BOOL:${CALIB_SANITIZE}>:CALIB_UNDER_SANITIZERS>
                 DEPENDS calib_camera calib_synth calib_test_write_bag)
else()
  add_test(NAME apps/calib_camera_bag
           COMMAND sh -c "echo 'skipped: calib was built without ROS 1 (scripts/install-deps installs it)'; exit 77")
  set_tests_properties(apps/calib_camera_bag PROPERTIES SKIP_RETURN_CODE 77)
endif()

# calib_thermal --bag's reading (apps/thermal_bag_input.h) on a fake calib::Bag: drawn boards,
# a second or two; needs no ROS.
calib_add_test(NAME thermal_bag_input SRCS thermal_bag_input_test.cc
               LINK_LIBS calib::app_thermal_bag calib::core ${OpenCV_LIBS})

# calib_thermal --bag end to end: a bag written by calib_test_write_bag from 5 calib_synth
# thermal renders (a few seconds). Where calib has no ROS it is registered as a skip.
if(CALIB_HAVE_ROS)
  calib_add_test(NAME calib_thermal_bag SRCS calib_thermal_bag_test.cc
                 LINK_LIBS calib::core ${OpenCV_LIBS}
                 DEFINITIONS CALIB_THERMAL_BIN="$<TARGET_FILE:calib_thermal>"
                             CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
                             CALIB_TEST_WRITE_BAG_BIN="$<TARGET_FILE:calib_test_write_bag>"
                 DEPENDS calib_thermal calib_synth calib_test_write_bag)
else()
  add_test(NAME apps/calib_thermal_bag
           COMMAND sh -c "echo 'skipped: calib was built without ROS 1 (scripts/install-deps installs it)'; exit 77")
  set_tests_properties(apps/calib_thermal_bag PROPERTIES SKIP_RETURN_CODE 77)
endif()

# calib_thermal --align --bag end to end: a bag of 4 calib_synth thermal renders aligned into the
# two MP4s, compared with --align --frames' PNGs (a few seconds). A skip where calib has no ROS.
if(CALIB_HAVE_ROS)
  calib_add_test(NAME calib_thermal_align_bag SRCS calib_thermal_align_bag_test.cc
                 LINK_LIBS calib::core ${OpenCV_LIBS}
                 DEFINITIONS CALIB_THERMAL_BIN="$<TARGET_FILE:calib_thermal>"
                             CALIB_SYNTH_BIN="$<TARGET_FILE:calib_synth>"
                             CALIB_TEST_WRITE_BAG_BIN="$<TARGET_FILE:calib_test_write_bag>"
                 DEPENDS calib_thermal calib_synth calib_test_write_bag)
else()
  add_test(NAME apps/calib_thermal_align_bag
           COMMAND sh -c "echo 'skipped: calib was built without ROS 1 (scripts/install-deps installs it)'; exit 77")
  set_tests_properties(apps/calib_thermal_align_bag PROPERTIES SKIP_RETURN_CODE 77)
endif()
