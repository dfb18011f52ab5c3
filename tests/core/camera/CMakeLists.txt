# tests of core/camera
calib_add_test(NAME camera_models SRCS camera_models_test.cc LINK_LIBS calib::core_camera ${OpenCV_LIBS})

calib_add_test(NAME double_sphere SRCS double_sphere_test.cc LINK_LIBS calib::core_camera)
