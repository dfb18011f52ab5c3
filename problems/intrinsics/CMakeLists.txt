calib_add_library(
  NAME intrinsics
  SRCS
    intrinsics.cc
  LINK_LIBS
    calib::core
)
