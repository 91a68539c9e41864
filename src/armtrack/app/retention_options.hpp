// `--keep-days` and `--max-recordings-mb` of record, serve and demo, and the housekeeping they
// share at start: stale temporary files of killed runs removed, then the retention policy
// applied to the recordings folder (io/recording_store.hpp; docs/acquisition.md, "Retention").
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>

#include "armtrack/io/recording_store.hpp"

namespace armtrack::app {

inline void add_retention_options(CLI::App& sub, io::RetentionPolicy& policy) {
  sub.add_option("--keep-days", policy.keep_days,
                 "Remove recordings in the recordings folder older than this many days at start "
                 "(0 = keep)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 36500.0));
  sub.add_option("--max-recordings-mb", policy.max_recordings_mb,
                 "Cap on the recordings folder, MB: the oldest recordings are removed first, "
                 "never the one being written (0 = no cap)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
}

/// Housekeeping of `folder` at the start of `command`; `keep` is the raw log being written.
inline void housekeep_recordings(const char* command, const std::filesystem::path& folder,
                                 const io::RetentionPolicy& policy,
                                 const std::filesystem::path& keep) {
  const std::filesystem::path dir = folder.empty() ? std::filesystem::path(".") : folder;
  for (const auto& p : io::remove_stale_partials(dir))
    std::fprintf(stderr, "armtrack %s: removed %s (left by a process that no longer runs)\n",
                 command, p.string().c_str());
  if (!policy.active()) return;
  const io::RetentionResult r = io::apply_retention(dir, policy, keep);
  for (const auto& p : r.removed)
    std::fprintf(stderr, "armtrack %s: retention: removed recording %s\n", command,
                 p.string().c_str());
  if (!r.removed.empty())
    std::fprintf(stderr, "armtrack %s: retention: freed %.1f MB, %.1f MB of recordings kept\n",
                 command, static_cast<double>(r.freed_bytes) / 1e6,
                 static_cast<double>(r.kept_bytes) / 1e6);
}

}  // namespace armtrack::app
