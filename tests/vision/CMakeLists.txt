# Tests for vision/ (see cmake/ProcamTest.cmake for procam_add_test).
