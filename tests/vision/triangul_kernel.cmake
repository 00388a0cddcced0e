# The triangulation table's ray-ray kernels: generic against AVX2+FMA, and triangul_test (declared
# in calibration.cmake) once more per kernel, chosen through PROCAM_TRIANGULATION_KERNEL (the
# plain run takes the CPU's best). A kernel this build or CPU lacks makes its run skip (77).
procam_add_test(NAME triangul_kernel_test LABEL unit TIMEOUT 300
                SOURCES ${CMAKE_CURRENT_LIST_DIR}/triangul_kernel_test.cpp
                LIBS calib_test_synthetic procam_vision)
if(TARGET triangul_test)
  foreach(kernel generic avx2)
    add_test(NAME triangul_test_${kernel} COMMAND triangul_test)
    set_tests_properties(triangul_test_${kernel} PROPERTIES
      LABELS unit
      SKIP_RETURN_CODE 77
      TIMEOUT 120
      ENVIRONMENT "PROCAM_TRIANGULATION_KERNEL=${kernel};PROCAM_SHARED=${PROCAM_SHARED_DIR};PROCAM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endforeach()
endif()
