#include "armtrack/core/text_file.hpp"

#include <ctime>

#include "armtrack/core/input_file.hpp"

namespace armtrack {

std::string read_text_file(const std::filesystem::path& path, const std::string& error_suffix) {
  return read_input_text(path, kMaxTextInputBytes, error_suffix);
}

std::string utc_now(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[64];
  const std::size_t n = std::strftime(buf, sizeof buf, format, &tm);
  return std::string(buf, n);
}

}  // namespace armtrack
