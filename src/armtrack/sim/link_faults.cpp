#include "armtrack/sim/link_faults.hpp"

#include <algorithm>
#include <map>

#include "armtrack/core/error.hpp"
#include "armtrack/protocol/encoder.hpp"

namespace armtrack::sim {

namespace {
constexpr LinkFault kAll[] = {LinkFault::kGarbageBursts, LinkFault::kDropBytes, LinkFault::kStall,
                              LinkFault::kDisconnect, LinkFault::kBaudMismatch};
}

const char* to_string(LinkFault f) {
  switch (f) {
    case LinkFault::kGarbageBursts:
      return "garbage-bursts";
    case LinkFault::kDropBytes:
      return "drop-bytes";
    case LinkFault::kStall:
      return "stall";
    case LinkFault::kDisconnect:
      return "disconnect";
    case LinkFault::kBaudMismatch:
      return "baud-mismatch";
  }
  return "?";
}

LinkFault parse_link_fault(const std::string& name) {
  std::string valid;
  for (LinkFault f : kAll) {
    if (name == to_string(f)) return f;
    valid += std::string(valid.empty() ? "" : ", ") + to_string(f);
  }
  throw UsageError("unknown link fault '" + name + "' (one of: " + valid + ")");
}

std::string summary(const LinkFaultStats& s) {
  const auto n = [](std::uint64_t v) { return std::to_string(v); };
  return n(s.garbage_bursts) + " garbage bursts (" + n(s.bytes_inserted) + " bytes), " +
         n(s.drops) + " drops (" + n(s.bytes_deleted) + " bytes), " + n(s.stalls) + " stalls, " +
         n(s.disconnects) + " disconnects, " + n(s.mismatches) + " baud mismatches (" +
         n(s.bytes_garbled) + " bytes); " + n(s.frames_touched) + " of " + n(s.frames_on_wire) +
         " frames on the wire touched";
}

void garble(std::vector<std::uint8_t>& bytes, std::uint32_t& state) {
  std::vector<std::uint8_t> out;
  out.reserve(bytes.size());
  for (std::uint8_t b : bytes) {
    state = state * 1664525u + 1013904223u;
    if ((state >> 28) < 2) continue;  // some lost to framing errors
    out.push_back(static_cast<std::uint8_t>((b * 37u + (state >> 24)) ^ 0xA5u));
  }
  bytes.swap(out);
}

FrameKey StreamNumbering::key(int sensor, std::uint32_t counter) {
  const int s = std::clamp(sensor, 0, protocol::kMaxSensors - 1);
  if (seen_[s] && counter < last_[s]) ++stream_[s];
  seen_[s] = true;
  last_[s] = counter;
  return {sensor, stream_[s], counter};
}

LinkFaultInjector::LinkFaultInjector(LinkFaultSettings settings)
    : settings_(std::move(settings)), rng_(settings_.seed) {
  if (!(settings_.every_s > 0)) throw UsageError("link fault period must be > 0 s");
  // Staggered so that two faults do not start at the same moment.
  const double e = settings_.every_s, t0 = settings_.start_s;
  next_garbage_ = t0 + 0.5 * e;
  next_drop_ = t0 + 0.6 * e;
  next_stall_ = t0 + 0.7 * e;
  next_disconnect_ = t0 + 0.8 * e;
  next_mismatch_ = t0 + 0.9 * e;
}

bool LinkFaultInjector::due(LinkFault f, double elapsed_s, double& next) {
  if (std::find(settings_.faults.begin(), settings_.faults.end(), f) == settings_.faults.end())
    return false;
  if (elapsed_s < next) return false;
  next += settings_.every_s;
  return true;
}

bool LinkFaultInjector::disconnect_due(double elapsed_s) {
  if (!due(LinkFault::kDisconnect, elapsed_s, next_disconnect_)) return false;
  ++stats_.disconnects;
  return true;
}

void LinkFaultInjector::process(std::vector<std::uint8_t>& bytes, double elapsed_s,
                                protocol::WireFormat wire) {
  if (!active()) return;
  const std::uint64_t base = offset_;
  const std::vector<std::uint8_t> clean = bytes;
  const auto pick = [&](std::size_t n) {  // uniform in 0..n
    return static_cast<std::size_t>(std::uniform_int_distribution<std::size_t>(0, n)(rng_));
  };
  // Mismatch window: every byte in it is garbled.
  if (due(LinkFault::kBaudMismatch, elapsed_s, next_mismatch_)) {
    ++stats_.mismatches;
    mismatch_until_ = elapsed_s + settings_.mismatch_s;
  }
  if (elapsed_s < mismatch_until_ && !bytes.empty()) {
    for (std::size_t i = 0; i < clean.size(); ++i) marks_.emplace_back(base + i, base + i);
    stats_.bytes_garbled += bytes.size();
    garble(bytes, garble_state_);
  } else {
    // At most one of drop and burst a chunk (the other waits for the next), so that the
    // positions in `bytes` are those of the clean bytes.
    if (!bytes.empty() && due(LinkFault::kDropBytes, elapsed_s, next_drop_)) {
      const std::size_t p = pick(bytes.size() - 1);
      const std::size_t k = std::min(bytes.size() - p, 1 + pick(settings_.drop_bytes - 1));
      for (std::size_t i = 0; i < k; ++i) marks_.emplace_back(base + p + i, base + p + i);
      bytes.erase(bytes.begin() + static_cast<long>(p), bytes.begin() + static_cast<long>(p + k));
      ++stats_.drops;
      stats_.bytes_deleted += k;
    } else if (due(LinkFault::kGarbageBursts, elapsed_s, next_garbage_)) {
      // Inserted between clean bytes p-1 and p.
      const std::size_t p = pick(bytes.size());
      std::vector<std::uint8_t> junk(1 + pick(settings_.garbage_bytes - 1));
      for (auto& b : junk) b = static_cast<std::uint8_t>(rng_());
      bytes.insert(bytes.begin() + static_cast<long>(p), junk.begin(), junk.end());
      // (also across chunks: a frame may span two)
      if (base + p > 0) marks_.emplace_back(base + p - 1, base + p);
      ++stats_.garbage_bursts;
      stats_.bytes_inserted += junk.size();
    }
  }
  std::sort(marks_.begin(), marks_.end());
  // Stall: nothing leaves the device; at its end what it held leaves at once.
  if (due(LinkFault::kStall, elapsed_s, next_stall_)) {
    ++stats_.stalls;
    stall_until_ = elapsed_s + settings_.stall_s;
  }
  if (elapsed_s < stall_until_) {
    held_.insert(held_.end(), bytes.begin(), bytes.end());
    bytes.clear();
  } else if (!held_.empty()) {
    held_.insert(held_.end(), bytes.begin(), bytes.end());
    bytes.swap(held_);
    held_.clear();
  }
  track_frames(clean, wire);
}

// Decodes the clean bytes one at a time: a frame completed at clean offset `end` spans
// [end - len + 1, end]; it is touched if a mark lies inside it.
void LinkFaultInjector::track_frames(std::span<const std::uint8_t> clean,
                                     protocol::WireFormat wire) {
  if (!(decoder_.format() == wire)) decoder_.set_format(wire);
  std::uint8_t enc[protocol::kMaxFrameSize];
  for (std::uint8_t b : clean) {
    const std::uint64_t at = offset_++;
    frames_.clear();
    if (decoder_.feed(std::span(&b, 1), frames_) == 0) continue;
    const protocol::RawFrame& f = frames_.back();
    const std::size_t len = protocol::encode(f, wire, enc);
    const std::uint64_t start = at + 1 >= len ? at + 1 - len : 0;
    bool hit = false;
    while (!marks_.empty() && marks_.front().second <= at) {
      if (marks_.front().first >= start) hit = true;
      marks_.pop_front();
    }
    ++stats_.frames_on_wire;
    const FrameKey k = streams_.key(f.sensor_id, f.counter);
    if (settings_.keep_frame_sets) on_wire_.insert(k);
    if (hit) {
      ++stats_.frames_touched;
      if (settings_.keep_frame_sets) touched_.insert(k);
    }
  }
}

LinkFaultLedger reconcile(
    const std::vector<std::pair<protocol::RawFrame, protocol::DeviceConfig>>& sent,
    const std::vector<ImuSample>& recorded, const LinkFaultInjector& injector,
    const std::vector<protocol::RawFrame>& dropped) {
  LinkFaultLedger l;
  std::map<FrameKey, ImuSample> truth;
  StreamNumbering sent_streams;
  for (const auto& [f, dev] : sent)
    truth.emplace(sent_streams.key(f.sensor_id, f.counter),
                  protocol::to_imu_sample(f, dev, protocol::Format::kArmtrack));
  l.sent = truth.size();
  // Per (sensor, stream): the first and last recorded counter.
  std::map<std::pair<int, int>, std::pair<std::uint32_t, std::uint32_t>> span;
  std::set<FrameKey> got;
  StreamNumbering rec_streams;
  for (const ImuSample& s : recorded) {
    const FrameKey k = rec_streams.key(s.sensor_id, s.counter);
    const auto it = truth.find(k);
    const bool same = it != truth.end() && it->second.gyr == s.gyr && it->second.acc == s.acc;
    if (!same) {
      ++l.not_sent;
      continue;
    }
    if (!got.insert(k).second) {
      ++l.duplicates;
      continue;
    }
    ++l.recorded;
    const auto key = std::pair(std::get<0>(k), std::get<1>(k));
    auto [sp, fresh] = span.try_emplace(key, std::get<2>(k), std::get<2>(k));
    if (!fresh) {
      sp->second.first = std::min(sp->second.first, std::get<2>(k));
      sp->second.second = std::max(sp->second.second, std::get<2>(k));
    }
  }
  for (const auto& [k, s] : truth) {
    if (got.count(k)) continue;
    const auto sp = span.find({std::get<0>(k), std::get<1>(k)});
    const bool between =
        sp != span.end() && std::get<2>(k) > sp->second.first && std::get<2>(k) < sp->second.second;
    if (!between) {
      ++l.lost_at_edges;
      continue;
    }
    ++l.lost_between;
    if (!injector.on_wire().count(k))
      ++l.lost_off_wire;
    else if (!injector.touched().count(k))
      ++l.intact_lost;
  }
  // Numbered like the sent frames (a stream per counter restart; the board's counter advances
  // over a dropped frame as over a sent one).
  StreamNumbering dropped_streams;
  std::set<FrameKey> dropped_keys;
  for (const protocol::RawFrame& f : dropped) {
    const FrameKey k = dropped_streams.key(f.sensor_id, f.counter);
    dropped_keys.insert(k);
    const auto sp = span.find({std::get<0>(k), std::get<1>(k)});
    if (sp != span.end() && std::get<2>(k) > sp->second.first && std::get<2>(k) < sp->second.second)
      ++l.dropped_on_board;
  }
  for (const auto& [stream, sp] : span) {
    for (std::uint32_t c = sp.first + 1; c < sp.second; ++c) {
      const FrameKey k{stream.first, stream.second, c};
      if (!truth.count(k) && !dropped_keys.count(k)) ++l.not_streamed;
    }
  }
  return l;
}

}  // namespace armtrack::sim
