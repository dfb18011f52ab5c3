calib_add_test(NAME cost_functions SRCS cost_functions_test.cc LINK_LIBS calib::registration)
calib_add_test(NAME registration SRCS registration_test.cc LINK_LIBS calib::registration)
calib_add_test(NAME icp SRCS icp_test.cc LINK_LIBS calib::registration)
calib_add_test(NAME registration_seed_refine SRCS registration_seed_refine_test.cc LINK_LIBS calib::registration calib::core_synthetic)
# The same binary's Monte-Carlo tests with 1000 trials instead of 200 (ctest -L slow).
add_test(NAME problems/registration/registration_monte_carlo_slow
         COMMAND problems_registration_registration --gtest_filter=RegistrationMonteCarlo.*)
set_tests_properties(problems/registration/registration_monte_carlo_slow PROPERTIES
                     LABELS slow ENVIRONMENT "CALIB_MONTE_CARLO_TRIALS=1000")
if(CALIB_SANITIZE)
  # The Monte-Carlo (60 ICP runs) and the 60k-point voxel case take most of the binary's time
  # and several times more under the sanitizers; the other cases run the same code.
  set_tests_properties(problems/registration/icp PROPERTIES ENVIRONMENT
    "GTEST_FILTER=-RegisterIcpMonteCarlo.*:RegisterIcp.AutomaticVoxelDownsamplingOfLargeCloudsAnyThreadCount")
endif()
