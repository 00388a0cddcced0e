# Every quoted #include of the tree against the layer table in docs/ARCHITECTURE.md (or the file
# named by PROCAM_LAYER_TABLE), and self-tests on synthetic trees that prove the checker can fail.
# It reads sources, links no project library, so a layering mistake cannot stop it from building.
procam_add_test(NAME layering_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/layer_table.cpp
          ${CMAKE_CURRENT_LIST_DIR}/layering_test.cpp)
