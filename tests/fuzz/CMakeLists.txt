# libFuzzer harnesses, built only with -DCALIB_BUILD_FUZZERS=ON and clang (scripts/fuzz does
# both). Each links the instrumented calib::core_io (board_spec also core/detect/board.cc,
# below); the seed corpora are in corpus/<name>.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CALIB_BUILD_FUZZERS needs clang (configure with CC=clang CXX=clang++)")
endif()

# libFuzzer only sees coverage of instrumented code: the parsers live in the libraries, so
# they get the coverage instrumentation (without libFuzzer's main) and ASan as well. Whatever
# links them then needs the ASan runtime, which INTERFACE link options bring along (so tests
# in the same build still link).
foreach(library calib_core_io calib_core_geometry)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link,address)
  target_link_options(${library} INTERFACE -fsanitize=fuzzer-no-link,address)
endforeach()

# Of core/detect only board.cc's board-spec parser is fuzzed (board_spec). calib::core_detect
# would compile all five detectors instrumented (frame_selection.cc alone takes 18 s of the
# 127 s fuzz build), so the harness gets board.cc, instrumented, and the two detectors that
# board.cc's DetectBoard references, uninstrumented: they are only linked, never called.
set(detect_dir ${PROJECT_SOURCE_DIR}/core/detect)
add_library(calib_fuzz_board_spec STATIC
  ${detect_dir}/board.cc ${detect_dir}/charuco.cc ${detect_dir}/chessboard.cc)
target_link_libraries(calib_fuzz_board_spec PUBLIC
  calib::core_io Eigen3::Eigen glog::glog opencv_core opencv_imgproc opencv_calib3d opencv_aruco)
set_source_files_properties(${detect_dir}/board.cc PROPERTIES
  COMPILE_OPTIONS -fsanitize=fuzzer-no-link,address)

foreach(harness point_pairs transform_yaml camera_yaml corners board_spec lab_text frame_list
    station_poses point_cloud image_bytes image_folder tar_archive)
  add_executable(fuzz_${harness} ${harness}_fuzzer.cc)
  target_compile_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address)
  target_link_libraries(fuzz_${harness} PRIVATE calib::core_io)
endforeach()
target_link_libraries(fuzz_board_spec PRIVATE calib_fuzz_board_spec)
