cmake_minimum_required(VERSION 3.16)
project(hand_eye_calibration CXX)
set(CMAKE_CXX_STANDARD 17)

# calib's include directory and libraries come with it as a catkin component.
find_package(catkin REQUIRED COMPONENTS roscpp calib)
catkin_package()

add_executable(hand_eye_calibration_node src/hand_eye_calibration_node.cc)
target_include_directories(hand_eye_calibration_node PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(hand_eye_calibration_node PRIVATE ${catkin_LIBRARIES})
