# The diagnostics console (firmware_host/console/, docs/console.md).
procam_add_test(NAME console_unit_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_unit_test.cpp LIBS procam_host PCH console)

procam_add_test(NAME console_api_test LABEL sim
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_api_test.cpp LIBS console_test_support PCH console)
target_compile_definitions(console_api_test PRIVATE PROCAM_BIN="$<TARGET_FILE:procam>")
add_dependencies(console_api_test procam)

# Scan (decode, model, pictures), calibrate and the USB error count: a unit of their own, so the
# endpoint tests above stay short and the two run in parallel.
procam_add_test(NAME console_actions_test LABEL sim TIMEOUT 600
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_actions_test.cpp LIBS console_test_support PCH console)

procam_add_test(NAME console_browser_test LABEL sim TIMEOUT 400
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_browser_test.cpp LIBS procam_host PCH console)
target_compile_definitions(console_browser_test PRIVATE
  CONSOLE_ARTEFACT_DIR="${CMAKE_CURRENT_BINARY_DIR}")

procam_add_test(NAME console_bench LABEL bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_bench.cpp LIBS procam_host)
target_compile_definitions(console_bench PRIVATE PROCAM_SOURCE_ROOT="${CMAKE_SOURCE_DIR}")

# The server as a hardened service (issue 20): raw sockets against the real server over a fixed
# backend (deadlines, connection caps, the global rate limit, Host, action auth, strict HTTP).
procam_add_test_support(console_socket_client ${CMAKE_CURRENT_LIST_DIR}/console_socket_client.cpp)
procam_add_test(NAME console_hardening_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_hardening_test.cpp
  LIBS procam_console console_socket_client PCH console)
target_compile_definitions(console_hardening_test PRIVATE PROCAMD_BIN="$<TARGET_FILE:procamd>")
add_dependencies(console_hardening_test procamd)

# The request parser, the rate limiter and the Host allow-list, without sockets.
procam_add_test(NAME console_http_test LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_http_test.cpp LIBS procam_console PCH console)

# The simulated unit's frame rate idle and under a request flood (a figure for docs/console.md).
procam_add_test(NAME console_flood_bench LABEL bench
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/console_flood_bench.cpp LIBS procam_host console_socket_client)
target_compile_definitions(console_flood_bench PRIVATE PROCAM_SOURCE_ROOT="${CMAKE_SOURCE_DIR}")
