# libFuzzer targets (docs/testing.md, "Fuzzing"): fuzz/fuzz_<name>.cpp → fuzz_<name>, seed corpus
# in fuzz/corpus/<name>/. Built only with -DARMTRACK_FUZZ=ON (clang), normally with ASan+UBSan.
function(armtrack_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} armtrack_warnings)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

armtrack_fuzz_target(decoder armtrack::protocol)
armtrack_fuzz_target(config_json armtrack::arm armtrack::train armtrack::calib armtrack::noise
  armtrack::sim armtrack::io)
armtrack_fuzz_target(recording_files armtrack::io)
armtrack_fuzz_target(firmware_menu armtrack::sim armtrack::firmware)
armtrack_fuzz_target(http_server armtrack::live)
