# GPIO: trigger sink and frame-edge source on the simulated chip (sim), and a real chip (hw: set
# PROCAM_TEST_GPIO=chip:line to a line that is safe to toggle; skips with 77 otherwise).
procam_add_test(NAME gpio_sim_test LABEL sim
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/gpio_sim_test.cpp
                LIBS procam_hw_sim procam_drivers)
procam_add_test(NAME gpio_hw_test LABEL hw
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/gpio_hw_test.cpp
                LIBS procam_drivers)
