calib_add_library(
  NAME intrinsics
  SRCS
    corner_costs.cc
    corner_costs_kannala_brandt4.cc
    corner_costs_pinhole.cc
    corner_costs_radtan5.cc
    corner_costs_rational8.cc
    intrinsics.cc
    intrinsics_report.cc
  LINK_LIBS
    calib::core
)
