# calib_add_library(NAME <name> SRCS <files...> LINK_LIBS <targets...>)
# Creates library calib_<name> with alias calib::<name>, the name it is installed and
# exported by (cmake/CalibInstall.cmake). Its users include calib's headers from the
# repository root (installed: include/calib).
function(calib_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;LINK_LIBS" ${ARGN})
  add_library(calib_${ARG_NAME} ${ARG_SRCS})
  calib_export_library(${ARG_NAME})
  target_link_libraries(calib_${ARG_NAME} PUBLIC ${ARG_LINK_LIBS})
endfunction()

# calib_export_library(<name>): the alias calib::<name> of target calib_<name> (a library
# made without calib_add_library: an INTERFACE one), its include directory, and its place
# in the installed package.
function(calib_export_library name)
  add_library(calib::${name} ALIAS calib_${name})
  get_target_property(type calib_${name} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    set(scope INTERFACE)
  else()
    set(scope PUBLIC)
  endif()
  target_include_directories(calib_${name} ${scope}
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/calib>)
  set_target_properties(calib_${name} PROPERTIES EXPORT_NAME ${name})
  set_property(GLOBAL APPEND PROPERTY CALIB_LIBRARIES calib_${name})
endfunction()

# calib_add_test(NAME <name> SRCS <files...> LINK_LIBS <targets...> [LABELS <labels...>]
#                [DEFINITIONS <defs...>] [DEPENDS <targets...>])
# Creates the test executable <folder>_<name> and registers it as ctest <folder>/<name>,
# where <folder> is the test's directory relative to tests/ (COLMAP's COLMAP_ADD_TEST).
# DEFINITIONS are private compile definitions, DEPENDS targets built before it (the apps an
# end-to-end test runs).
# A test labelled `slow` is neither built nor registered under CALIB_SANITIZE: scripts/test
# runs `ctest -LE slow` there, so its binary would only cost compile time (other ctest tests
# that run the same binary with a filter, e.g. <name>_monte_carlo_slow, need a target made
# with calib_add_test without the label).
function(calib_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;LINK_LIBS;LABELS;DEFINITIONS;DEPENDS" ${ARGN})
  if(CALIB_SANITIZE AND "slow" IN_LIST ARG_LABELS)
    return()
  endif()
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  string(REPLACE "/" "_" target_prefix "${folder}")
  set(target ${target_prefix}_${ARG_NAME})
  add_executable(${target} ${ARG_SRCS})
  target_link_libraries(${target} PRIVATE ${ARG_LINK_LIBS} calib_gtest_main)
  if(ARG_DEFINITIONS)
    target_compile_definitions(${target} PRIVATE ${ARG_DEFINITIONS})
  endif()
  if(ARG_DEPENDS)
    add_dependencies(${target} ${ARG_DEPENDS})
  endif()
  add_test(NAME ${folder}/${ARG_NAME} COMMAND ${target})
  if(ARG_LABELS)
    set_tests_properties(${folder}/${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()
