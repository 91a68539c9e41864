#include "armtrack/live/static_files.hpp"

#include <fstream>
#include <sstream>

namespace armtrack::live {

namespace {

/// Is `child` (canonical) inside `root` (canonical)?
bool inside(const std::filesystem::path& root, const std::filesystem::path& child) {
  auto r = root.begin();
  auto c = child.begin();
  for (; r != root.end(); ++r, ++c) {
    if (c == child.end() || *r != *c) return false;
  }
  return true;
}

std::filesystem::path canonical_or_empty(const std::filesystem::path& p) {
  std::error_code ec;
  auto c = std::filesystem::canonical(p, ec);
  return ec ? std::filesystem::path() : c;
}

}  // namespace

std::string_view mime_type(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".map") return "application/json";
  return "application/octet-stream";
}

StaticFiles::StaticFiles(const std::filesystem::path& web_root,
                         const std::filesystem::path& node_modules)
    : web_root_(canonical_or_empty(web_root)),
      three_root_(canonical_or_empty(node_modules / "three")),
      uplot_root_(canonical_or_empty(node_modules / "uplot" / "dist")) {}

std::filesystem::path StaticFiles::resolve(const std::string& path) const {
  std::filesystem::path root = web_root_;
  std::string rel = path.substr(1);
  if (rel.empty()) rel = "index.html";
  if (rel.starts_with("vendor/three/")) {
    root = three_root_;
    rel = rel.substr(13);
  } else if (rel.starts_with("vendor/uplot/")) {
    root = uplot_root_;
    rel = rel.substr(13);
  }
  if (root.empty()) return {};
  auto file = canonical_or_empty(root / rel);
  if (file.empty() || !inside(root, file) || !std::filesystem::is_regular_file(file)) return {};
  return file;
}

std::optional<StaticFile> StaticFiles::find(const std::string& url_path) const {
  const auto file = resolve(url_path);
  if (file.empty()) return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  std::ostringstream body;
  body << in.rdbuf();
  return StaticFile{body.str(), mime_type(file)};
}

}  // namespace armtrack::live
