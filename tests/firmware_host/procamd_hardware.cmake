# procamd's hardware mode (firmware_host/unit/hardware_unit, firmware_host/host/hardware_run):
# against hw/sim's protocol-level simulated devices, the refusal on a machine without devices,
# and timing mode on a real unit.
procam_add_test(NAME procamd_hardware_sim_test LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/procamd_hardware_sim_test.cpp
  LIBS procam_host)
procam_add_test(NAME procamd_hardware_cli_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/procamd_hardware_cli_test.cpp)
target_compile_definitions(procamd_hardware_cli_test PRIVATE PROCAMD_BIN="$<TARGET_FILE:procamd>")
add_dependencies(procamd_hardware_cli_test procamd)
procam_add_test(NAME procamd_hardware_hw_test LABEL hw
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/procamd_hardware_hw_test.cpp)
target_compile_definitions(procamd_hardware_hw_test PRIVATE PROCAMD_BIN="$<TARGET_FILE:procamd>")
add_dependencies(procamd_hardware_hw_test procamd)
