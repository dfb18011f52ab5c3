# tests of core/detect
calib_add_test(NAME chessboard SRCS chessboard_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
calib_add_test(NAME board SRCS board_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
calib_add_test(NAME charuco SRCS charuco_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
calib_add_test(NAME frame_selection SRCS frame_selection_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
calib_add_test(NAME thermal SRCS thermal_test.cc
               LINK_LIBS calib::core_detect calib::core_synthetic ${OpenCV_LIBS})
