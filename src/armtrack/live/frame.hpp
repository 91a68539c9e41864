// One output frame of the live pipeline: an arm pose plus what the viewer shows beside it (raw
// IMU values for the plots, link and calibration state, latency), and its JSON encoding — the
// stream message documented field by field in docs/streaming.md.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/core/rotation.hpp"

namespace armtrack::live {

/// Version of the JSON stream message; bump on incompatible changes (docs/streaming.md).
inline constexpr int kStreamVersion = 1;

/// Segments the stream names, in the order of `LiveFrame::imu`.
inline constexpr std::array<const char*, 2> kSegmentNames{"upper_arm", "forearm"};

/// The raw values of one IMU behind a frame (sensor frame, SI), for the viewer's plots.
struct ImuValues {
  bool present = false;
  Vec3 gyr = Vec3::Zero();  ///< rad/s
  Vec3 acc = Vec3::Zero();  ///< m/s²
  double temp_c = 0.0;      ///< °C (NaN in JSON becomes null)
};

/// State of the serial link, as the acquisition reports it.
struct LinkInfo {
  std::string state = "connecting";  ///< e.g. "connecting", "streaming", "stalled", "reconnecting"
  double rate_hz = 0.0;              ///< measured sample rate of the last second, Hz
  std::uint64_t frames = 0;          ///< good frames decoded since the start
  std::uint64_t lost = 0;            ///< frames lost on the link (from the sample counter)
  std::uint64_t dropped = 0;         ///< frames the pipeline dropped because it fell behind
};

struct LiveFrame {
  std::uint64_t seq = 0;           ///< consecutive from 0 for the session; a gap = frames not sent
  std::uint32_t counter = 0;       ///< device sample counter of the frame
  arm::ArmPose pose;               ///< t is the device time, s
  std::array<ImuValues, 2> imu{};  ///< upper_arm, forearm (kSegmentNames)
  LinkInfo link;
  /// The exercise engine's state at this pose (LiveTraining::update), null without training.
  nlohmann::json train;
  /// When the host received the last byte of the newest sample in this frame.
  std::chrono::steady_clock::time_point received{};
};

/// Names of the calibration states in the stream ("hold_still", "elbow_cycles", …).
const char* calibration_state_name(arm::CalibrationState state);

/// The frame as one JSON text message (type "pose"); `now` stamps the processing latency.
std::string encode_pose_message(const LiveFrame& frame, std::chrono::steady_clock::time_point now);

/// Static session description sent once to each client on connect (type "hello").
struct SessionInfo {
  double rate_hz = 0.0;  ///< device sample rate, Hz
  int imu_count = 0;     ///< IMUs on the board
  double upper_arm_length_m = 0.30;
  double forearm_length_m = 0.33;
  std::string source;      ///< "emulated:<scenario>" or the port path
  std::string filter;      ///< orientation filter name
  std::string session_id;  ///< random id (never a patient name)
  /// Workspace mode of the exercises ("free_space", "table_top"); empty without training.
  std::string training_mode;
};
std::string encode_hello_message(const SessionInfo& info, bool read_only);

}  // namespace armtrack::live
