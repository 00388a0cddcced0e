# The unit's calibrate mode (firmware_host/unit/unit_calibration*, sim_calibration*,
# calibration_board_poses): the file format, and the whole calibration of the shipped office.
procam_add_test(NAME unit_calibration_io_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/unit_calibration_io_test.cpp
  LIBS procam_host)
procam_add_test(NAME unit_calibration_test LABEL sim TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/unit_calibration_test.cpp
  LIBS procam_host)
procam_add_test(NAME unit_calibration_accuracy_test LABEL sim TIMEOUT 900
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/unit_calibration_accuracy_test.cpp
  LIBS procam_host)
