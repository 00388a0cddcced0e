# procam calibrate / procam scan on the shared sample, run as a user runs them (issue 4).
if(TARGET procam)
  procam_add_test(NAME calib_cli_test LABEL data TIMEOUT 900
                  SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_cli_test.cpp LIBS procam_vision)
  target_compile_definitions(calib_cli_test PRIVATE PROCAM_BIN="$<TARGET_FILE:procam>")
  add_dependencies(calib_cli_test procam)
endif()
