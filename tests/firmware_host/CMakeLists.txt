# Tests for firmware_host/: each tests/firmware_host/*.cmake file declares one group of tests with procam_add_test
# (cmake/ProcamTest.cmake), so separate pieces of work never edit the same file.
# Support code several test programs share, compiled once.
procam_add_test_support(console_test_support ${CMAKE_CURRENT_SOURCE_DIR}/console_test_support.cpp
                        LIBS procam_host PCH console)
procam_add_test_support(display_test_support ${CMAKE_CURRENT_SOURCE_DIR}/display_test_support.cpp
                        LIBS procam_display procam_hw_sim)

file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS parts)
  include(${part})
endforeach()
