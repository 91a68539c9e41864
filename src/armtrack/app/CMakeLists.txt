# The `armtrack` command line: main.cpp plus one cmd_<name>.cpp per subcommand. The subcommand
# files register themselves (see command.hpp), so they are compiled into the executable directly.
file(GLOB _app_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(armtrack ${_app_srcs})
target_link_libraries(armtrack PRIVATE armtrack::sync armtrack::live armtrack::store armtrack::offline armtrack::train armtrack::arm armtrack::fusion armtrack::calib
  armtrack::noise armtrack::simulate armtrack::io armtrack::sim armtrack::firmware armtrack::protocol armtrack::core
  CLI11::CLI11 nlohmann_json::nlohmann_json armtrack_warnings)
target_compile_definitions(armtrack PRIVATE ARMTRACK_VERSION="${PROJECT_VERSION}")
install(TARGETS armtrack RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
# The executable lands at build/bin/armtrack, the path the README gives.
set_target_properties(armtrack PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

# `armtrack --version` names the git revision: git_revision.cmake runs at every build and rewrites
# the generated header only when the revision changed, so a new commit rebuilds main.cpp alone.
set(_revision_header "${CMAKE_CURRENT_BINARY_DIR}/generated/armtrack/app/git_revision.hpp")
add_custom_target(armtrack_git_revision
  COMMAND "${CMAKE_COMMAND}" "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}" "-DOUTPUT=${_revision_header}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/git_revision.cmake"
  BYPRODUCTS "${_revision_header}"
  VERBATIM)
add_dependencies(armtrack armtrack_git_revision)
target_include_directories(armtrack PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
