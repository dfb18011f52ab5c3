# tests for core/solvers
calib_add_test(NAME umeyama SRCS umeyama_test.cc
               LINK_LIBS calib::core_solvers calib::core_synthetic)
