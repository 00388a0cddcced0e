# Precompiled headers for the heavy headers every target parses again: the standard library,
# OpenCV's core and GoogleTest cost 1-2 s a translation unit on GCC 12, more than most of our own
# files, and cpp-httplib (with OpenSSL's headers) 4-6 s more. Four precompiled sets, each built
# once and reused by every target of its kind, so the layers keep their meaning: sched and
# drivers (which may use the standard library only) get the standard set, the other libraries the
# OpenCV set, tests and benchmarks the test set, the console's tests the test set with the HTTP
# and JSON libraries.
option(PROCAM_PCH "Precompile the standard, OpenCV and GoogleTest headers" ON)

set(PROCAM_PCH_STD <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstring>
    <expected> <functional> <map> <memory> <mutex> <optional> <span> <string> <string_view>
    <thread> <utility> <vector>)
set(PROCAM_PCH_CV ${PROCAM_PCH_STD} <opencv2/core.hpp>)
set(PROCAM_PCH_TEST ${PROCAM_PCH_CV} <gtest/gtest.h>)
set(PROCAM_PCH_CONSOLE ${PROCAM_PCH_TEST} <httplib.h> <nlohmann/json.hpp>)

# The console's libraries, found here because the console set is built with them.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)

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
  # Built like the tests that reuse it (ProcamTest.cmake's -O1): GCC takes a precompiled header
  # only from the same optimisation level.
  target_compile_options(procam_pch_test PRIVATE "$<$<CONFIG:RelWithDebInfo>:-O1>")
  add_library(procam_pch_console STATIC ${stub})
  target_include_directories(procam_pch_console SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(procam_pch_console PRIVATE GTest::gtest PkgConfig::HTTPLIB
                                                   nlohmann_json::nlohmann_json)
  target_precompile_headers(procam_pch_console PRIVATE ${PROCAM_PCH_CONSOLE})
  target_compile_options(procam_pch_console PRIVATE "$<$<CONFIG:RelWithDebInfo>:-O1>")
endif()

# procam_use_pch(<target> std|cv|test|console)
function(procam_use_pch target kind)
  if(PROCAM_PCH)
    target_precompile_headers(${target} REUSE_FROM procam_pch_${kind})
  endif()
endfunction()
