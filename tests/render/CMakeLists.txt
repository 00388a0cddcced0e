# Tests for render/: each tests/render/*.cmake file declares one group of tests with procam_add_test
# (cmake/ProcamTest.cmake), so separate pieces of work never edit the same file.
# Support code several test programs share, compiled once. The CPU references (ray casting
# through the same models, the simulated light path) run millions of glm operations: -O2 even in
# Debug and sanitizer builds (make asan; the instrumentation stays), or the blend test runs past
# its time limit there.
procam_add_test_support(render_test_support ${CMAKE_CURRENT_SOURCE_DIR}/render_test_support.cpp
                        ${CMAKE_CURRENT_SOURCE_DIR}/light_path.cpp LIBS procam_render)
# (Without the tests' precompiled headers, which are built at the tests' -O1: GCC takes a
# precompiled header only at the level it was made with.)
target_compile_options(render_test_support PRIVATE -O2)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/render_test_support.cpp
                            ${CMAKE_CURRENT_SOURCE_DIR}/light_path.cpp
                            PROPERTIES SKIP_PRECOMPILE_HEADERS ON)

file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS parts)
  include(${part})
endforeach()
