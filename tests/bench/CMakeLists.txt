# Google Benchmark programs (CALIB_BUILD_BENCHMARKS=ON; find_package(benchmark) is done at the
# top level). Run by scripts/bench, never by ctest.
add_executable(calib_bench_registration registration_bench.cc)
target_link_libraries(calib_bench_registration PRIVATE
  benchmark::benchmark calib::core calib::registration)

add_executable(calib_bench_intrinsics intrinsics_bench.cc)
target_link_libraries(calib_bench_intrinsics PRIVATE
  benchmark::benchmark calib::intrinsics calib::core opencv_core opencv_imgcodecs opencv_calib3d)
# The whole-process benchmark runs the calib_camera executable.
add_dependencies(calib_bench_intrinsics calib_camera)
target_compile_definitions(calib_bench_intrinsics PRIVATE
  CALIB_CAMERA_PATH="$<TARGET_FILE:calib_camera>")

add_executable(calib_bench_thermal_warp thermal_warp_bench.cc)
target_link_libraries(calib_bench_thermal_warp PRIVATE
  benchmark::benchmark calib::thermal_rgb_warp calib::core opencv_core opencv_imgproc opencv_calib3d)

add_executable(calib_bench_handeye handeye_bench.cc)
target_link_libraries(calib_bench_handeye PRIVATE
  benchmark::benchmark calib::hand_eye calib::core opencv_core opencv_calib3d)

add_executable(calib_bench_icp icp_bench.cc)
target_link_libraries(calib_bench_icp PRIVATE
  benchmark::benchmark calib::registration calib::core opencv_core opencv_flann)

# The Open3D comparison of scripts/bench icp: built only when Open3D is installed (Debian's
# libopen3d-dev, which scripts/bench icp installs when run as root). Nothing else needs
# Open3D: without it this target is simply absent.
find_package(Open3D CONFIG QUIET)
find_package(OpenMP QUIET COMPONENTS CXX)
if(Open3D_FOUND AND OpenMP_CXX_FOUND)
  message(STATUS "Open3D ${Open3D_VERSION} found: building calib_bench_icp_open3d")
  add_executable(calib_bench_icp_open3d icp_open3d_bench.cc)
  target_link_libraries(calib_bench_icp_open3d PRIVATE
    benchmark::benchmark calib::registration calib::core Open3D::Open3D
    OpenMP::OpenMP_CXX)
else()
  message(STATUS "Open3D not found: calib_bench_icp_open3d is not built")
endif()
