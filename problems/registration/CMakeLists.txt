calib_add_library(
  NAME registration
  SRCS
    icp.cc
    icp_checks.cc
    icp_report.cc
    registration.cc
    registration_report.cc
    registration_types.cc
  LINK_LIBS
    calib::core
)
