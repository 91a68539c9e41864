// Housekeeping of a recordings folder (docs/acquisition.md, "Retention"): temporary files left by
// killed processes (`*.partial-PID`, PID no longer running) are removed at the next start, and a
// retention policy removes whole recordings (a raw log `NAME.atlog` with its `NAME.csv`/`.txt`)
// older than a number of days or beyond a size cap, oldest first, never the one being written.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace armtrack::io {

/// Removes the `*.partial-PID` files in `folder` whose process no longer runs; returns them.
std::vector<std::filesystem::path> remove_stale_partials(const std::filesystem::path& folder);

struct RetentionPolicy {
  double keep_days = 0.0;         ///< remove recordings older than this (0: no age limit)
  double max_recordings_mb = 0.0;  ///< cap on the folder's recordings, MB = 10⁶ B (0: no cap)
  bool active() const { return keep_days > 0.0 || max_recordings_mb > 0.0; }
};

struct RetentionResult {
  std::vector<std::filesystem::path> removed;  ///< raw logs removed (with their companions)
  std::uint64_t freed_bytes = 0;
  std::uint64_t kept_bytes = 0;  ///< the recordings left, including the one being written
};

/// Applies `policy` to the recordings in `folder`: first those whose newest file is older than
/// keep_days, then, oldest first, until the rest fits max_recordings_mb. A recording is an
/// `.atlog` file starting with the raw-log magic plus the `.csv` and `.txt` of the same stem;
/// other files are never touched, nor the recording whose raw log is `keep`.
RetentionResult apply_retention(const std::filesystem::path& folder, const RetentionPolicy& policy,
                                const std::filesystem::path& keep,
                                std::filesystem::file_time_type now =
                                    std::filesystem::file_time_type::clock::now());

}  // namespace armtrack::io
