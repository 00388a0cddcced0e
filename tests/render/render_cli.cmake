# `procam render` end to end: runs the built program on two calibrations, a plane and an image, and
# on bad input (tests/render/render_cli_test.cpp).
procam_add_test(NAME render_cli_tests LABEL unit TIMEOUT 120
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/render_cli_test.cpp
  LIBS render_test_support procam_render procam_vision)
target_compile_definitions(render_cli_tests PRIVATE PROCAM_BINARY="$<TARGET_FILE:procam>")
add_dependencies(render_cli_tests procam)
