calib_add_library(
  NAME hand_eye
  SRCS handeye.cc handeye_report.cc
  LINK_LIBS calib::core
)
