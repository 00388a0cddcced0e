# Motion inside a code set (issue 8): the camera-noise thresholds and the hidden stream's masking
# on synthetic captures, and a person walking through a scan of the simulated office leaving no
# ghost in the model.
procam_add_test(NAME motion_mask_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/motion_mask_test.cpp
  LIBS procam_surface_model)
procam_add_test(NAME scan_motion_test LABEL sim TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/scan_motion_test.cpp
  LIBS procam_surface_model procam_sim_unit procam_ground_truth)
