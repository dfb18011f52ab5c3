add_subdirectory(registration)
add_subdirectory(intrinsics)
add_subdirectory(thermal_rgb)
add_subdirectory(handeye)
