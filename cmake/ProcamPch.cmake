# Precompiled headers for the heavy headers every target parses again: the standard library,
# OpenCV's core and GoogleTest cost 1-2 s a translation unit on GCC 12, more than most of our own
# files. Three precompiled sets, each built once and reused by every target of its kind, so the
# layers keep their meaning: sched and drivers (which may use the standard library only) get the
# standard set, the other libraries the OpenCV set, tests and benchmarks the test set.
option(PROCAM_PCH "Precompile the standard, OpenCV and GoogleTest headers" ON)

set(PROCAM_PCH_STD <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstring>
    <expected> <functional> <map> <memory> <mutex> <optional> <span> <string> <string_view>
    <thread> <utility> <vector>)
set(PROCAM_PCH_CV ${PROCAM_PCH_STD} <opencv2/core.hpp>)
set(PROCAM_PCH_TEST ${PROCAM_PCH_CV} <gtest/gtest.h>)

if(PROCAM_PCH)
  set(stub ${CMAKE_BINARY_DIR}/procam_pch_stub.cpp)
  file(WRITE ${stub} "// The translation unit the shared precompiled headers are built from.\n")
  add_library(procam_pch_std STATIC ${stub})
  target_precompile_headers(procam_pch_std PRIVATE ${PROCAM_PCH_STD})
  add_library(procam_pch_cv STATIC ${stub})
  target_include_directories(procam_pch_cv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_precompile_headers(procam_pch_cv PRIVATE ${PROCAM_PCH_CV})
  add_library(procam_pch_test STATIC ${stub})
  target_include_directories(procam_pch_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(procam_pch_test PRIVATE GTest::gtest)
  target_precompile_headers(procam_pch_test PRIVATE ${PROCAM_PCH_TEST})
endif()

# procam_use_pch(<target> std|cv|test)
function(procam_use_pch target kind)
  if(PROCAM_PCH)
    target_precompile_headers(${target} REUSE_FROM procam_pch_${kind})
  endif()
endfunction()
