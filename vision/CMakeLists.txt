# procam_vision: pure algorithms on images (OpenCV); includes nothing of ours.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
procam_add_library(procam_vision ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(procam_vision ${PROCAM_LIB_SCOPE} ${OpenCV_LIBS})
target_include_directories(procam_vision SYSTEM ${PROCAM_LIB_SCOPE} ${OpenCV_INCLUDE_DIRS})
