armtrack_module(core Eigen3::Eigen)
# data_path.cpp: the installed data folder relative to the installed executable, and the source
# tree a build-tree executable takes its data from.
file(RELATIVE_PATH _bin_to_data "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/armtrack")
target_compile_definitions(armtrack_core PRIVATE ARMTRACK_DATA_FROM_BIN="${_bin_to_data}"
  ARMTRACK_DATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ARMTRACK_DATA_BUILD_DIR="${PROJECT_BINARY_DIR}")
