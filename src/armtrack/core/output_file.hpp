// The shared guard for output files (design.md, "Output files"): an output is never one of the
// command's inputs — compared by identity (device + inode, symlinks followed), not by name — and
// never an existing non-regular file (/dev/null, a FIFO, a folder). Writers then go through a
// temporary file + rename (io/atomic_file.hpp) so a failed run leaves no half file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace armtrack {

/// Throws UsageError when `output` exists and is not a regular file (after following symlinks).
/// `option` names the flag in the one-line message ("--output").
void check_output_writable(const std::filesystem::path& output, const std::string& option = "");

/// check_output_writable, then throws UsageError when `output` is the same file as any of
/// `inputs` (empty paths and inputs that do not exist are skipped).
void check_output_not_input(const std::filesystem::path& output,
                            const std::vector<std::filesystem::path>& inputs,
                            const std::string& option = "--output");

/// An output flag and its value, for check_outputs.
struct OutputArg {
  std::string option;
  std::filesystem::path path;
};
/// check_output_not_input for each of a command's outputs (empty ones skipped): the one call
/// every writing command makes before it reads anything.
void check_outputs(const std::vector<OutputArg>& outputs,
                   const std::vector<std::filesystem::path>& inputs);

/// True when both paths exist and name the same file (device and inode).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace armtrack
