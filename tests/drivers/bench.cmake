# Benchmarks of the drivers' frequent paths (label bench: not run by the test command).
procam_add_test(NAME drivers_bench LABEL bench
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/drivers_bench.cpp
                LIBS procam_hw_sim procam_drivers)
