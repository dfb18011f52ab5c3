# `cmake --install`: the apps in bin/, the libraries in lib/, the headers in include/calib/
# (included as "core/geometry/rigid3.h", the include directory of the calib:: targets), and
# a CMake package, so that another project's
#   find_package(calib REQUIRED)
#   target_link_libraries(my_app PRIVATE calib::registration)
# gets the targets with everything they link (cmake/calibConfig.cmake.in finds those).
# In a catkin workspace catkin writes calib's package config instead (CalibRos.cmake).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_property(calib_libraries GLOBAL PROPERTY CALIB_LIBRARIES)
install(TARGETS ${calib_libraries} EXPORT calibTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/calib)
install(DIRECTORY core problems apps DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/calib
        FILES_MATCHING PATTERN "*.h")

if(NOT CALIB_CATKIN)
  set(calib_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/calib)
  install(EXPORT calibTargets NAMESPACE calib:: DESTINATION ${calib_cmake_dir})
  configure_package_config_file(cmake/calibConfig.cmake.in
                                ${CMAKE_CURRENT_BINARY_DIR}/calibConfig.cmake
                                INSTALL_DESTINATION ${calib_cmake_dir})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/calibConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/calibConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/calibConfigVersion.cmake
          DESTINATION ${calib_cmake_dir})
endif()
