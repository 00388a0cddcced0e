# Tests for vision/: each tests/vision/*.cmake file declares one group of tests with procam_add_test
# (cmake/ProcamTest.cmake), so separate pieces of work never edit the same file.
# Support code several test programs share, compiled once.
procam_add_test_support(calib_test_sample ${CMAKE_CURRENT_SOURCE_DIR}/calib_sample.cpp
                        LIBS procam_vision)

file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS parts)
  include(${part})
endforeach()
