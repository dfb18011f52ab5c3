calib_add_test(NAME intrinsics SRCS intrinsics_test.cc LINK_LIBS calib::intrinsics ${OpenCV_LIBS})
# The Monte-Carlo test runs only under the slow label (it needs 100+ calibrations).
if(CALIB_SANITIZE)
  # The displaced-corners case is 50 calibrations (~60 s under the sanitizers): Release only.
  set_tests_properties(problems/intrinsics/intrinsics PROPERTIES ENVIRONMENT
    "GTEST_FILTER=-CalibrateMonteCarlo.*:Calibrate.DisplacedCornersAreFlaggedAndDoNotMoveTheResult")
else()
  set_tests_properties(problems/intrinsics/intrinsics PROPERTIES
                       ENVIRONMENT "GTEST_FILTER=-CalibrateMonteCarlo.*")
endif()
add_test(NAME problems/intrinsics/intrinsics_monte_carlo_slow
         COMMAND problems_intrinsics_intrinsics --gtest_filter=CalibrateMonteCarlo.*)
set_tests_properties(problems/intrinsics/intrinsics_monte_carlo_slow PROPERTIES
                     LABELS slow ENVIRONMENT "CALIB_MONTE_CARLO_TRIALS=300")
calib_add_test(NAME cost_functions SRCS cost_functions_test.cc LINK_LIBS calib::intrinsics)
calib_add_test(NAME intrinsics_seed_refine SRCS intrinsics_seed_refine_test.cc LINK_LIBS calib::intrinsics calib::core_synthetic)
calib_add_test(NAME intrinsics_report SRCS intrinsics_report_test.cc
  LINK_LIBS calib::intrinsics ${OpenCV_LIBS})
calib_add_test(NAME double_sphere SRCS double_sphere_test.cc LINK_LIBS calib::intrinsics calib::core)
calib_add_test(NAME camera_info SRCS camera_info_test.cc LINK_LIBS calib::intrinsics)
calib_add_test(NAME view_checks SRCS view_checks_test.cc
  LINK_LIBS calib::intrinsics calib::core_synthetic)
