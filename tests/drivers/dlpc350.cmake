# DLPC350: message layouts (unit), plan -> LUT (unit), the driver against the simulated controller
# (sim), and a real controller on USB (hw: skips with 77 when none is attached).
procam_add_test(NAME dlpc350_protocol_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/dlpc350_protocol_test.cpp
                LIBS procam_drivers)
procam_add_test(NAME dlpc350_sequence_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/dlpc350_sequence_test.cpp
                LIBS procam_drivers)
procam_add_test(NAME dlpc350_sim_test LABEL sim
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/dlpc350_sim_test.cpp
                LIBS procam_hw_sim procam_drivers)
procam_add_test(NAME dlpc350_hw_test LABEL hw
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/dlpc350_hw_test.cpp
                LIBS procam_drivers)
