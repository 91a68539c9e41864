#include "armtrack/live/pose_chain.hpp"

#include "armtrack/core/error.hpp"
#include "armtrack/io/raw_log.hpp"
#include "armtrack/io/recording.hpp"
#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/device_codec.hpp"

namespace armtrack::live {

PoseChain::PoseChain(const arm::ArmConfig& config, const std::vector<std::string>& segments)
    : tracker_(config) {
  for (std::size_t id = 0; id < segments.size() && id < slot_of_sensor_.size(); ++id) {
    for (int slot = 0; slot < 2; ++slot) {
      if (segments[id] == kSegmentNames[static_cast<std::size_t>(slot)]) {
        slot_of_sensor_[id] = slot;
      }
    }
  }
  for (int slot = 0; slot < 2; ++slot) {
    if (std::find(slot_of_sensor_.begin(), slot_of_sensor_.end(), slot) == slot_of_sensor_.end()) {
      throw UsageError(std::string("live arm tracking needs an IMU on the ") +
                       kSegmentNames[static_cast<std::size_t>(slot)] +
                       " (the board's segments are given per sensor id)");
    }
  }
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

  const ImuSample& up = *group->samples[0];
  const ImuSample& fore = *group->samples[1];
  LiveFrame f;
  f.counter = group->counter;
  f.pose = tracker_.update(up, fore, std::isfinite(fore.cable_mm) ? fore.cable_mm : up.cable_mm);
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
