# Another project using the installed calib: find_package(calib) and a calib:: target.
cmake_minimum_required(VERSION 3.16)
project(calib_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(calib 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE calib::registration)
