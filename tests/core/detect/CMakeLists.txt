# tests of core/detect
calib_add_test(NAME chessboard SRCS chessboard_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
