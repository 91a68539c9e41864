// Where the viewer's files are: the web/ folder and the node_modules with three.js and uPlot.
#pragma once

#include <filesystem>

namespace armtrack::live {

/// $ARMTRACK_WEB if set, else web/ of the installed data folder or, for a build-tree
/// executable, of the source tree (core/data_path.hpp).
std::filesystem::path default_web_root();
/// $ARMTRACK_NODE_MODULES if set, else node_modules/ found the same way.
std::filesystem::path default_node_modules();

}  // namespace armtrack::live
