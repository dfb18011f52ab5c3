calib_add_library(
  NAME handeye
  SRCS handeye.cc handeye_report.cc
  LINK_LIBS calib::core
)
