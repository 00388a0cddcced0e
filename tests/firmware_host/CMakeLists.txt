# Tests for firmware_host/: each tests/firmware_host/*.cmake file declares one group of tests with procam_add_test
# (cmake/ProcamTest.cmake), so separate pieces of work never edit the same file.
file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS parts)
  include(${part})
endforeach()
