# procam_host: what the programs share (argument parsing, unit configuration, daemon parts:
# host/ the daemon's set-up, unit/ the unit's pipeline modes, console/ the diagnostics console).
file(GLOB_RECURSE PROCAM_HOST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/host/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/console/*.cpp)
add_library(procam_host STATIC ${PROCAM_HOST_SOURCES})
target_link_libraries(procam_host PUBLIC procam_hw_sim procam_hw procam_render procam_drivers
                                         procam_vision procam_sched)
# The diagnostics console (console/): HTTP from Debian's cpp-httplib, JSON from nlohmann, and its
# page embedded at build time.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(procam_host PUBLIC PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
include(${CMAKE_CURRENT_SOURCE_DIR}/console/embed_assets.cmake)

# The command-line tool: every file in procam/commands/ registers one subcommand, so they are
# compiled into the executable itself (a static library would drop the registrations).
file(GLOB PROCAM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/procam/commands/*.cpp)
add_executable(procam procam/main.cpp ${PROCAM_COMMAND_SOURCES})
target_link_libraries(procam PRIVATE procam_host)

file(GLOB PROCAMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/procamd/*.cpp)
add_executable(procamd ${PROCAMD_SOURCES})
target_link_libraries(procamd PRIVATE procam_host)
