# Tests for drivers/ (see cmake/ProcamTest.cmake for procam_add_test).
