# The render task and its hand-off to the present task (issue 8: the display drawn off the
# real-time thread). display_handoff_tests: the lock-free hand-off and RenderTask in a SimUnit,
# CPU only. display_render_task_tests: the display pipeline drawing on the executive's worker
# thread (needs EGL, Mesa's llvmpipe in CI; skips without it).
procam_add_test(NAME display_handoff_tests LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/display_handoff_test.cpp
  LIBS display_test_support procam_host)
procam_add_test(NAME display_render_task_tests LABEL sim TIMEOUT 300
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/display_render_task_test.cpp
  LIBS display_test_support procam_host)
