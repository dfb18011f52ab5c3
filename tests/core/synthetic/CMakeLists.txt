# tests for core/synthetic
calib_add_test(NAME board_images SRCS board_images_test.cc
               LINK_LIBS calib::core_synthetic calib::core_detect calib::core_camera ${OpenCV_LIBS})
calib_add_test(NAME thermal_frames SRCS thermal_frames_test.cc
               LINK_LIBS calib::core_synthetic calib::core_detect calib::core_camera ${OpenCV_LIBS})
