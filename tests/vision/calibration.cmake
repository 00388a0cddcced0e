# Calibration and triangulation (issue 4).
procam_add_test(NAME calib_camera_data_test LABEL data TIMEOUT 120
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_camera_data_test.cpp LIBS procam_vision)
add_library(calib_test_synthetic STATIC ${CMAKE_CURRENT_LIST_DIR}/calib_synthetic.cpp)
target_link_libraries(calib_test_synthetic PUBLIC procam_vision)
procam_add_test(NAME calib_synthetic_test LABEL unit TIMEOUT 300
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_synthetic_test.cpp
                LIBS calib_test_synthetic procam_vision)
procam_add_test(NAME calib_projector_data_test LABEL data TIMEOUT 300
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_projector_data_test.cpp
                LIBS calib_test_sample procam_vision)
procam_add_test(NAME triangul_test LABEL unit TIMEOUT 120
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/triangul_test.cpp
                LIBS calib_test_synthetic procam_vision)
procam_add_test(NAME triangul_bench LABEL bench
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/triangul_bench.cpp
                LIBS calib_test_synthetic procam_vision)
procam_add_test(NAME camera_model_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/camera_model_test.cpp LIBS procam_vision)
procam_add_test(NAME calib_io_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_io_test.cpp
                LIBS calib_test_synthetic procam_vision)
procam_add_test(NAME calib_device_pose_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_device_pose_test.cpp
                LIBS calib_test_synthetic procam_vision)
procam_add_test(NAME triangul_io_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/triangul_io_test.cpp LIBS procam_vision)
find_package(Ceres REQUIRED)
procam_add_test(NAME camera_model_autodiff_test LABEL unit
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/camera_model_autodiff_test.cpp
                LIBS procam_vision Ceres::ceres)
