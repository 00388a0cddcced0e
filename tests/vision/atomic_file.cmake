# One writer for every output: whole or not at all (vision/atomic_file.hpp).
procam_add_test(NAME vision_atomic_file_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/atomic_file_test.cpp
  LIBS procam_vision)

# A command's outputs together or not at all (vision/output_set.hpp).
procam_add_test(NAME vision_output_set_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/output_set_test.cpp
  LIBS procam_vision)
