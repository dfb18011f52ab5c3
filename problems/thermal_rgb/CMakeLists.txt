# The thermal image warped into the RGB image through depth, and the Aligner of new frames with
# a saved calibration (their own library: the app and the benchmark use them without the
# calibration).
calib_add_library(
  NAME thermal_rgb_warp
  SRCS aligner.cc warp.cc
  LINK_LIBS calib::core opencv_core opencv_imgproc
)
calib_add_library(
  NAME thermal_rgb
  SRCS lifting.cc thermal_rgb.cc thermal_rgb_report.cc
  LINK_LIBS calib::core calib::thermal_rgb_warp
)
