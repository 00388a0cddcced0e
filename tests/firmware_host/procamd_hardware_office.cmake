# Hardware mode in the simulated office (firmware_host/unit/sim_unit_devices): unit::HardwareUnit
# on office1998.yaml through the real drivers, against the SimUnit's office and its truth.
procam_add_test(NAME procamd_hardware_office_test LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/procamd_hardware_office_test.cpp
  LIBS procam_host)
