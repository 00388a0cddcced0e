# The PLY reader's bounds: counts the file cannot hold, list lengths, indices, non-files.
procam_add_test(NAME vision_ply_io_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/ply_io_test.cpp
  LIBS procam_vision)
