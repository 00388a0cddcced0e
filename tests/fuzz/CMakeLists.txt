# libFuzzer harnesses (docs/limits.md, "Fuzzing"): one file each, calling a reader procam uses on
# the fuzzer's bytes. Built only with PROCAM_FUZZ (the fuzz preset: clang 16, ASan and UBSan);
# `make fuzz` builds procam_fuzzers and runs each on its seed corpus (corpus/<name>/, dictionary
# dict/<name>.dict where there is one) for a fixed budget.
#
# procam_add_fuzzer(<name> LIBS <...>): tests/fuzz/<name>.cpp linked with libFuzzer's main.
add_custom_target(procam_fuzzers)
function(procam_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(procam_fuzzers ${name})
endfunction()

procam_add_fuzzer(fuzz_unit LIBS procam_hw)
procam_add_fuzzer(fuzz_installation LIBS procam_hw_sim)
target_compile_definitions(fuzz_installation PRIVATE PROCAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
procam_add_fuzzer(fuzz_calibration LIBS procam_vision)
procam_add_fuzzer(fuzz_unit_calibration LIBS procam_rig_calibration)
procam_add_fuzzer(fuzz_sequence LIBS procam_cli)
procam_add_fuzzer(fuzz_ply LIBS procam_vision)
procam_add_fuzzer(fuzz_obj LIBS procam_render)
procam_add_fuzzer(fuzz_gltf LIBS procam_render)
procam_add_fuzzer(fuzz_tracker_datagram LIBS procam_tracker)
procam_add_fuzzer(fuzz_tracker_path LIBS procam_tracker)
procam_add_fuzzer(fuzz_console_http LIBS procam_console)
procam_add_fuzzer(fuzz_console_action LIBS procam_console)
