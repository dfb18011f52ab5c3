calib_add_library(
  NAME intrinsics
  SRCS
    intrinsics.cc
    intrinsics_report.cc
  LINK_LIBS
    calib::core
)
