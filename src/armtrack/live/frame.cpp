#include "armtrack/live/frame.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace armtrack::live {

namespace {

using nlohmann::json;

json vec(const Vec3& v) {
  return json::array({v.x(), v.y(), v.z()});
}
json quat_wxyz(const Quat& q) {
  return json::array({q.w(), q.x(), q.y(), q.z()});
}
json number_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

}  // namespace

const char* calibration_state_name(arm::CalibrationState state) {
  switch (state) {
    case arm::CalibrationState::kHoldStill:
      return "hold_still";
    case arm::CalibrationState::kElbowCycles:
      return "elbow_cycles";
    case arm::CalibrationState::kShoulderCycles:
      return "shoulder_cycles";
    case arm::CalibrationState::kCalibrating:
      return "calibrating";
    case arm::CalibrationState::kTracking:
      return "tracking";
  }
  return "unknown";
}

std::string encode_pose_message(const LiveFrame& f, std::chrono::steady_clock::time_point now) {
  const auto& p = f.pose;
  json imu = json::object();
  for (std::size_t i = 0; i < f.imu.size(); ++i) {
    if (!f.imu[i].present) continue;
    imu[kSegmentNames[i]] = {{"gyr", vec(f.imu[i].gyr)},
                             {"acc", vec(f.imu[i].acc)},
                             {"temp_c", number_or_null(f.imu[i].temp_c)}};
  }
  const double latency_ms =
      f.received.time_since_epoch().count() == 0
          ? 0.0
          : std::chrono::duration<double, std::milli>(now - f.received).count();
  json msg = {
      {"type", "pose"},
      {"v", kStreamVersion},
      {"seq", f.seq},
      {"counter", f.counter},
      {"t", p.t},
      {"frame", "body"},
      {"quat_order", "wxyz"},
      {"tracking", p.mode == arm::TrackingMode::kTableTop ? "table_top" : "free_space"},
      {"segments",
       {{"upper_arm", {{"q", quat_wxyz(p.upper_arm)}}},
        {"forearm", {{"q", quat_wxyz(p.forearm)}}}}},
      {"joints",
       {{"shoulder", json::array({0.0, 0.0, 0.0})},
        {"elbow", vec(p.elbow)},
        {"hook", vec(p.hook)}}},
      {"hook_open_mm", number_or_null(p.hook_open_mm)},
      {"angles_rad",
       {{"shoulder_plane", p.joints.shoulder_plane},
        {"shoulder_elevation", p.joints.shoulder_elevation},
        {"shoulder_rotation", p.joints.shoulder_rotation},
        {"elbow_flexion", p.joints.elbow_flexion},
        {"elbow_carrying", p.joints.elbow_carrying},
        {"pronation", p.joints.pronation}}},
      {"at_rest", p.at_rest},
      {"imu", std::move(imu)},
      {"link",
       {{"state", f.link.state},
        {"rate_hz", f.link.rate_hz},
        {"frames", f.link.frames},
        {"lost", f.link.lost},
        {"dropped", f.link.dropped}}},
      {"calibration",
       {{"state", calibration_state_name(p.calibration)}, {"progress", p.calibration_progress}}},
      {"latency_ms", latency_ms},
  };
  if (!f.train.is_null()) msg["train"] = f.train;
  return msg.dump();
}

std::string encode_hello_message(const SessionInfo& info, bool read_only) {
  json msg = {
      {"type", "hello"},
      {"v", kStreamVersion},
      {"session", info.session_id},
      {"source", info.source},
      {"filter", info.filter},
      {"rate_hz", info.rate_hz},
      {"imu_count", info.imu_count},
      {"frame", "body: origin shoulder centre, x right, y forward, z up (m)"},
      {"quat_order", "wxyz"},
      {"segments",
       {{"upper_arm", {{"length_m", info.upper_arm_length_m}}},
        {"forearm", {{"length_m", info.forearm_length_m}}}}},
      {"read_only", read_only},
      {"training", info.training_mode.empty() ? json(nullptr) : json(info.training_mode)},
  };
  return msg.dump();
}

}  // namespace armtrack::live
