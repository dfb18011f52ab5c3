calib_add_test(NAME handeye SRCS handeye_test.cc LINK_LIBS calib::hand_eye ${OpenCV_LIBS})
target_compile_definitions(problems_handeye_handeye PRIVATE
  CALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The Monte-Carlo check of the covariance (six cases of 200-400 trials, ~9 s in Release)
# runs only under the slow label.
calib_add_test(NAME handeye_monte_carlo SRCS handeye_monte_carlo_test.cc
               LINK_LIBS calib::hand_eye LABELS slow)
calib_add_test(NAME handeye_corners SRCS handeye_corners_test.cc LINK_LIBS calib::hand_eye calib::core_synthetic)
calib_add_test(NAME handeye_seed_refine SRCS handeye_seed_refine_test.cc LINK_LIBS calib::hand_eye calib::core_synthetic)
calib_add_test(NAME handeye_images SRCS handeye_images_test.cc
               LINK_LIBS calib::hand_eye calib::core_synthetic ${OpenCV_LIBS})
calib_add_test(NAME handeye_consistency SRCS handeye_consistency_test.cc
               LINK_LIBS calib::hand_eye calib::core_synthetic)
calib_add_test(NAME still_stations SRCS still_stations_test.cc LINK_LIBS calib::hand_eye)
