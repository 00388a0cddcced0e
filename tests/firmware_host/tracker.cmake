# The viewer's tracker sources (firmware_host/unit/tracker_*): formats, prediction and the UDP
# receiver without the programs; then `procam track-send` end to end against the receiver.
procam_add_test(NAME tracker_tests LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/tracker_test.cpp
  LIBS procam_host)
procam_add_test(NAME tracker_udp_tests LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/tracker_udp_test.cpp
  LIBS procam_host)
procam_add_test(NAME tracker_send_tests LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/tracker_send_test.cpp
  LIBS procam_host)
target_compile_definitions(tracker_send_tests PRIVATE PROCAM_BINARY="$<TARGET_FILE:procam>")
add_dependencies(tracker_send_tests procam)
