calib_add_test(NAME warp SRCS warp_test.cc LINK_LIBS calib::thermal_rgb_warp ${OpenCV_LIBS})
calib_add_test(NAME lifting SRCS lifting_test.cc LINK_LIBS calib::thermal_rgb ${OpenCV_LIBS})
calib_add_test(NAME thermal_rgb SRCS thermal_rgb_test.cc LINK_LIBS calib::thermal_rgb ${OpenCV_LIBS})
