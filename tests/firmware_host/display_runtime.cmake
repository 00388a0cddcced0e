# The run stage's fast paths (issue 8, the main job's speed): CPU packing into slot words and the
# eye-image cache, each against the slow path it replaces. CPU only (no EGL).
procam_add_test(NAME display_runtime_tests LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/display_runtime_test.cpp
  LIBS display_test_support procam_host)
# The render task's per-frame packing (issue 16: <= 2 ms a frame for five 800x600 projectors).
procam_add_test(NAME display_pack_bench LABEL bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/display_pack_bench.cpp
  LIBS display_test_support procam_host)
