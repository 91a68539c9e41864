# Google Benchmark programs (bench_<name>.cpp, one executable each) and accuracy benchmarks.
# Results, with the command that produced them, go to bench/README.md.
file(GLOB _benches CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE armtrack::live armtrack::simulate armtrack::offline armtrack::train armtrack::arm armtrack::fusion
    armtrack::calib armtrack::noise armtrack::io armtrack::sim armtrack::firmware
    armtrack::protocol armtrack::core benchmark::benchmark armtrack_warnings)
  target_compile_definitions(${_name} PRIVATE ARMTRACK_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    ARMTRACK_DATA_DIR="${ARMTRACK_DATA_DIR}")
endforeach()
# bench_live runs a live session on the emulated board, wired in as `armtrack demo` does it.
target_sources(bench_live PRIVATE "${PROJECT_SOURCE_DIR}/src/armtrack/app/emulated_board.cpp")
# bench_store: the session store; it starts a PostgreSQL server as the store's tests do.
target_link_libraries(bench_store PRIVATE armtrack::store CLI11::CLI11)
target_include_directories(bench_store PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_compile_definitions(bench_store PRIVATE ARMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ARMTRACK_EXE="$<TARGET_FILE:armtrack>")
# bench_sync: clinic sync through a dropping link (the test's proxy and fixture, tests/sync/).
target_link_libraries(bench_sync PRIVATE armtrack::sync armtrack::store CLI11::CLI11)
target_include_directories(bench_sync PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_compile_definitions(bench_sync PRIVATE ARMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ARMTRACK_EXE="$<TARGET_FILE:armtrack>")
