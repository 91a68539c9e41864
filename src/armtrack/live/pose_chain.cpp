#include "armtrack/live/pose_chain.hpp"

#include "armtrack/core/error.hpp"
#include "armtrack/io/raw_log.hpp"
#include "armtrack/io/recording.hpp"
#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/device_codec.hpp"

namespace armtrack::live {

namespace {

/// Segment index (0 upper arm, 1 forearm, 2 torso when `torso`) of each sensor id, −1 for none.
std::array<int, 4> segment_of_sensor(const std::vector<std::string>& segments, bool torso) {
  std::array<int, 4> out{-1, -1, -1, -1};
  for (std::size_t id = 0; id < segments.size() && id < out.size(); ++id) {
    for (int seg = 0; seg < 2; ++seg) {
      if (segments[id] == kSegmentNames[static_cast<std::size_t>(seg)]) out[id] = seg;
    }
    if (torso && segments[id] == "torso") out[id] = 2;
  }
  return out;
}

bool has(const std::array<int, 4>& of_sensor, int segment) {
  return std::find(of_sensor.begin(), of_sensor.end(), segment) != of_sensor.end();
}

}  // namespace

PoseChain::PoseChain(const arm::ArmConfig& config, const std::vector<std::string>& segments)
    : slot_of_sensor_(segment_of_sensor(segments, config.torso_imu)),
      tracker_(config, arm::tracking_mode_for(config, has(slot_of_sensor_, 0),
                                              has(slot_of_sensor_, 1))),
      // A third slot for a torso IMU that arm.json describes (docs/arm.md, 'Moving trunk').
      grouper_(tracker_.mode() == arm::TrackingMode::kTableTop ? 1
               : has(slot_of_sensor_, 2)                       ? 3
                                                               : 2) {
  // Table-top: the forearm is the only slot (an upper-arm id cannot occur here).
  if (tracker_.mode() == arm::TrackingMode::kTableTop)
    for (int& slot : slot_of_sensor_) slot = slot == 1 ? 0 : -1;
  torso_ = has(slot_of_sensor_, 2);
}

std::optional<LiveFrame> PoseChain::add(const ImuSample& s) {
  if (s.sensor_id >= slot_of_sensor_.size()) return std::nullopt;
  const int slot = slot_of_sensor_[s.sensor_id];
  if (slot < 0) return std::nullopt;
  const auto group = grouper_.add(static_cast<std::size_t>(slot), s);
  if (!group) return std::nullopt;
  if (!group->complete()) {
    ++incomplete_;
    return std::nullopt;
  }

  LiveFrame f;
  f.counter = group->counter;
  if (tracker_.mode() == arm::TrackingMode::kTableTop) {
    const ImuSample& fore = *group->samples[0];
    f.pose = tracker_.update(nullptr, fore, fore.cable_mm);
    f.received = fore.host_time;
    f.imu[1] = {true, fore.gyr, fore.acc, fore.temp_c};
    return f;
  }
  const ImuSample& up = *group->samples[0];
  const ImuSample& fore = *group->samples[1];
  f.pose = tracker_.update(&up, fore, std::isfinite(fore.cable_mm) ? fore.cable_mm : up.cable_mm,
                           torso_ ? &*group->samples[2] : nullptr);
  f.received = std::max(up.host_time, fore.host_time);
  for (std::size_t i = 0; i < 2; ++i) {
    const ImuSample& x = *group->samples[i];
    f.imu[i] = {true, x.gyr, x.acc, x.temp_c};
  }
  return f;
}

void replay_raw_log(const std::filesystem::path& log, const arm::ArmConfig& config,
                    const std::function<void(const LiveFrame&)>& on_frame) {
  std::optional<io::SessionConfig> session;
  std::optional<protocol::Decoder> decoder;
  std::optional<PoseChain> chain;
  std::vector<protocol::RawFrame> frames;
  std::uint64_t seq = 0;
  const auto result = io::read_raw_log(log, [&](const io::LogRecord& r) {
    if (r.type == io::LogRecordType::kConfig) {
      if (r.payload.empty()) return;  // the writer's "fresh log" marker
      // Written at every stream start with the configuration the board confirmed; the chain
      // (arm tracker state) carries on across reconnects, as it does live.
      session = io::SessionConfig::from_json(
          std::string(reinterpret_cast<const char*>(r.payload.data()), r.payload.size()),
          log.string());
      if (!decoder) {
        decoder.emplace(session->wire);
      } else if (decoder->format() != session->wire) {
        decoder->set_format(session->wire);
      }
      if (!chain) chain.emplace(config, session->segments);
      return;
    }
    if (!decoder) throw InputError(log.string() + ": serial data before the config record");
    if (r.type == io::LogRecordType::kStreamStart) {
      decoder->reset();
      return;
    }
    frames.clear();
    decoder->feed(r.payload, frames);
    for (const auto& raw : frames) {
      ImuSample s = protocol::to_imu_sample(raw, session->device, session->wire.format);
      if (auto f = chain->add(s)) {
        f->seq = seq++;
        on_frame(*f);
      }
    }
  });
  (void)result;
}

}  // namespace armtrack::live
