# Tests for sched/ (see cmake/ProcamTest.cmake for procam_add_test).
