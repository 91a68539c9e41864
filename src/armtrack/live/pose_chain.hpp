// From decoded samples to stream frames through the arm tracker; live and replay share this chain.
// See docs/streaming.md, 'Pipeline and threads'.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/board_tracker.hpp"
#include "armtrack/core/sample.hpp"
#include "armtrack/live/frame.hpp"
#include "armtrack/protocol/counter_grouper.hpp"

namespace armtrack::live {

class PoseChain {
 public:
  /// `segments`: the segment of each sensor id ("upper_arm", "forearm", "torso"; the session's
  /// order); a torso sensor is tracked when arm.json has segments.torso, ignored otherwise.
  /// Both segments: the two-IMU tracker (free-space); the forearm alone: the table-top tracker.
  /// Throws InputError (one line) without a forearm IMU or when arm.json does not fit the mode
  /// (arm::tracking_mode_for).
  PoseChain(const arm::ArmConfig& config, const std::vector<std::string>& segments);

  /// Adds one sample. When the samples of its counter from every tracked IMU are in, runs the
  /// tracker and returns the frame (seq and link left for the caller). A counter that never
  /// completes (a lost frame of the other IMU) is skipped.
  std::optional<LiveFrame> add(const ImuSample& sample);

  /// Counters skipped because one IMU's sample was missing (or came twice).
  std::uint64_t incomplete() const { return incomplete_ + grouper_.duplicates(); }
  const arm::BoardTracker& tracker() const { return tracker_; }
  arm::TrackingMode mode() const { return tracker_.mode(); }
  /// Starts the tracker over: it waits for the start protocol (still N-pose …) again.
  void recalibrate() { tracker_.reset(); }

 private:
  std::array<int, 4> slot_of_sensor_{-1, -1, -1, -1};  // sensor id → 0 upper arm, 1 forearm, 2 torso
  arm::BoardTracker tracker_;
  // Two IMUs: slot 0 upper arm, 1 forearm; table-top: slot 0 the forearm.
  protocol::CounterGrouper grouper_;
  std::uint64_t incomplete_ = 0;
  bool torso_ = false;  // slot 2: a torso IMU (arm.json segments.torso and a "torso" sensor)
};

/// Replays a raw log (.atlog) through the decoder, the device codec and a PoseChain — the
/// offline twin of the live pipeline. Calls `on_frame` for every frame, seq numbered from 0.
/// Throws InputError for an unreadable log.
void replay_raw_log(const std::filesystem::path& log, const arm::ArmConfig& config,
                    const std::function<void(const LiveFrame&)>& on_frame);

}  // namespace armtrack::live
