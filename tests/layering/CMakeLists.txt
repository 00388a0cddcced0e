# Tests of the layer table (docs/ARCHITECTURE.md): each tests/layering/*.cmake file declares one
# group of tests with procam_add_test (cmake/ProcamTest.cmake), as in the other test folders.
file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS parts)
  include(${part})
endforeach()
