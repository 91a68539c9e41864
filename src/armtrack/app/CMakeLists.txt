# The `armtrack` command line: main.cpp plus one cmd_<name>.cpp per subcommand. The subcommand
# files register themselves (see command.hpp), so they are compiled into the executable directly.
file(GLOB _app_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(armtrack ${_app_srcs})
target_link_libraries(armtrack PRIVATE armtrack::live armtrack::offline armtrack::train armtrack::arm armtrack::fusion armtrack::calib
  armtrack::noise armtrack::simulate armtrack::io armtrack::sim armtrack::firmware armtrack::protocol armtrack::core
  CLI11::CLI11 nlohmann_json::nlohmann_json armtrack_warnings)
target_compile_definitions(armtrack PRIVATE ARMTRACK_VERSION="${PROJECT_VERSION}")
install(TARGETS armtrack RUNTIME DESTINATION bin)
# The executable lands at build/bin/armtrack, the path the README gives.
set_target_properties(armtrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
