calib_add_library(
  NAME hand_eye
  SRCS handeye.cc handeye_consistency.cc handeye_corners.cc handeye_images.cc handeye_report.cc opencv_handeye.cc
       still_stations.cc
  LINK_LIBS calib::core opencv_calib3d opencv_imgcodecs
)
