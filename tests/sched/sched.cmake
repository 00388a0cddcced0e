procam_add_test(NAME sched_time_tests LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_frame_grid.cpp ${CMAKE_CURRENT_LIST_DIR}/test_simulated_clock.cpp
          ${CMAKE_CURRENT_LIST_DIR}/test_charged_clock.cpp
          ${CMAKE_CURRENT_LIST_DIR}/test_wake_latency.cpp ${CMAKE_CURRENT_LIST_DIR}/test_statistics.cpp
  LIBS procam_sched)
procam_add_test(NAME sched_plan_tests LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_plan_builder.cpp ${CMAKE_CURRENT_LIST_DIR}/test_plan_validator.cpp
  LIBS procam_sched)
procam_add_test(NAME sched_executive_tests LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_executive.cpp ${CMAKE_CURRENT_LIST_DIR}/test_frame_lock.cpp
  LIBS procam_sched)
procam_add_test(NAME sched_no_allocation_test LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_no_allocation.cpp LIBS procam_sched)
procam_add_test(NAME sched_bench LABEL bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_executive.cpp LIBS procam_sched)
procam_add_test(NAME sched_heap_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_heap_resident.cpp LIBS procam_sched)
