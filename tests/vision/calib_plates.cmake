# Why the shipped calibration of the shared sample bends its plates (issue 4): convention
# hypotheses tried on the plates. Its own binary: it decodes the sample itself, and the other data
# tests of the sample already fill their time limit on a loaded machine.
procam_add_test(NAME calib_plate_hypotheses_test LABEL data TIMEOUT 900
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_plate_hypotheses_test.cpp
                LIBS calib_test_sample procam_vision)
