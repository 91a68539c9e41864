# The sanitizer and fuzz runs as tests of the default build (docs/testing.md): each step calls
# scripts/sanitize, which builds its own clang tree under this build folder. They run one at a
# time (RUN_SERIAL: a sanitizer build takes both cores) and can be left out with
# `ctest -LE 'sanitize|fuzz'`. ARMTRACK_FUZZ_SECONDS sets each fuzz target's run (default 60 s).
# Under a time budget (ARMTRACK_TIME_BUDGET_END, set by .ci/run) a step without the time it needs
# is skipped (exit 77), never left to overrun the CI limit.
find_program(ARMTRACK_CLANGXX clang++)
if(NOT ARMTRACK_CLANGXX)
  message(STATUS "clang++ not found: the sanitizer and fuzz tests are not registered")
  return()
endif()
set(ARMTRACK_FUZZ_SECONDS 60 CACHE STRING "Seconds of each fuzz target's run in the test suite")
set(_script "${PROJECT_SOURCE_DIR}/scripts/sanitize")
set(_asan "${CMAKE_BINARY_DIR}/sanitize-asan")
set(_tsan "${CMAKE_BINARY_DIR}/sanitize-tsan")

add_test(NAME Sanitizers.BuildAsanUbsan COMMAND bash ${_script} build asan ${_asan})
set_tests_properties(Sanitizers.BuildAsanUbsan PROPERTIES FIXTURES_SETUP asan_tree
  SKIP_RETURN_CODE 77 LABELS sanitize RUN_SERIAL ON TIMEOUT 3600)
add_test(NAME Sanitizers.AsanUbsanSuite COMMAND bash ${_script} test asan ${_asan})
set_tests_properties(Sanitizers.AsanUbsanSuite PROPERTIES FIXTURES_REQUIRED asan_tree
  SKIP_RETURN_CODE 77 LABELS sanitize RUN_SERIAL ON TIMEOUT 3600)

file(GLOB _fuzzers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/fuzz/fuzz_*.cpp")
foreach(_f ${_fuzzers})
  get_filename_component(_name ${_f} NAME_WE)
  string(REPLACE "fuzz_" "" _name ${_name})
  add_test(NAME Fuzz.${_name} COMMAND bash ${_script} fuzz ${_name} ${ARMTRACK_FUZZ_SECONDS} ${_asan})
  set_tests_properties(Fuzz.${_name} PROPERTIES FIXTURES_REQUIRED asan_tree
    SKIP_RETURN_CODE 77 LABELS fuzz RUN_SERIAL ON TIMEOUT 900)
endforeach()

add_test(NAME Sanitizers.BuildTsan COMMAND bash ${_script} build tsan ${_tsan})
set_tests_properties(Sanitizers.BuildTsan PROPERTIES FIXTURES_SETUP tsan_tree
  SKIP_RETURN_CODE 77 LABELS sanitize RUN_SERIAL ON TIMEOUT 3600)
add_test(NAME Sanitizers.TsanLive COMMAND bash ${_script} test tsan ${_tsan})
set_tests_properties(Sanitizers.TsanLive PROPERTIES FIXTURES_REQUIRED tsan_tree
  SKIP_RETURN_CODE 77 LABELS sanitize RUN_SERIAL ON TIMEOUT 1800)
