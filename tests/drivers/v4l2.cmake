# V4L2 capture: the real camera code on the ioctl-level simulated node (sim), frame/trigger
# matching (unit), and a real /dev/video* (hw: skips with 77 when there is none).
procam_add_test(NAME v4l2_sim_test LABEL sim
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/v4l2_sim_test.cpp
                LIBS procam_hw_sim procam_drivers)
procam_add_test(NAME frame_matcher_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/frame_matcher_test.cpp
                LIBS procam_drivers)
procam_add_test(NAME v4l2_hw_test LABEL hw
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/v4l2_hw_test.cpp
                LIBS procam_drivers)
procam_add_test(NAME capture_chain_sim_test LABEL sim
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/capture_chain_sim_test.cpp
                LIBS procam_hw_sim procam_drivers)
