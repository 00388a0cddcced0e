procam_add_test(NAME vision_model_cli_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/model_cli_test.cpp LIBS procam_vision)
target_compile_definitions(vision_model_cli_test PRIVATE PROCAM_BIN="$<TARGET_FILE:procam>")
add_dependencies(vision_model_cli_test procam)
