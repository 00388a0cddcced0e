procam_add_test(NAME procamd_job_test LABEL sim TIMEOUT 1500
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/procamd_job_test.cpp
  LIBS procam_host)
target_compile_definitions(procamd_job_test PRIVATE PROCAMD_BIN="$<TARGET_FILE:procamd>")
add_dependencies(procamd_job_test procamd)
