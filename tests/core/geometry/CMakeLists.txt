# tests for core/geometry
# rigid3_test also checks the pose manifold of core/parameter_blocks.h with Ceres'
# manifold_test_utils.h, which needs gmock (calib_gtest_main links GTest::gmock).
calib_add_test(NAME rigid3 SRCS rigid3_test.cc LINK_LIBS calib::core_geometry Ceres::ceres)
calib_add_test(NAME point_cloud SRCS point_cloud_test.cc LINK_LIBS calib::core_geometry)
calib_add_test(NAME planar_board SRCS planar_board_test.cc LINK_LIBS calib::core_geometry)
calib_add_test(NAME transform_buffer SRCS transform_buffer_test.cc LINK_LIBS calib::core_geometry)
