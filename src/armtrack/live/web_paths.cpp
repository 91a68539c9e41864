#include "armtrack/live/web_paths.hpp"

#include <cstdlib>

#include "armtrack/core/data_path.hpp"

namespace armtrack::live {

std::filesystem::path default_web_root() {
  if (const char* env = std::getenv("ARMTRACK_WEB"); env && *env) return env;
  return data_path("web");
}

std::filesystem::path default_node_modules() {
  if (const char* env = std::getenv("ARMTRACK_NODE_MODULES"); env && *env) return env;
  return data_path("node_modules");
}

}  // namespace armtrack::live
