// Where armtrack's own read-only files (the viewer, its three.js and uPlot builds) are at run
// time: beside an installed executable (<prefix>/share/armtrack/), else in the source tree of a
// build-tree executable. Paths relative to that folder are the same in both (web/, node_modules/).
#pragma once

#include <filesystem>
#include <string>

namespace armtrack {

/// Folder of the running executable (/proc/self/exe, symlinks resolved); empty if unreadable.
std::filesystem::path executable_dir();

/// `relative` (e.g. "web") in the installed data folder <exe dir>/../share/armtrack if it exists
/// there; otherwise, for an executable inside the build tree, in the source tree it was built
/// from. An executable outside the build tree never looks at the source tree: it gets the
/// installed path even when that is missing, for the caller's "not found" message.
std::filesystem::path data_path(const std::string& relative);

}  // namespace armtrack
