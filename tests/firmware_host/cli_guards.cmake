# What every program's main relies on: the guard around it and the output-path check.
procam_add_test(NAME cli_guards_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli_guards_test.cpp
  LIBS procam_cli)
