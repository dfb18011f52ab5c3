# tests for fuzz/replay: every harness runs over its committed seed corpus in the normal build,
# through a plain main instead of libFuzzer (so no clang needed). These have their own main,
# hence add_executable + add_test rather than calib_add_test.
foreach(harness point_pairs transform_yaml camera_yaml corners board_spec lab_text frame_list
        station_poses point_cloud image_bytes image_folder tar_archive)
  add_executable(fuzz_replay_${harness}
    replay_main.cc
    ${PROJECT_SOURCE_DIR}/tests/fuzz/${harness}_fuzzer.cc)
  target_link_libraries(fuzz_replay_${harness} PRIVATE calib::core_io calib::core_detect)
  add_test(NAME fuzz/replay_${harness}
    COMMAND fuzz_replay_${harness} ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${harness})
endforeach()
