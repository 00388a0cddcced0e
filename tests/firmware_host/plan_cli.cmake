# `procam plan` end to end: runs the built program on good, bad and violating unit files.
procam_add_test(NAME procam_plan_cli_tests LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_plan_cli.cpp)
target_compile_definitions(procam_plan_cli_tests PRIVATE
  PROCAM_BINARY="$<TARGET_FILE:procam>")
add_dependencies(procam_plan_cli_tests procam)
