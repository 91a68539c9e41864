// The viewer's files as the live server serves them: web/ at /, three.js at /vendor/three/ and
// uPlot at /vendor/uplot/ (from node_modules), never a file outside those folders. No Beast here.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace armtrack::live {

struct StaticFile {
  std::string body;
  std::string_view content_type;
};

class StaticFiles {
 public:
  StaticFiles() = default;
  /// Roots that do not exist serve nothing.
  StaticFiles(const std::filesystem::path& web_root, const std::filesystem::path& node_modules);

  /// The file a checked URL path (safe_request_path(): "/", "/app.js", "/vendor/three/…") names,
  /// symlinks resolved, if it is a regular file inside its root.
  std::filesystem::path resolve(const std::string& url_path) const;
  /// resolve() and read; nullopt when there is no such file.
  std::optional<StaticFile> find(const std::string& url_path) const;

 private:
  std::filesystem::path web_root_, three_root_, uplot_root_;  // canonical
};

/// Content-Type of a served file, by its extension (application/octet-stream if unknown).
std::string_view mime_type(const std::filesystem::path& file);

}  // namespace armtrack::live
