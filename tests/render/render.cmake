# Tests of render/ (issue 7); they run on Mesa's llvmpipe in CI through a surfaceless EGL display.
# The blend test's CPU reference runs millions of glm operations: -O2 even in Debug and sanitizer
# builds, as the support library (tests/render/CMakeLists.txt).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/blend_test.cpp
                            PROPERTIES COMPILE_OPTIONS -O2 SKIP_PRECOMPILE_HEADERS ON)
procam_add_test(NAME render_pass2_tests LABEL unit TIMEOUT 120
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/pass2_reference_test.cpp
  LIBS render_test_support procam_render)
procam_add_test(NAME render_packing_tests LABEL unit TIMEOUT 60
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/packing_test.cpp
  LIBS render_test_support procam_render)
# Under the sanitizers (a Debug build with ASan and UBSan) the blend test's CPU reference still
# takes about 40 times its RelWithDebInfo CPU time (5 s there), hence the longer limit.
if(PROCAM_SANITIZE)
  set(RENDER_BLEND_TIMEOUT 1200)
else()
  set(RENDER_BLEND_TIMEOUT 120)
endif()
procam_add_test(NAME render_blend_tests LABEL unit TIMEOUT ${RENDER_BLEND_TIMEOUT}
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/blend_test.cpp
  LIBS render_test_support procam_render)
# End to end through a simulated light path on Figure 7, and stereo on the same path.
procam_add_test(NAME render_e2e_tests LABEL unit TIMEOUT 240
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/end_to_end_test.cpp ${CMAKE_CURRENT_LIST_DIR}/stereo_test.cpp
  LIBS render_test_support procam_render)
# Mesh files: glTF scenes written by the test itself with tinygltf's writer, PLY through vision.
procam_add_test(NAME render_gltf_tests LABEL unit TIMEOUT 60
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/gltf_test.cpp ${CMAKE_CURRENT_LIST_DIR}/mesh_ply_test.cpp
  LIBS render_test_support procam_render)
# The seed's scale on the software renderer: two-pass frames vs the scene again per projector.
procam_add_test(NAME render_bench LABEL bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/render_bench.cpp
  LIBS render_test_support procam_render)
