# The console's page and its assets, compiled into procam_console as byte arrays so procamd serves
# them with no files beside the binary and no network (issue 9). Included from
# firmware_host/CMakeLists.txt after procam_host exists; the bytes are regenerated whenever an
# asset changes (a build-time step, not a configure-time read).
file(GLOB PROCAM_CONSOLE_ASSETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/assets/*)
set(PROCAM_CONSOLE_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/console_assets_data.cpp)
add_custom_command(
  OUTPUT ${PROCAM_CONSOLE_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} "-DOUT=${PROCAM_CONSOLE_ASSETS_CPP}"
          "-DASSETS=${PROCAM_CONSOLE_ASSETS}" -P ${CMAKE_CURRENT_LIST_DIR}/embed_assets_script.cmake
  DEPENDS ${PROCAM_CONSOLE_ASSETS} ${CMAKE_CURRENT_LIST_DIR}/embed_assets_script.cmake
  COMMENT "Embedding the diagnostics console's page"
  VERBATIM)
target_sources(procam_console PRIVATE ${PROCAM_CONSOLE_ASSETS_CPP})
