# tests for core/optim
calib_add_test(NAME robust_scale SRCS robust_scale_test.cc LINK_LIBS calib::core_optim)
calib_add_test(NAME optim SRCS optim_test.cc LINK_LIBS calib::core_optim)
calib_add_test(NAME staged_solve SRCS staged_solve_test.cc LINK_LIBS calib::core_optim)
