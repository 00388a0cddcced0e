# Every projector of the shipped office (wall_south included) scanned as procamd's scan stage
# scans, judged per pair and per surface against the simulation's truth (issue 8), and the
# fusion rule on hand-made points.
procam_add_test(NAME surface_model_projectors_test LABEL sim TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/surface_model_projectors_test.cpp
  LIBS procam_host)
procam_add_test(NAME surface_model_fuse_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/surface_model_fuse_test.cpp
  LIBS procam_surface_model)
