# Browser tests: every tests/browser/*.test.mjs is one ctest (label `browser`), run by Node.js with
# playwright-core driving Debian's chromium headless (see lib/browser.mjs). Screenshots and other
# artefacts go to ${CMAKE_BINARY_DIR}/test-artifacts.
find_program(NODE_EXECUTABLE node REQUIRED)
file(GLOB _browser_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.test.mjs")
foreach(_t ${_browser_tests})
  get_filename_component(_name ${_t} NAME_WE)
  add_test(NAME browser.${_name} COMMAND ${NODE_EXECUTABLE} ${_t}
           WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}")
  set_tests_properties(browser.${_name} PROPERTIES LABELS browser TIMEOUT 300
    ENVIRONMENT "ARMTRACK_EXE=$<TARGET_FILE:armtrack>;ARMTRACK_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts;NODE_PATH=${PROJECT_SOURCE_DIR}/node_modules")
endforeach()
