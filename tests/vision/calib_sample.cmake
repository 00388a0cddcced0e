# The shared sample's loader: a damaged sample fails the data tests, an absent one skips them.
procam_add_test(NAME calib_sample_test LABEL unit TIMEOUT 60
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_sample_test.cpp
                LIBS calib_test_sample procam_vision)
