# tests for core/synthetic
calib_add_test(NAME board_images SRCS board_images_test.cc
               LINK_LIBS calib::core_synthetic calib::core_detect calib::core_camera ${OpenCV_LIBS})
calib_add_test(NAME thermal_frames SRCS thermal_frames_test.cc
               LINK_LIBS calib::core_synthetic calib::core_detect calib::core_camera ${OpenCV_LIBS})
if(CALIB_SANITIZE)
  # The shared render of six frames takes ~40 s under the sanitizers; the thermal frames
  # renderer runs there end to end in apps/installed (calib_synth --kind=thermal_frames).
  set_tests_properties(core/synthetic/thermal_frames PROPERTIES ENVIRONMENT
    "GTEST_FILTER=DefaultThermalRig.*:ThermalFrameOptions.*:RenderDepth.*")
endif()
if(CALIB_SANITIZE)
  # One of the two detect-the-render cases under the sanitizers (~40 s each there).
  set_tests_properties(core/synthetic/board_images PROPERTIES ENVIRONMENT
    "GTEST_FILTER=-BoardRenderer.DetectedCornersMatchTheTruthKannalaBrandt4")
endif()
calib_add_test(NAME robot_motions SRCS robot_motions_test.cc
               LINK_LIBS calib::core_synthetic calib::core_camera)
calib_add_test(NAME clouds SRCS clouds_test.cc LINK_LIBS calib::core_synthetic)
