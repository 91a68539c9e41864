// Whole small text files (configs, profiles, assets) read in one call.
#pragma once

#include <filesystem>
#include <string>

namespace armtrack {

/// Contents of `path` (at most kMaxTextInputBytes, core/input_file.hpp); throws InputError
/// "PATH: <error_suffix>" when it cannot be opened.
std::string read_text_file(const std::filesystem::path& path,
                           const std::string& error_suffix = "cannot open");

/// Current UTC time formatted with strftime's `format` (e.g. "%Y-%m-%d").
std::string utc_now(const char* format);

}  // namespace armtrack
