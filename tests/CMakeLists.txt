add_library(procam_test_support STATIC support/test_main.cpp support/test_paths.cpp support/temp_dir.cpp
            support/run_command.cpp)
target_link_libraries(procam_test_support PUBLIC GTest::gtest)
procam_use_pch(procam_test_support test)
target_compile_options(procam_test_support PRIVATE ${PROCAM_TEST_OPT})

add_subdirectory(sched)
add_subdirectory(vision)
add_subdirectory(drivers)
add_subdirectory(render)
add_subdirectory(hw)
add_subdirectory(firmware_host)
add_subdirectory(layering)
