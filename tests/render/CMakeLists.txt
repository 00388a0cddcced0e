# Tests for render/ (see cmake/ProcamTest.cmake for procam_add_test).
