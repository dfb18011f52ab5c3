# One translation unit of corner cost functions per camera model
# (corner_costs.h says why), generated from the model list so that adding a
# model touches only core/camera. Re-run when the list changes.
set(CALIB_MODEL_LIST "${PROJECT_SOURCE_DIR}/core/camera/camera_model_list.h")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${CALIB_MODEL_LIST}")
# The X(kEnum, SomeModel) entries of CALIB_CAMERA_MODELS (read as one text:
# the list's lines end in backslashes, which CMake's lists would join).
file(READ "${CALIB_MODEL_LIST}" CALIB_MODEL_TEXT)
string(REGEX MATCHALL "\n  X\\(k[A-Za-z0-9]+, [A-Za-z0-9]+Model\\)"
       CALIB_MODEL_ENTRIES "${CALIB_MODEL_TEXT}")
set(CALIB_CORNER_COST_SRCS)
foreach(entry IN LISTS CALIB_MODEL_ENTRIES)
  string(REGEX REPLACE ".*, ([A-Za-z0-9]+Model)\\)" "\\1" CALIB_MODEL
         "${entry}")
  set(generated "${CMAKE_CURRENT_BINARY_DIR}/corner_costs_${CALIB_MODEL}.cc")
  configure_file(corner_costs_model.cc.in "${generated}" @ONLY)
  list(APPEND CALIB_CORNER_COST_SRCS "${generated}")
endforeach()
list(LENGTH CALIB_CORNER_COST_SRCS CALIB_NUM_MODELS)
if(CALIB_NUM_MODELS EQUAL 0)
  message(FATAL_ERROR "read no camera model from ${CALIB_MODEL_LIST}")
endif()

calib_add_library(
  NAME intrinsics
  SRCS
    camera_info.cc
    corner_costs.cc
    ${CALIB_CORNER_COST_SRCS}
    intrinsics.cc
    view_checks.cc
    metrics.cc
    intrinsics_report.cc
  LINK_LIBS
    calib::core
)
