# The run-time display-surface model (issue 8) on the simulated office. The unit's modules are
# compiled in directly rather than through procam_host, so this test does not wait for every
# other pipeline mode in firmware_host/unit/ to build.
set(PROCAM_SURFACE_MODEL_SOURCES
    ${CMAKE_SOURCE_DIR}/firmware_host/unit/plane_scan.cpp
    ${CMAKE_SOURCE_DIR}/firmware_host/unit/motion_mask.cpp
    ${CMAKE_SOURCE_DIR}/firmware_host/unit/surface_model.cpp
    ${CMAKE_SOURCE_DIR}/firmware_host/unit/surface_model_fuse.cpp
    ${CMAKE_SOURCE_DIR}/firmware_host/unit/depth_truth.cpp
    ${CMAKE_SOURCE_DIR}/firmware_host/unit/autocalibration.cpp
    ${CMAKE_SOURCE_DIR}/firmware_host/unit/sim_light_plane_capture.cpp)
procam_add_test(NAME surface_model_tests LABEL sim TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/surface_model_test.cpp ${PROCAM_SURFACE_MODEL_SOURCES}
  LIBS procam_hw_sim procam_hw procam_render procam_vision procam_sched)
