calib_add_test(NAME cost_functions SRCS cost_functions_test.cc LINK_LIBS calib::registration)
calib_add_test(NAME registration SRCS registration_test.cc LINK_LIBS calib::registration)
# Larger Monte-Carlo: 1000 trials (ctest -L slow).
calib_add_test(NAME registration_monte_carlo_slow SRCS registration_test.cc
               LINK_LIBS calib::registration LABELS slow)
target_compile_definitions(problems_registration_registration_monte_carlo_slow PRIVATE
                           CALIB_MONTE_CARLO_TRIALS=1000)
set_tests_properties(problems/registration/registration_monte_carlo_slow PROPERTIES
                     ENVIRONMENT "GTEST_FILTER=RegistrationMonteCarlo.*")
