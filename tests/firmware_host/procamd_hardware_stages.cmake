# Hardware mode's stages (host/hardware_technician, hardware_stages, hardware_display): the
# technician's board session over the simulated unit, and calibrate, scan and display through the
# HardwareUnit on the simulated office's devices (unit/sim_unit_devices.hpp).
procam_add_test(NAME procamd_hardware_technician_test LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/procamd_hardware_technician_test.cpp
  LIBS procam_host)
procam_add_test(NAME procamd_hardware_stages_test LABEL sim TIMEOUT 1200
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/procamd_hardware_stages_test.cpp
  LIBS procam_host)
