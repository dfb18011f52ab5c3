# tests for core/io
calib_add_test(NAME text_parsing_test SRCS text_parsing_test.cc LINK_LIBS calib::core_io)
calib_add_test(NAME point_pairs_io_test SRCS point_pairs_io_test.cc LINK_LIBS calib::core_io)
calib_add_test(NAME point_cloud_io_test SRCS point_cloud_io_test.cc LINK_LIBS calib::core_io)
calib_add_test(NAME atomic_file_test SRCS atomic_file_test.cc LINK_LIBS calib::core_io)
calib_add_test(NAME transform_yaml_test SRCS transform_yaml_test.cc LINK_LIBS calib::core_io)
calib_add_test(NAME camera_yaml_test SRCS camera_yaml_test.cc LINK_LIBS calib::core_io ${OpenCV_LIBS})
calib_add_test(NAME corners_io_test SRCS corners_io_test.cc LINK_LIBS calib::core_io)
calib_add_test(NAME lab_text_test SRCS lab_text_test.cc LINK_LIBS calib::core_io)
calib_add_test(NAME frame_list_test SRCS frame_list_test.cc LINK_LIBS calib::core_io)
calib_add_test(NAME station_poses_io_test SRCS station_poses_io_test.cc LINK_LIBS calib::core_io)
# The camodocal sample lives next to the repository (../shared/data); skipped when absent.
target_compile_definitions(core_io_station_poses_io_test PRIVATE CALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
calib_add_test(NAME yaml_text_test SRCS yaml_text_test.cc LINK_LIBS calib::core_io yaml-cpp)
