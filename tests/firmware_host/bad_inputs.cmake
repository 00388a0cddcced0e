# The corpus of bad input files (tests/firmware_host/bad_inputs/cases.txt) through the programs:
# exit code 2, one line naming the file, nothing written; outputs that are inputs refused.
procam_add_test(NAME bad_inputs_test LABEL unit TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/bad_inputs_test.cpp)
target_compile_definitions(bad_inputs_test PRIVATE PROCAM_BIN="$<TARGET_FILE:procam>"
                                                   PROCAMD_BIN="$<TARGET_FILE:procamd>")
add_dependencies(bad_inputs_test procam procamd)
