# The display-surface model (issue 5): reflectance, registration, change detection,
# simplification. Synthetic scenes with exact geometry live in model_scene.
add_library(model_test_scene STATIC ${CMAKE_CURRENT_LIST_DIR}/model_scene.cpp)
target_link_libraries(model_test_scene PUBLIC procam_vision)
foreach(t simplify registration change_detection reflectance)
  procam_add_test(NAME vision_${t}_test LABEL unit TIMEOUT 120
                  SOURCES ${CMAKE_CURRENT_LIST_DIR}/${t}_test.cpp
                  LIBS model_test_scene procam_vision)
endforeach()

# Benchmarks: registration needs nothing else; simplification compares with meshoptimizer (a
# benchmark dependency, scripts/packages.txt), built only where it is installed.
procam_add_test(NAME vision_registration_bench LABEL bench
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/registration_bench.cpp
                LIBS model_test_scene procam_vision)
find_path(MESHOPTIMIZER_INCLUDE meshoptimizer.h)
find_library(MESHOPTIMIZER_LIB meshoptimizer)
if(MESHOPTIMIZER_INCLUDE AND MESHOPTIMIZER_LIB)
  procam_add_test(NAME vision_simplify_bench LABEL bench
                  SOURCES ${CMAKE_CURRENT_LIST_DIR}/simplify_bench.cpp
                  LIBS model_test_scene procam_vision ${MESHOPTIMIZER_LIB})
  # The comparison's figures (docs/surface_model.md) for meshoptimizer's side; procam's side is
  # vision_simplify_test, which is built everywhere.
  procam_add_test(NAME vision_simplify_meshopt_test LABEL unit TIMEOUT 120
                  SOURCES ${CMAKE_CURRENT_LIST_DIR}/simplify_meshopt_test.cpp
                  LIBS model_test_scene procam_vision ${MESHOPTIMIZER_LIB})
else()
  message(STATUS "meshoptimizer not found: vision_simplify_bench not built")
endif()
