#include "armtrack/offline/session_replay.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/live/pose_chain.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::offline {

SessionReplay replay_session(const store::SessionRecord& s) {
  namespace fs = std::filesystem;
  const std::string where = "session " + std::to_string(s.id);
  if (s.log_format != store::LogFormat::kAtlog)
    throw ReplayError(422, where + ": its raw log " + s.raw_log.filename().string() +
                               " is an IMU CSV (an offline `train` session); replay needs a live "
                               "session's .atlog");
  std::error_code ec;
  if (!fs::is_regular_file(s.raw_log, ec))
    throw ReplayError(409, where + ": raw log " + s.raw_log.string() + " is missing; no replay");
  if (!s.raw_log_sha256.empty()) {
    const std::string sha = store::file_sha256(s.raw_log);
    if (sha != s.raw_log_sha256)
      throw ReplayError(422, where + ": raw log " + s.raw_log.string() + " has SHA-256 " +
                                 sha.substr(0, 12) + "…, the session recorded " +
                                 s.raw_log_sha256.substr(0, 12) + "…; no replay");
  }
  SessionReplay out;
  out.session = s.id;
  out.patient = s.patient;
  out.started_at = s.started_at;
  try {
    const arm::ArmConfig config = arm::parse_arm_config(s.arm_config_json, where + " arm config");
    out.rate_hz = config.rate_hz;
    out.upper_arm_length_m = config.upper_arm.length_m;
    out.forearm_length_m = config.forearm.length_m;
    out.workspace = train::workspace_from_config(config, s.workspace()).to_json();
    std::uint64_t seq = 0;
    live::replay_raw_log(s.raw_log, config, [&](const live::LiveFrame& f) {
      if (!s.holds_pose_at(f.pose.t)) return;
      live::LiveFrame& g = out.frames.emplace_back(f);
      g.seq = seq++;
      g.received = {};  // no host latency in a replay
      g.link.state = "replay";
      g.link.rate_hz = config.rate_hz;
      g.link.frames = g.seq + 1;
      if (f.pose.mode == arm::TrackingMode::kTableTop) out.imu_count = 1;
    });
  } catch (const ReplayError&) {
    throw;
  } catch (const InputError& e) {
    throw ReplayError(422, where + ": " + e.what());
  }
  if (out.frames.empty())
    throw ReplayError(422, where + ": raw log " + s.raw_log.filename().string() +
                               " holds no pose of the session");
  return out;
}

SessionReplayCache::SessionReplayCache(std::string db_location, std::size_t max_frames)
    : db_location_(std::move(db_location)), max_frames_(max_frames) {}

SessionReplayCache::~SessionReplayCache() {
  // Each entry's future waits for its worker when it goes.
  const std::lock_guard lock(mutex_);
  entries_.clear();
}

store::SessionStore& SessionReplayCache::store() {
  if (!store_) store_ = std::make_unique<store::SessionStore>(db_location_);
  return *store_;
}

std::optional<std::string> SessionReplayCache::patient_of(std::int64_t id) {
  const std::lock_guard lock(mutex_);
  try {
    return store().session(id).patient;
  } catch (const InputError& e) {
    if (std::string_view(e.what()).starts_with("no session ")) return std::nullopt;
    throw;
  }
}

void SessionReplayCache::launch(const store::SessionRecord& record,
                                std::shared_ptr<const SessionReplay> previous) {
  Entry e;
  e.previous = std::move(previous);
  e.id = record.id;
  e.running = record.status == "running";
  e.made = std::chrono::steady_clock::now();
  e.result = std::async(std::launch::async, [record] {
               return std::make_shared<const SessionReplay>(replay_session(record));
             }).share();
  entries_.push_front(std::move(e));
}

std::shared_ptr<const SessionReplay> SessionReplayCache::find(std::int64_t id) {
  const std::lock_guard lock(mutex_);
  auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.id == id; });
  const bool ready = it != entries_.end() &&
                     it->result.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  const bool stale = ready && it->running &&
                     std::chrono::steady_clock::now() - it->made > kRunningSessionRefresh;
  if (it == entries_.end() || stale) {
    std::shared_ptr<const SessionReplay> previous;
    if (stale) {
      try {
        previous = it->result.get();
      } catch (...) {
        previous = nullptr;
      }
      entries_.erase(it);
    }
    store::SessionRecord record;
    try {
      record = store().session(id);
    } catch (const InputError& e) {
      const bool unknown = std::string_view(e.what()).starts_with("no session ");
      throw ReplayError(unknown ? 404 : 503, e.what());
    }
    launch(record, previous);
    return previous;
  }
  entries_.splice(entries_.begin(), entries_, it);  // most recently used
  if (!ready) return it->previous;
  try {
    auto replay = it->result.get();
    evict();
    return replay;
  } catch (...) {
    entries_.erase(it);  // asked again, it is tried again (a restored raw log replays)
    throw;
  }
}

std::shared_ptr<const SessionReplay> SessionReplayCache::get(std::int64_t id) {
  for (;;) {
    if (auto r = find(id)) return r;
    std::shared_future<std::shared_ptr<const SessionReplay>> pending;
    {
      const std::lock_guard lock(mutex_);
      for (const auto& e : entries_)
        if (e.id == id) pending = e.result;
    }
    if (pending.valid()) pending.wait();
  }
}

live::ReplaySource SessionReplayCache::source() {
  return {[this](std::int64_t id) { return patient_of(id); },
          [this](std::int64_t id) { return find(id); }};
}

void SessionReplayCache::evict() {
  std::size_t frames = 0;
  for (auto it = entries_.begin(); it != entries_.end();) {
    const bool ready = it->result.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
    std::size_t n = 0;
    if (ready) {
      try {
        n = it->result.get()->frames.size();
      } catch (...) {
        n = 0;
      }
    }
    // The most recent entry stays whatever its size; older ready ones go once over the budget.
    if (it != entries_.begin() && ready && frames + n > max_frames_) {
      it = entries_.erase(it);
      continue;
    }
    frames += n;
    ++it;
  }
}

}  // namespace armtrack::offline
