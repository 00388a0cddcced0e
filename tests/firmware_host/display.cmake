# The unit's display side (issue 8): firmware_host/unit/display_* and viewer_metrics. Both need
# EGL (Mesa's llvmpipe in CI) and skip with 77 without it.
set(DISPLAY_TEST_SUPPORT ${CMAKE_CURRENT_LIST_DIR}/display_test_support.cpp)
procam_add_test(NAME display_pipeline_tests LABEL sim TIMEOUT 300
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/display_pipeline_test.cpp ${DISPLAY_TEST_SUPPORT}
  LIBS procam_host)
procam_add_test(NAME display_viewer_tests LABEL sim TIMEOUT 600
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/display_viewer_test.cpp ${DISPLAY_TEST_SUPPORT}
  LIBS procam_host)
