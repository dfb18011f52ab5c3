# The shared gtest main: glog initialised, the PRNG reseeded before every test.
add_library(calib_gtest_main STATIC testing/gtest_main.cc)
target_link_libraries(calib_gtest_main PUBLIC GTest::gtest GTest::gmock glog::glog Eigen3::Eigen)

add_subdirectory(core)
add_subdirectory(problems)
add_subdirectory(apps)
add_subdirectory(install)
add_subdirectory(ros)
add_subdirectory(fuzz/replay)
