# procam_vision: pure algorithms on images (OpenCV); includes nothing of ours.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(nanoflann REQUIRED)
# Ceres Solver: the calibration refinements (calib_joint, calib_rig_bundle).
find_package(Ceres REQUIRED)
procam_add_library(procam_vision ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(procam_vision ${PROCAM_LIB_SCOPE} ${OpenCV_LIBS})
target_link_libraries(procam_vision PRIVATE nanoflann::nanoflann Ceres::ceres)
target_include_directories(procam_vision SYSTEM ${PROCAM_LIB_SCOPE} ${OpenCV_INCLUDE_DIRS})

# The triangulation table's AVX2+FMA ray-ray kernel (vision/triangulation_avx2.cpp): only that file
# gets -mavx2 -mfma, and the table takes it at run time where the CPU has both
# (vision/triangulation_kernel.cpp), so the library still runs on any x86-64 and builds elsewhere
# (ARM keeps the universal-intrinsics kernel).
include(CheckCXXSourceCompiles)
set(PROCAM_TRIANGULATION_AVX2 0)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma")
  check_cxx_source_compiles([[
    #include <immintrin.h>
    int main() {
      __m256d a = _mm256_set1_pd(1.0);
      a = _mm256_fmadd_pd(a, a, a);
      return __builtin_cpu_supports("avx2") && _mm256_cvtsd_f64(a) > 0 ? 0 : 1;
    }]] PROCAM_HAVE_AVX2_FMA_FLAGS)
  unset(CMAKE_REQUIRED_FLAGS)
  if(PROCAM_HAVE_AVX2_FMA_FLAGS)
    set(PROCAM_TRIANGULATION_AVX2 1)
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/triangulation_avx2.cpp
                                PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma"
                                           SKIP_PRECOMPILE_HEADERS ON)
  endif()
endif()
target_compile_definitions(procam_vision PRIVATE PROCAM_TRIANGULATION_AVX2=${PROCAM_TRIANGULATION_AVX2})
message(STATUS "triangulation table AVX2+FMA kernel: ${PROCAM_TRIANGULATION_AVX2}")

# The decoders' per-pixel loops (vision/decode_kernels.cpp) are written to be vectorised by the
# compiler; GCC 12 at -O2 (the CI and job build) leaves them scalar (its very-cheap cost model
# refuses loops that need a tail), which made the hidden scan's streaming decode several times
# slower in the job than in the release benchmark. -O3 for that file in every build; without
# the precompiled headers, which GCC 12 cannot use at another -O level.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/decode_kernels.cpp
                            PROPERTIES COMPILE_OPTIONS "-O3" SKIP_PRECOMPILE_HEADERS ON)
