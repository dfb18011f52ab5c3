# calib_add_library(NAME <name> SRCS <files...> LINK_LIBS <targets...>)
# Creates library calib_<name> with alias calib::<name>.
function(calib_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;LINK_LIBS" ${ARGN})
  add_library(calib_${ARG_NAME} ${ARG_SRCS})
  add_library(calib::${ARG_NAME} ALIAS calib_${ARG_NAME})
  target_link_libraries(calib_${ARG_NAME} PUBLIC ${ARG_LINK_LIBS})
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
