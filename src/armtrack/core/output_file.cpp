#include "armtrack/core/output_file.hpp"

#include <sys/stat.h>

#include "armtrack/core/error.hpp"

namespace armtrack {
namespace {

std::string named(const std::string& option, const std::filesystem::path& p) {
  return (option.empty() ? std::string() : option + " ") + "'" + p.string() + "'";
}

}  // namespace

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void check_output_writable(const std::filesystem::path& output, const std::string& option) {
  if (output.empty()) return;
  struct stat st {};
  if (::stat(output.c_str(), &st) != 0) return;  // does not exist (yet): fine
  if (S_ISREG(st.st_mode)) return;
  const char* what = S_ISDIR(st.st_mode)    ? "a folder"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                     : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                                            : "not a regular file";
  throw UsageError(named(option, output) + " is " + what +
                   ", not a regular file: refusing to write the output there");
}

void check_output_not_input(const std::filesystem::path& output,
                            const std::vector<std::filesystem::path>& inputs,
                            const std::string& option) {
  check_output_writable(output, option);
  for (const auto& in : inputs) {
    if (in.empty() || output.empty()) continue;
    if (same_file(output, in))
      throw UsageError(named(option, output) + " is the input '" + in.string() +
                       "' (same file): refusing to overwrite an input");
  }
}

void check_outputs(const std::vector<OutputArg>& outputs,
                   const std::vector<std::filesystem::path>& inputs) {
  for (const auto& o : outputs) check_output_not_input(o.path, inputs, o.option);
}

}  // namespace armtrack
