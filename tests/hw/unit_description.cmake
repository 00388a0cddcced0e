# Unit descriptions (hw/unit_description): the shipped units, the bad-file corpus in bad_units/,
# the plan rules I4-I7 reached through unit files, and the simulated office a unit names.
procam_add_test(NAME hw_unit_description_tests LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_unit_description.cpp
          ${CMAKE_CURRENT_LIST_DIR}/test_bad_units.cpp
          ${CMAKE_CURRENT_LIST_DIR}/test_unit_plan_rules.cpp
          ${CMAKE_CURRENT_LIST_DIR}/test_unit_simulation.cpp
  LIBS procam_hw)
