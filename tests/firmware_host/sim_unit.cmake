# The simulated unit (firmware_host/unit/sim_unit*): the whole chain on the simulated clock with
# its faults (sim), one simulated hour of it (sim, its own executable: it takes minutes on a busy
# machine), and the CPU frame composer and the unit's code set (unit).
procam_add_test(NAME sim_unit_test LABEL sim
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim_unit_test.cpp
                LIBS procam_host)
procam_add_test(NAME sim_unit_long_test LABEL sim TIMEOUT 1800
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim_unit_long_test.cpp
                LIBS procam_host)
procam_add_test(NAME sim_unit_composer_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim_unit_composer_test.cpp
                LIBS procam_host)
