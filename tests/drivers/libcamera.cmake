# libcamera capture on a real camera (hw: skips with 77 when libcamera sees none).
procam_add_test(NAME libcamera_hw_test LABEL hw
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/libcamera_hw_test.cpp
                LIBS procam_drivers)
