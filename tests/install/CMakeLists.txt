# find_package(calib) from another project, on the installed package. Not under the
# sanitizers: the consumer would have to be built with the same -fsanitize flags to link
# the instrumented static libraries.
if(NOT CALIB_SANITIZE)
  add_test(NAME install/find_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/find_package_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR})
endif()
