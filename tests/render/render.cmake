# Tests of render/ (issue 7); they run on Mesa's llvmpipe in CI through a surfaceless EGL display.
set(RENDER_TEST_SUPPORT ${CMAKE_CURRENT_LIST_DIR}/render_test_support.cpp)
procam_add_test(NAME render_pass2_tests LABEL unit TIMEOUT 120
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/pass2_reference_test.cpp ${RENDER_TEST_SUPPORT}
  LIBS procam_render)
procam_add_test(NAME render_packing_tests LABEL unit TIMEOUT 60
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/packing_test.cpp ${RENDER_TEST_SUPPORT}
  LIBS procam_render)
procam_add_test(NAME render_blend_tests LABEL unit TIMEOUT 120
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/blend_test.cpp ${RENDER_TEST_SUPPORT}
  LIBS procam_render)
