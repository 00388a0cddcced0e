# procam_add_test(NAME <name> LABEL <unit|sim|data|hw|bench> SOURCES <...> [LIBS <...>]
#                 [PCH console])
#
# One GoogleTest executable registered as one CTest test carrying its label. Exit code 77 means
# "skipped" (a hardware test without its device, a data test without ../shared). Benchmarks use
# Google Benchmark's main instead of GoogleTest's and are excluded from the test command by label.
# Test code itself is compiled at -O1 in the CI build (RelWithDebInfo): the code under test is
# the libraries, at -O2; a test translation unit compiles about 23 % faster at -O1 (measured on
# three of the heaviest, GCC 12) and -O0 is no faster. Files whose own loops are heavy ask for
# -O2 themselves (render's reference models). Benchmarks keep the build's flags.
set(PROCAM_TEST_OPT "$<$<CONFIG:RelWithDebInfo>:-O1>")

function(procam_add_test)
  cmake_parse_arguments(T "" "NAME;LABEL;TIMEOUT;PCH" "SOURCES;LIBS" ${ARGN})
  if(NOT T_NAME OR NOT T_LABEL OR NOT T_SOURCES)
    message(FATAL_ERROR "procam_add_test needs NAME, LABEL and SOURCES")
  endif()
  if(NOT T_LABEL MATCHES "^(unit|sim|data|hw|bench)$")
    message(FATAL_ERROR "procam_add_test(${T_NAME}): unknown label '${T_LABEL}'")
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  if(T_LABEL STREQUAL "bench")
    procam_use_pch(${T_NAME} cv)  # Google Benchmark, not GoogleTest (nor the console set)
    target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} benchmark::benchmark_main)
  else()
    if(NOT T_PCH)
      set(T_PCH test)
    endif()
    procam_use_pch(${T_NAME} ${T_PCH})
    target_compile_options(${T_NAME} PRIVATE ${PROCAM_TEST_OPT})
    target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} procam_test_support GTest::gtest GTest::gmock)
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES
    LABELS ${T_LABEL}
    SKIP_RETURN_CODE 77
    TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "PROCAM_SHARED=${PROCAM_SHARED_DIR};PROCAM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endfunction()

# procam_add_test_support(<target> <source>... [LIBS <...>] [PCH console])
# Code several test programs share (fixtures, reference models), compiled once into a library
# they link instead of into each of them.
function(procam_add_test_support target)
  cmake_parse_arguments(S "" "PCH" "LIBS" ${ARGN})
  if(NOT S_PCH)
    set(S_PCH test)
  endif()
  add_library(${target} STATIC ${S_UNPARSED_ARGUMENTS})
  procam_use_pch(${target} ${S_PCH})
  target_compile_options(${target} PRIVATE ${PROCAM_TEST_OPT})
  target_link_libraries(${target} PUBLIC ${S_LIBS} procam_test_support GTest::gtest GTest::gmock)
endfunction()

# procam_add_library(<target> <folder> [RECURSE] [PCH std|cv])
# A library from every .cpp in <folder>; an INTERFACE library while the folder has none yet.
# PCH: which precompiled set it reuses (ProcamPch.cmake): std for the layers that may use only
# the standard library, cv (the default) for the others.
function(procam_add_library target folder)
  cmake_parse_arguments(L "RECURSE" "PCH" "" ${ARGN})
  if(NOT L_PCH)
    set(L_PCH cv)
  endif()
  if(L_RECURSE)
    file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${folder}/*.cpp)
  else()
    file(GLOB srcs CONFIGURE_DEPENDS ${folder}/*.cpp)
  endif()
  if(srcs)
    add_library(${target} STATIC ${srcs})
    procam_use_pch(${target} ${L_PCH})
    if(PROCAM_UNITY)
      # A unity file #includes the sources, so GCC takes a class defined in one of them for a
      # header's and warns about its fields of file-local types: not a problem in a .cpp's Impl.
      set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
      # GCC 12 inlines across the joined files and reports impossible std::string sizes there
      # (the same false -Wstringop-overflow as the release build's, CMakeLists.txt).
      # Both are GCC's own flags (clang has neither warning and reports the flags as unknown).
      target_compile_options(${target} PRIVATE
                             "$<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage;-Wno-error=stringop-overflow>")
    endif()
    set(PROCAM_LIB_SCOPE PUBLIC PARENT_SCOPE)
  else()
    add_library(${target} INTERFACE)
    set(PROCAM_LIB_SCOPE INTERFACE PARENT_SCOPE)
  endif()
endfunction()
