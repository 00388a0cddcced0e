# procam_hw_sim: the simulated office and simulated devices behind the driver interfaces.
procam_add_library(procam_hw_sim ${CMAKE_CURRENT_SOURCE_DIR} RECURSE)
target_link_libraries(procam_hw_sim ${PROCAM_LIB_SCOPE} procam_hw procam_drivers procam_vision
                      procam_sched)
