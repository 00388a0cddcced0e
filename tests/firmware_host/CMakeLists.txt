# Tests for firmware_host/ (see cmake/ProcamTest.cmake for procam_add_test).
