# Tests for hw/ (see cmake/ProcamTest.cmake for procam_add_test).
