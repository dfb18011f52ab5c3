cmake_minimum_required(VERSION 3.16)
project(calib VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# In a catkin workspace calib is a catkin package (docs/ros.md): catkin_make's top-level
# CMakeLists sets CATKIN_TOPLEVEL, catkin_tools passes CATKIN_DEVEL_PREFIX. There the test
# suite is off by default (catkin_make builds every target of every package).
if(CATKIN_TOPLEVEL OR DEFINED CATKIN_DEVEL_PREFIX)
  set(CALIB_CATKIN ON)
else()
  set(CALIB_CATKIN OFF)
endif()
if(CALIB_CATKIN)
  option(CALIB_BUILD_TESTS "Build the GoogleTest suite" OFF)
else()
  option(CALIB_BUILD_TESTS "Build the GoogleTest suite" ON)
endif()
option(CALIB_WITH_ROS "Build the ROS 1 features where the ROS packages are found" ON)
option(CALIB_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" OFF)
option(CALIB_BUILD_FUZZERS "Build the libFuzzer harnesses (needs clang)" OFF)
option(CALIB_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

if(CALIB_SANITIZE)
  # Every UBSan check, vptr, alignment, null and object-size included (issue 14: they had
  # been left out to save compile time; the CI budget now has room for them: they make the
  # sanitizer build about 70 % slower to compile on the Ceres/Eigen templates).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen turns its "malloc is already 16-byte aligned" assumption off under
  # AddressSanitizer and then frees with its own scheme; Debian's libceres was
  # built with the assumption on. An Eigen matrix allocated on one side and
  # freed on the other (ceres::GradientChecker::ProbeResults, say) would then be
  # a heap-buffer-overflow. ASan's malloc is 16-byte aligned on x86-64, so keep
  # the assumption and the ABI of the installed libraries.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
add_compile_options(-Wall -Wextra)

find_package(Ceres 2.1 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(nanoflann 1.4 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio aruco)

include(GNUInstallDirs)
include(cmake/CalibHelpers.cmake)
include(cmake/CalibRos.cmake)

# Every include is written from the repository root: "core/geometry/rigid3.h".
include_directories(${PROJECT_SOURCE_DIR})

add_subdirectory(core)
if(CALIB_HAVE_ROS)
  add_subdirectory(ros)
endif()
add_subdirectory(problems)
add_subdirectory(apps)
include(cmake/CalibInstall.cmake)

if(CALIB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CALIB_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()
if(CALIB_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
