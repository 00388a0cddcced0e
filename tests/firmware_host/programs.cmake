procam_add_test(NAME programs_test LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_programs.cpp)
target_compile_definitions(programs_test PRIVATE PROCAM_BIN="$<TARGET_FILE:procam>"
                                                 PROCAMD_BIN="$<TARGET_FILE:procamd>")
add_dependencies(programs_test procam procamd)
