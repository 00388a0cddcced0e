# The unit's display side (issue 8): firmware_host/unit/display_* and viewer_metrics. Both need
# EGL (Mesa's llvmpipe in CI) and skip with 77 without it.
procam_add_test(NAME display_pipeline_tests LABEL sim TIMEOUT 300
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/display_pipeline_test.cpp
  LIBS display_test_support procam_host)
procam_add_test(NAME display_viewer_tests LABEL sim TIMEOUT 600
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/display_viewer_test.cpp
  LIBS display_test_support procam_host)
