include(GoogleTest)

# Shared test helpers: paths of the reference data (tests/data) and of the built armtrack executable.
add_library(armtrack_testing INTERFACE)
target_include_directories(armtrack_testing INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(armtrack_testing INTERFACE
  ARMTRACK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  ARMTRACK_DATA_DIR="${ARMTRACK_DATA_DIR}"
  ARMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ARMTRACK_EXE="$<TARGET_FILE:armtrack>")

# armtrack_test(DIR LABEL DEPS...) — one GoogleTest executable per folder (test_*.cpp), tests
# discovered at test time and labelled for `ctest -L`.
function(armtrack_test dir label)
  file(GLOB _srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp")
  if(NOT _srcs)
    return()
  endif()
  set(_target test_${dir})
  add_executable(${_target} ${_srcs})
  target_link_libraries(${_target} PRIVATE ${ARGN} armtrack_testing GTest::gtest GTest::gmock
    GTest::gtest_main armtrack_warnings)
  gtest_discover_tests(${_target} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    PROPERTIES LABELS ${label} TIMEOUT 600)
endfunction()

armtrack_test(core unit armtrack::core)
armtrack_test(protocol unit armtrack::protocol)
armtrack_test(firmware unit armtrack::firmware)
armtrack_test(sim unit armtrack::sim armtrack::noise armtrack::calib armtrack::io)
armtrack_test(io unit armtrack::io)
armtrack_test(calib unit armtrack::calib armtrack::io armtrack::sim)
armtrack_test(noise unit armtrack::noise armtrack::io armtrack::sim)
armtrack_test(fusion unit armtrack::fusion armtrack::io armtrack::sim)
armtrack_test(arm unit armtrack::arm armtrack::io armtrack::sim)
armtrack_test(live unit armtrack::live)
armtrack_test(train unit armtrack::train)
armtrack_test(simulate unit armtrack::simulate)
armtrack_test(offline unit armtrack::offline)
# The session store's suite runs in one process (not one per test): one PostgreSQL server for the
# whole binary (store/postgres_server.hpp), the same typed tests on SQLite and PostgreSQL.
add_executable(test_store ${CMAKE_CURRENT_SOURCE_DIR}/store/test_session_store.cpp)
target_link_libraries(test_store PRIVATE armtrack::store armtrack_testing GTest::gtest
  GTest::gtest_main armtrack_warnings)
add_test(NAME Store.SessionStoreOnSqliteAndPostgres COMMAND test_store)
set_tests_properties(Store.SessionStoreOnSqliteAndPostgres PROPERTIES LABELS unit TIMEOUT 600)
# Clinic sync: a clinic server on SQLite and on PostgreSQL (the store's server fixture), a home
# store uploading through a link that drops (tests/sync/drop_proxy.hpp). One process, like test_store.
add_executable(test_sync ${CMAKE_CURRENT_SOURCE_DIR}/sync/test_sync.cpp)
target_link_libraries(test_sync PRIVATE armtrack::sync armtrack_testing GTest::gtest
  GTest::gtest_main armtrack_warnings)
add_test(NAME Sync.UploadsToAClinicOnSqliteAndPostgres COMMAND test_sync)
set_tests_properties(Sync.UploadsToAClinicOnSqliteAndPostgres PROPERTIES LABELS integration TIMEOUT 600)
# Integration tests run the built `armtrack` executable and real pipes, ptys and sockets.
armtrack_test(integration integration armtrack::live armtrack::sim armtrack::offline
  armtrack::simulate
 armtrack::store armtrack::sync)
foreach(_t test_integration)
  if(TARGET ${_t})
    add_dependencies(${_t} armtrack)
  endif()
endforeach()
# The example programs, run on simulated data and against a live demo.
if(TARGET example_orient_csv)
  add_test(NAME Examples.RunOnSimulatedData
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/examples/run_examples.sh" "$<TARGET_FILE:armtrack>"
      "${CMAKE_BINARY_DIR}/examples")
  set_tests_properties(Examples.RunOnSimulatedData PROPERTIES LABELS integration TIMEOUT 300)
endif()
# The install test: `cmake --install` and the .deb (cpack), each run from a scratch folder with no
# way back to the source tree (needs the armtrack executable built, curl and dpkg-deb).
add_test(NAME Install.PrefixAndDebServeTheViewer
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/integration/install_test.sh" "${PROJECT_BINARY_DIR}"
    "${PROJECT_SOURCE_DIR}")
set_tests_properties(Install.PrefixAndDebServeTheViewer PROPERTIES LABELS "integration;install"
  TIMEOUT 120 ENVIRONMENT "CMAKE=${CMAKE_COMMAND};CPACK=${CMAKE_CPACK_COMMAND}")
# Browser tests drive Debian's chromium with playwright-core; see tests/browser/README.md.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/browser/CMakeLists.txt")
  add_subdirectory(browser)
endif()
# ASan+UBSan of the whole suite, TSan of the live tests, short libFuzzer runs (labels sanitize,
# fuzz); not inside those sanitizer trees themselves.
if(ARMTRACK_SANITIZER_TESTS AND NOT ARMTRACK_SANITIZE AND NOT ARMTRACK_FUZZ)
  add_subdirectory(sanitizers)
endif()
