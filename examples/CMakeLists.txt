# Short programs that use armtrack's libraries (docs: examples/README.md); built with the project.
add_executable(example_orient_csv orient_csv.cpp)
target_link_libraries(example_orient_csv PRIVATE armtrack::fusion armtrack::io armtrack_warnings)
add_executable(example_arm_from_recording arm_from_recording.cpp)
target_link_libraries(example_arm_from_recording PRIVATE armtrack::arm armtrack::io armtrack_warnings)
add_executable(example_stream_client stream_client.cpp)
target_link_libraries(example_stream_client PRIVATE Boost::boost nlohmann_json::nlohmann_json
  Threads::Threads armtrack_warnings)
set_target_properties(example_orient_csv example_arm_from_recording example_stream_client
  PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/examples")
