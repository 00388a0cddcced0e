# Structured-light codes and decoding (vision/code_pattern, sequence_layout, decoder, subpixel,
# map_io). OpenCV contrib's structured_light is the reference peer here only, never in vision/.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d structured_light)
set(PROCAM_DECODE_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})

procam_add_test(NAME vision_pattern_test LABEL unit
                SOURCES ${PROCAM_DECODE_TEST_DIR}/pattern_test.cpp LIBS procam_vision)
procam_add_test(NAME vision_decode_sample_test LABEL data
                SOURCES ${PROCAM_DECODE_TEST_DIR}/decode_sample_test.cpp
                LIBS procam_vision opencv_structured_light opencv_calib3d)
procam_add_test(NAME vision_decode_synthetic_test LABEL unit
                SOURCES ${PROCAM_DECODE_TEST_DIR}/decode_synthetic_test.cpp LIBS procam_vision)
procam_add_test(NAME vision_decode_bench LABEL bench
                SOURCES ${PROCAM_DECODE_TEST_DIR}/decode_bench.cpp
                LIBS procam_vision opencv_structured_light)
# Reading a shared sample pose against decoding it (and libspng against OpenCV's PNG decoder where
# the build finds libspng: measured for issue 17, not adopted unless it wins).
procam_add_test(NAME vision_capture_read_bench LABEL bench
                SOURCES ${PROCAM_DECODE_TEST_DIR}/capture_read_bench.cpp
                        ${PROJECT_SOURCE_DIR}/tests/support/test_paths.cpp
                LIBS procam_vision opencv_structured_light)
find_library(PROCAM_SPNG_LIBRARY spng)
find_path(PROCAM_SPNG_INCLUDE spng.h)
if(PROCAM_SPNG_LIBRARY AND PROCAM_SPNG_INCLUDE)
  target_link_libraries(vision_capture_read_bench PRIVATE ${PROCAM_SPNG_LIBRARY})
  target_compile_definitions(vision_capture_read_bench PRIVATE PROCAM_BENCH_SPNG=1)
else()
  target_compile_definitions(vision_capture_read_bench PRIVATE PROCAM_BENCH_SPNG=0)
endif()
procam_add_test(NAME vision_decode_errors_test LABEL unit
                SOURCES ${PROCAM_DECODE_TEST_DIR}/decode_errors_test.cpp LIBS procam_vision)
# The command-line tools (procam patterns / procam decode), run as a user would.
if(TARGET procam)
  procam_add_test(NAME vision_decode_cli_test LABEL unit
                  SOURCES ${PROCAM_DECODE_TEST_DIR}/decode_cli_test.cpp LIBS procam_vision)
  target_compile_definitions(vision_decode_cli_test PRIVATE
                             PROCAM_EXECUTABLE="$<TARGET_FILE:procam>")
  add_dependencies(vision_decode_cli_test procam)
endif()
