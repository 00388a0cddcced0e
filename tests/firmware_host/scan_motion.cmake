# Motion inside a code set (issue 8): the camera-noise thresholds and the hidden stream's masking
# on synthetic captures, and a person walking through a scan of the simulated office leaving no
# ghost in the model (its unit modules compiled in directly, as surface_model.cmake does).
procam_add_test(NAME motion_mask_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/motion_mask_test.cpp
  LIBS procam_host)
procam_add_test(NAME scan_motion_test LABEL sim TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/scan_motion_test.cpp
          ${CMAKE_SOURCE_DIR}/firmware_host/unit/plane_scan.cpp
          ${CMAKE_SOURCE_DIR}/firmware_host/unit/motion_mask.cpp
          ${CMAKE_SOURCE_DIR}/firmware_host/unit/surface_model.cpp
          ${CMAKE_SOURCE_DIR}/firmware_host/unit/surface_model_fuse.cpp
          ${CMAKE_SOURCE_DIR}/firmware_host/unit/depth_truth.cpp
          ${CMAKE_SOURCE_DIR}/firmware_host/unit/sim_light_plane_capture.cpp
  LIBS procam_hw_sim procam_hw procam_render procam_vision procam_sched)
