# The programs' command-line parser over CLI11 (firmware_host/cli/): typed values, refusals and
# --help, without running a program.
procam_add_test(NAME cli_args_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli_args_test.cpp
  LIBS procam_cli)
