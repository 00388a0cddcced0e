# firmware_host: the unit as libraries, one room a folder, each a target that links only what it
# may use (docs/ARCHITECTURE.md has the table; tests/layering checks every #include against it).
# Lower rooms first: a target can only link what is already defined above it.

# The unit core: the plan runner, capture verdicts, the task table, the hardware unit over the
# real drivers, and the types every unit and stage share (unit_types.hpp).
procam_add_library(procam_unit ${CMAKE_CURRENT_SOURCE_DIR}/unit)
target_link_libraries(procam_unit PUBLIC procam_hw procam_drivers procam_vision procam_sched)

# Rig calibration: cameras and projectors of a unit from board views and codes.
procam_add_library(procam_rig_calibration ${CMAKE_CURRENT_SOURCE_DIR}/rig_calibration)
target_link_libraries(procam_rig_calibration PUBLIC procam_unit procam_hw procam_vision)

# The display-surface model: scans, fusion, sparse updates, autocalibration.
procam_add_library(procam_surface_model ${CMAKE_CURRENT_SOURCE_DIR}/surface_model)
target_link_libraries(procam_surface_model PUBLIC procam_rig_calibration procam_unit
                                                  procam_render procam_vision)

# The display: the renderer's frames for the unit's projectors, packed with the code planes.
procam_add_library(procam_display ${CMAKE_CURRENT_SOURCE_DIR}/display)
target_link_libraries(procam_display PUBLIC procam_rig_calibration procam_unit procam_render)

# Head trackers: fixed, UDP, and what both ends of the datagram share.
procam_add_library(procam_tracker ${CMAKE_CURRENT_SOURCE_DIR}/tracker)
target_link_libraries(procam_tracker PUBLIC procam_hw procam_sched)

# The simulated unit: the unit core over hw/sim's devices, its fault switches, the simulated
# technician and viewer.
procam_add_library(procam_sim_unit ${CMAKE_CURRENT_SOURCE_DIR}/sim_unit)
target_link_libraries(procam_sim_unit PUBLIC procam_unit procam_rig_calibration procam_tracker
                                             procam_hw_sim procam_render)

# Ground truth from the simulation: linked by tests and the simulated job's report, never by the
# hardware path.
procam_add_library(procam_ground_truth ${CMAKE_CURRENT_SOURCE_DIR}/ground_truth)
target_link_libraries(procam_ground_truth PUBLIC procam_surface_model procam_display
                                                 procam_rig_calibration procam_hw_sim procam_render)

# Command-line parsing shared by the programs, over Debian's CLI11 (header-only; only the
# parser's own sources include it).
find_package(CLI11 CONFIG REQUIRED)
procam_add_library(procam_cli ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(procam_cli PUBLIC procam_vision procam_sched PRIVATE CLI11::CLI11)

# The diagnostics console: HTTP from Debian's cpp-httplib, JSON from nlohmann, its page embedded
# at build time.
procam_add_library(procam_console ${CMAKE_CURRENT_SOURCE_DIR}/console)
target_link_libraries(procam_console PUBLIC procam_surface_model procam_display procam_unit
                                            procam_hw PkgConfig::HTTPLIB
                                            nlohmann_json::nlohmann_json)
include(${CMAKE_CURRENT_SOURCE_DIR}/console/embed_assets.cmake)

# The programs' log: spdlog's default logger on stderr or, when systemd runs the program, the
# journal (libsystemd, for spdlog's systemd sink; only the logging library links it).
find_package(spdlog CONFIG REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
procam_add_library(procam_logging ${CMAKE_CURRENT_SOURCE_DIR}/logging PCH std)
target_link_libraries(procam_logging PUBLIC spdlog::spdlog PRIVATE PkgConfig::SYSTEMD)

# The daemon: what every mode shares (output folder, report, signals, the scan of projectors)
# and hardware mode over the real drivers.
procam_add_library(procam_daemon ${CMAKE_CURRENT_SOURCE_DIR}/daemon)
target_link_libraries(procam_daemon PUBLIC procam_console procam_surface_model procam_display
                                           procam_tracker procam_rig_calibration procam_unit
                                           procam_cli procam_logging)

# The simulated job (procamd --simulate): the daemon's stages on the simulated unit, measured
# against the simulation's truth, and the console over it.
procam_add_library(procam_sim_job ${CMAKE_CURRENT_SOURCE_DIR}/sim_job)
target_link_libraries(procam_sim_job PUBLIC procam_daemon procam_sim_unit procam_ground_truth
                                            procam_console procam_logging)

# Everything the programs link, for tests that drive a whole job.
add_library(procam_host INTERFACE)
target_link_libraries(procam_host INTERFACE procam_sim_job procam_daemon)

# The command-line tool: every file in procam/commands/ registers one subcommand, so they are
# compiled into the executable itself (a static library would drop the registrations).
file(GLOB PROCAM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/procam/commands/*.cpp)
add_executable(procam procam/main.cpp ${PROCAM_COMMAND_SOURCES})
procam_use_pch(procam cv)
target_link_libraries(procam PRIVATE procam_daemon procam_console procam_tracker procam_cli)

file(GLOB PROCAMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/procamd/*.cpp)
add_executable(procamd ${PROCAMD_SOURCES})
procam_use_pch(procamd cv)
target_link_libraries(procamd PRIVATE procam_sim_job procam_daemon procam_logging)
