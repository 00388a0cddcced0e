# The diagnostics console over procamd's running job (console::JobConsole, docs/console.md): the
# job's backend over loopback while the real run job runs, and procamd's --console in run mode.
procam_add_test(NAME console_job_test LABEL sim TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_job_test.cpp LIBS console_test_support PCH console)
target_compile_definitions(console_job_test PRIVATE PROCAMD_BIN="$<TARGET_FILE:procamd>")
add_dependencies(console_job_test procamd)
