calib_add_test(NAME warp SRCS warp_test.cc LINK_LIBS calib::thermal_rgb_warp ${OpenCV_LIBS})
calib_add_test(NAME aligner SRCS aligner_test.cc LINK_LIBS calib::thermal_rgb_warp ${OpenCV_LIBS})
calib_add_test(NAME lifting SRCS lifting_test.cc LINK_LIBS calib::thermal_rgb ${OpenCV_LIBS})
calib_add_test(NAME thermal_rgb SRCS thermal_rgb_test.cc LINK_LIBS calib::thermal_rgb ${OpenCV_LIBS})
calib_add_test(NAME thermal_seed_refine SRCS thermal_seed_refine_test.cc LINK_LIBS calib::thermal_rgb calib::core_synthetic)
# The Monte-Carlo tests (200 trials, ~40 s) run only under the slow label.
set_tests_properties(problems/thermal_rgb/thermal_rgb PROPERTIES
                     ENVIRONMENT "GTEST_FILTER=-CalibrateMonteCarlo.*")
add_test(NAME problems/thermal_rgb/thermal_rgb_monte_carlo_slow
         COMMAND problems_thermal_rgb_thermal_rgb --gtest_filter=CalibrateMonteCarlo.*)
set_tests_properties(problems/thermal_rgb/thermal_rgb_monte_carlo_slow PROPERTIES LABELS slow)
