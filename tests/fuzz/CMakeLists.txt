# libFuzzer harnesses, built only with -DCALIB_BUILD_FUZZERS=ON and clang (scripts/fuzz does
# both). Each links the instrumented calib::core_io; the seed corpora are in corpus/<name>.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CALIB_BUILD_FUZZERS needs clang (configure with CC=clang CXX=clang++)")
endif()

# libFuzzer only sees coverage of instrumented code: the parsers live in the libraries, so
# they get the coverage instrumentation (without libFuzzer's main) and ASan as well. Whatever
# links them then needs the ASan runtime, which INTERFACE link options bring along (so tests
# in the same build still link).
foreach(library calib_core_io calib_core_geometry calib_core_detect)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link,address)
  target_link_options(${library} INTERFACE -fsanitize=fuzzer-no-link,address)
endforeach()

foreach(harness point_pairs transform_yaml camera_yaml corners board_spec lab_text frame_list
    station_poses point_cloud)
  add_executable(fuzz_${harness} ${harness}_fuzzer.cc)
  target_compile_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(fuzz_${harness} PRIVATE calib::core_io calib::core_detect)
endforeach()
