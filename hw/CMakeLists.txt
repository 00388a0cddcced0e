# procam_hw: hardware descriptions (unit and installation files and their parsers).
procam_add_library(procam_hw ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(procam_hw ${PROCAM_LIB_SCOPE} procam_drivers procam_vision procam_sched
                      yaml-cpp)
add_subdirectory(sim)
