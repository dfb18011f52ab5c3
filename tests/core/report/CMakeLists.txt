# tests for core/report
calib_add_test(NAME report_writers SRCS report_writers_test.cc LINK_LIBS calib::core_report)
calib_add_test(NAME plots SRCS plots_test.cc LINK_LIBS calib::core_plots ${OpenCV_LIBS})
calib_add_test(NAME number_format SRCS number_format_test.cc LINK_LIBS calib::core_number_format)
calib_add_test(NAME parallel_images SRCS parallel_images_test.cc
  LINK_LIBS calib::core_report_images calib::core_plots ${OpenCV_LIBS})
