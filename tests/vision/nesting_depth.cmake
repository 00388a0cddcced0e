# The depth scanners that guard the recursive parsers (vision/nesting_depth.hpp).
procam_add_test(NAME vision_nesting_depth_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/nesting_depth_test.cpp
  LIBS procam_vision)
