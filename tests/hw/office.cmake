# The simulated office (hw/sim: installation files, scene, light transport, frame edges).
procam_add_test(NAME hw_office_bench LABEL bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/office_capture_bench.cpp
  LIBS procam_hw_sim)
target_compile_definitions(hw_office_bench PRIVATE PROCAM_SOURCE_ROOT="${CMAKE_SOURCE_DIR}")
procam_add_test(NAME hw_office_tests LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/office_installation_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/scene_raycast_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/office_frame_edges_test.cpp
  LIBS procam_hw_sim)
procam_add_test(NAME hw_light_transport_tests LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/light_transport_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/sensor_noise_test.cpp
  LIBS procam_hw_sim)
procam_add_test(NAME hw_light_decode_tests LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/light_decode_test.cpp
  LIBS procam_hw_sim)
