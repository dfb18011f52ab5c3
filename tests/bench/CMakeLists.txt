# Google Benchmark programs (CALIB_BUILD_BENCHMARKS=ON; find_package(benchmark) is done at the
# top level). Run by scripts/bench, never by ctest.
add_executable(calib_bench_registration registration_bench.cc)
target_link_libraries(calib_bench_registration PRIVATE
  benchmark::benchmark calib::core calib::registration)

add_executable(calib_bench_intrinsics intrinsics_bench.cc)
target_link_libraries(calib_bench_intrinsics PRIVATE
  benchmark::benchmark calib::intrinsics calib::core opencv_core opencv_imgcodecs opencv_calib3d)

add_executable(calib_bench_thermal_warp thermal_warp_bench.cc)
target_link_libraries(calib_bench_thermal_warp PRIVATE
  benchmark::benchmark calib::thermal_rgb_warp calib::core opencv_core opencv_imgproc opencv_calib3d)

add_executable(calib_bench_handeye handeye_bench.cc)
target_link_libraries(calib_bench_handeye PRIVATE
  benchmark::benchmark calib::hand_eye calib::core opencv_core opencv_calib3d)
