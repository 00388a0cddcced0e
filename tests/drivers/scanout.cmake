# Scanout: plane-to-channel packing and mode names (unit); a real KMS output (hw: skips with 77).
procam_add_test(NAME scanout_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/scanout_test.cpp
                LIBS procam_drivers)
procam_add_test(NAME kms_hw_test LABEL hw
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/kms_hw_test.cpp
                LIBS procam_drivers)
procam_add_test(NAME device_inventory_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/device_inventory_test.cpp
                LIBS procam_drivers)
