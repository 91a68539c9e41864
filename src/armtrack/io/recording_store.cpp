#include "armtrack/io/recording_store.hpp"

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

namespace armtrack::io {
namespace {

// The PID of a `NAME.partial-PID` file, or 0.
pid_t partial_pid(const std::string& name) {
  const auto at = name.rfind(".partial-");
  if (at == std::string::npos) return 0;
  const std::string digits = name.substr(at + 9);
  if (digits.empty() || digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return 0;
  return static_cast<pid_t>(std::stol(digits));
}

bool process_runs(pid_t pid) { return ::kill(pid, 0) == 0 || errno == EPERM; }

bool is_raw_log(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  char magic[8] = {};
  f.read(magic, sizeof magic);
  return f && std::memcmp(magic, "ATLOG1\n\0", 8) == 0;
}

struct Recording {
  std::filesystem::path log;
  std::vector<std::filesystem::path> files;  // the log and its companions
  std::uint64_t bytes = 0;
  std::filesystem::file_time_type newest;
};

}  // namespace

std::vector<std::filesystem::path> remove_stale_partials(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> removed;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    if (!e.is_regular_file(ec)) continue;
    const pid_t pid = partial_pid(e.path().filename().string());
    if (pid <= 0 || process_runs(pid)) continue;
    if (std::filesystem::remove(e.path(), ec)) removed.push_back(e.path());
  }
  std::sort(removed.begin(), removed.end());
  return removed;
}

RetentionResult apply_retention(const std::filesystem::path& folder, const RetentionPolicy& policy,
                                const std::filesystem::path& keep,
                                std::filesystem::file_time_type now) {
  RetentionResult out;
  std::error_code ec;
  std::vector<Recording> recs;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    if (!e.is_regular_file(ec) || e.path().extension() != ".atlog" || !is_raw_log(e.path()))
      continue;
    Recording r;
    r.log = e.path();
    r.newest = std::filesystem::file_time_type::min();
    for (const char* ext : {".atlog", ".csv", ".txt"}) {
      auto p = e.path();
      p.replace_extension(ext);
      if (!std::filesystem::is_regular_file(p, ec)) continue;
      r.files.push_back(p);
      r.bytes += std::filesystem::file_size(p, ec);
      r.newest = std::max(r.newest, std::filesystem::last_write_time(p, ec));
    }
    recs.push_back(std::move(r));
  }
  std::sort(recs.begin(), recs.end(),
            [](const Recording& a, const Recording& b) { return a.newest < b.newest; });
  const bool has_keep = !keep.empty();
  auto is_kept = [&](const Recording& r) {
    return has_keep && std::filesystem::equivalent(r.log, keep, ec);
  };
  std::uint64_t total = 0;
  for (const auto& r : recs) total += r.bytes;
  const auto max_age = std::chrono::duration_cast<std::filesystem::file_time_type::duration>(
      std::chrono::duration<double>(policy.keep_days * 86400.0));
  const auto cap = static_cast<std::uint64_t>(policy.max_recordings_mb * 1e6);
  for (const auto& r : recs) {  // oldest first
    if (is_kept(r)) continue;
    const bool too_old = policy.keep_days > 0.0 && now - r.newest > max_age;
    const bool over_cap = policy.max_recordings_mb > 0.0 && total > cap;
    if (!too_old && !over_cap) continue;
    for (const auto& f : r.files) std::filesystem::remove(f, ec);
    out.removed.push_back(r.log);
    out.freed_bytes += r.bytes;
    total -= r.bytes;
  }
  out.kept_bytes = total;
  return out;
}

}  // namespace armtrack::io
