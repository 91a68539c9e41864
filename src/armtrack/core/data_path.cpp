#include "armtrack/core/data_path.hpp"

#include <algorithm>
#include <system_error>

namespace armtrack {
namespace {

/// Whether `p` is `dir` or below it (both absolute, symlinks resolved).
bool is_inside(const std::filesystem::path& dir, const std::filesystem::path& p) {
  return std::mismatch(dir.begin(), dir.end(), p.begin(), p.end()).first == dir.end();
}

}  // namespace

std::filesystem::path executable_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path{} : exe.parent_path();
}

std::filesystem::path data_path(const std::string& relative) {
  const auto exe_dir = executable_dir();
  // Without /proc the source tree is the only location known.
  if (exe_dir.empty()) return std::filesystem::path(ARMTRACK_DATA_SOURCE_DIR) / relative;
  const auto installed = (exe_dir / ARMTRACK_DATA_FROM_BIN / relative).lexically_normal();
  std::error_code ec;
  if (std::filesystem::exists(installed, ec)) return installed;
  const auto build_dir = std::filesystem::weakly_canonical(ARMTRACK_DATA_BUILD_DIR, ec);
  if (!ec && is_inside(build_dir, exe_dir)) {
    return std::filesystem::path(ARMTRACK_DATA_SOURCE_DIR) / relative;
  }
  return installed;
}

}  // namespace armtrack
