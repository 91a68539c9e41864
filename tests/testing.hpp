// Helpers shared by the tests: where the reference data and the armtrack executable are.
#pragma once

#include <filesystem>
#include <stdlib.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace armtrack::testing {

/// True in an ASan or TSan build (this test and the armtrack it runs come from the same tree):
/// such a program reserves terabytes of shadow address space, so `ulimit -v` and link-level
/// checks of what an object references do not apply there.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

/// tests/data: the small reference files that are part of the repository (tests/data/README.md).
inline std::filesystem::path test_data() { return ARMTRACK_TEST_DATA; }
/// Larger reference data fetched by scripts/fetch-data (may be absent; tests that need it skip
/// with a message naming the script).
inline std::filesystem::path fetched_data() { return ARMTRACK_DATA_DIR; }
inline std::filesystem::path source_dir() { return ARMTRACK_SOURCE_DIR; }
/// The built `armtrack` executable.
inline std::filesystem::path armtrack_exe() { return ARMTRACK_EXE; }

/// A fresh empty temporary directory, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "armtrack-test-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// Result of running a shell command: exit code and everything it printed (stdout and stderr).
struct CommandResult {
  int exit_code = -1;
  std::string output;
};

/// Runs `command` through /bin/sh with stderr folded into the captured output.
inline CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

/// Runs the armtrack executable with the given (shell-quoted) arguments.
inline CommandResult run_armtrack(const std::string& args) {
  return run_command("'" + armtrack_exe().string() + "' " + args);
}

}  // namespace armtrack::testing
