# The thermal image warped into the RGB image through depth (its own library: the app and the
# benchmark use it without the calibration).
calib_add_library(
  NAME thermal_rgb_warp
  SRCS warp.cc
  LINK_LIBS calib::core opencv_core opencv_imgproc
)
calib_add_library(
  NAME thermal_rgb
  SRCS lifting.cc thermal_rgb.cc thermal_rgb_report.cc
  LINK_LIBS calib::core calib::thermal_rgb_warp
)
