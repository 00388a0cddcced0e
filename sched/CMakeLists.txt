# procam_sched: time and determinism; depends on nothing of ours, only the standard library.
procam_add_library(procam_sched ${CMAKE_CURRENT_SOURCE_DIR} PCH std)
target_link_libraries(procam_sched ${PROCAM_LIB_SCOPE} Threads::Threads)
