cmake_minimum_required(VERSION 3.25)
project(procam VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PROCAM_WERROR "Treat compiler warnings as errors" OFF)
set(PROCAM_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list (empty: none)")
set(PROCAM_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "The shared folder beside the checkout (datasets/ for tests labelled data)")

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(PROCAM_WERROR)
  add_compile_options(-Werror)
  # GCC 12 at -O3 reports -Wrestrict inside std::string concatenation that cannot happen (GCC
  # bugs 105329 and 105651, fixed in 13). Keep the warning visible but not fatal there, so the
  # release build for benchmarks is not stopped by the compiler's false positive. With the
  # standard headers precompiled (ProcamPch.cmake) GCC 12 inlines std::string's move into
  # std::unexpected differently and reports the same kind of impossible -Warray-bounds in
  # char_traits.h (GCC bug 105762): likewise visible, not fatal. At -O3 (the release preset) the
  # same inlining gives impossible sizes to -Wstringop-overflow, -Wstringop-overread and
  # -Waggressive-loop-optimizations inside std::string, std::vector and std::equal, and
  # -Wmaybe-uninitialized to a std::string member with a default initializer: not fatal there
  # only, so the CI build (-O2) still fails on them.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    add_compile_options(-Wno-error=restrict -Wno-error=array-bounds)
    add_compile_options("$<$<CONFIG:Release>:-Wno-error=stringop-overflow;-Wno-error=stringop-overread;-Wno-error=aggressive-loop-optimizations;-Wno-error=maybe-uninitialized>")
  endif()
endif()
if(PROCAM_SANITIZE)
  add_compile_options(-fsanitize=${PROCAM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${PROCAM_SANITIZE})
endif()

# Clang with GCC 12's standard library: libstdc++'s <expected> (used throughout) is declared only
# when __cpp_concepts >= 202002L. Clang 16 implements what it needs (P0848, conditionally trivial
# special members) but still reports 201907L; clang 14 and 15 do not, and cannot build procam.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  if(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 16)
    message(FATAL_ERROR "clang ${CMAKE_CXX_COMPILER_VERSION}: procam needs clang 16 or newer "
                        "(std::expected from libstdc++; Debian 12: clang-16)")
  endif()
  if(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 19)
    add_compile_options(-D__cpp_concepts=202002L -Wno-macro-redefined)
  endif()
endif()

# libFuzzer harnesses (tests/fuzz, docs/limits.md "Fuzzing"): every library is instrumented for
# coverage here, the harnesses link libFuzzer's main. The fuzz preset sets this with clang and
# the sanitizers.
option(PROCAM_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang)" OFF)
if(PROCAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PROCAM_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# LLVM's linker when installed (Debian's lld, in scripts/packages.txt): about a hundred programs
# link the same static libraries, and lld links one of the larger tests in 0.35 s against
# 1.35 s for GNU ld (measured, 2-vCPU VM).
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld PROCAM_HAVE_LLD)
if(PROCAM_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()

# ccache when installed: rebuilds of unchanged files (another build folder, a branch switched
# back) cost nothing. The sloppiness lets it cache the files that use the precompiled headers.
find_program(PROCAM_CCACHE ccache)
if(PROCAM_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${PROCAM_CCACHE})
  message(STATUS "compiler launcher: ${PROCAM_CCACHE}")
endif()

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
# Unity build of the libraries: each library's sources compiled in batches of eight, so the
# headers they share (OpenCV, the standard library, our own) are parsed and instantiated once a
# batch rather than once a file (cmake/ProcamTest.cmake). Tests and programs stay one file, one
# object.
option(PROCAM_UNITY "Compile each library's sources in unity batches of eight" ON)
include(ProcamPch)
include(ProcamTest)

# Headers are included by their path from the repository root ("sched/clock.hpp").
include_directories(${CMAKE_SOURCE_DIR})

enable_testing()
add_subdirectory(sched)
add_subdirectory(vision)
add_subdirectory(drivers)
add_subdirectory(render)
add_subdirectory(hw)
add_subdirectory(firmware_host)
add_subdirectory(tests)
if(PROCAM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
