# The run-time display-surface model (issue 8) on the simulated office, linked with the rooms it
# uses: the model itself, the simulated unit's light-transport capture and the ground truth.
procam_add_test(NAME surface_model_tests LABEL sim TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/surface_model_test.cpp
  LIBS procam_surface_model procam_sim_unit procam_ground_truth)

# The run-time costs docs/surface_model_runtime.md publishes: a scan, the five-projector build, the
# board's sparse update against building again.
procam_add_test(NAME surface_model_bench LABEL bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/surface_model_bench.cpp
  LIBS procam_surface_model procam_sim_unit procam_ground_truth)
