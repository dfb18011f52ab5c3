# tests of core/detect
calib_add_test(NAME chessboard SRCS chessboard_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
calib_add_test(NAME board SRCS board_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
calib_add_test(NAME charuco SRCS charuco_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
calib_add_test(NAME frame_selection SRCS frame_selection_test.cc
               LINK_LIBS calib::core_detect ${OpenCV_LIBS})
calib_add_test(NAME thermal SRCS thermal_test.cc
               LINK_LIBS calib::core_detect calib::core_synthetic ${OpenCV_LIBS})
# The three slowest thermal cases (10 s each in Release: the larger-grid checks on a whole
# rendered board) run in the Release pass only (label slow); the rest run under the sanitizers.
set(thermal_slow_cases
    "DetectThermalChessboard.RejectsPartOfALargerBoard:DetectThermalChessboard.NormalAloneOnAnInvertedRender:DetectThermalChessboard.FindsTheTrueBoardInsideABrightRim")
if(CALIB_SANITIZE)
  # Under the sanitizers (the detectors are OpenCV's, uninstrumented; a render takes ~70 s
  # there): the pre-processing, the grid checks, bad images and the real frame (when present).
  set_tests_properties(core/detect/thermal PROPERTIES ENVIRONMENT
    "GTEST_FILTER=ThermalLens.*:ThermalTo8Bit.*:PlausibleChessboardGrid.*:ThermalPolarity.*:ThermalDetectionOptions.*:DetectThermalChessboard.BadImagesAreReasonsNotCrashes:RealFrames.ThermalFrame")
else()
  set_tests_properties(core/detect/thermal PROPERTIES
                       ENVIRONMENT "GTEST_FILTER=-${thermal_slow_cases}")
endif()
add_test(NAME core/detect/thermal_slow
         COMMAND core_detect_thermal --gtest_filter=${thermal_slow_cases})
set_tests_properties(core/detect/thermal_slow PROPERTIES LABELS slow)
