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
/// Current UTC time as ISO 8601 to the second ("2026-12-22T04:05:09Z"), as the store keeps it.
inline std::string utc_timestamp() { return utc_now("%Y-%m-%dT%H:%M:%SZ"); }

}  // namespace armtrack
