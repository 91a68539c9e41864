#include "armtrack/offline/arm_recording.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "armtrack/arm/board_tracker.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"

namespace armtrack::offline {
namespace {

/// `segment`'s samples; `missing` names what is missing in the error.
io::ImuRecording segment_of(const io::CsvTable& table, const std::string& input,
                            const std::string& segment, const std::string& missing) {
  const auto segs = io::imu_segments(table);
  if (std::find(segs.begin(), segs.end(), segment) == segs.end()) {
    std::string have;
    for (const auto& s : segs) have += (have.empty() ? "" : ", ") + (s.empty() ? "(none)" : s);
    throw InputError(input + ":1: missing segment " + missing + " (columns " + segment +
                     ".gx…; segments found: " + (have.empty() ? "none" : have) + ")");
  }
  return io::imu_from_table(table, segment);
}

}  // namespace

std::vector<std::string> arm_pose_columns(bool joints) {
  std::vector<std::string> cols = {
      "t",          "elbow_x",      "elbow_y",      "elbow_z",      "hook_x",       "hook_y",
      "hook_z",     "hook_open_mm", "upper_arm.qw", "upper_arm.qx", "upper_arm.qy", "upper_arm.qz",
      "forearm.qw", "forearm.qx",   "forearm.qy",   "forearm.qz",   "calibrated",   "at_rest"};
  if (joints) {
    for (const char* c : {"shoulder_plane", "shoulder_elevation", "shoulder_rotation",
                          "elbow_flexion", "elbow_carrying", "pronation"})
      cols.emplace_back(c);
  }
  return cols;
}

ArmRecordingResult track_arm_recording(const ArmRecordingRun& run,
                                       const ArmRecordingHooks& hooks) {
  const auto message = [&](const std::string& line) {
    if (hooks.message) hooks.message(line);
  };
  const std::string& input = run.input;
  const arm::ArmConfig& config = run.config;
  message("reading " + input);
  const io::CsvTable table = io::read_csv(input);
  // Both IMUs: free-space; the forearm alone: table-top (arm.json must say start "table-top").
  const auto segs = io::imu_segments(table);
  const bool upper = std::find(segs.begin(), segs.end(), "upper_arm") != segs.end();
  const io::ImuRecording fa =
      segment_of(table, input, "forearm",
                 upper ? "'forearm'" : "'upper_arm' and 'forearm' (or 'forearm' alone: table-top)");
  const arm::TrackingMode mode = arm::tracking_mode_for(config, upper, true);
  const io::ImuRecording ua =
      upper ? segment_of(table, input, "upper_arm", "'upper_arm'") : io::ImuRecording{};
  if (mode == arm::TrackingMode::kTableTop)
    message("forearm IMU only: table-top mode (elbow on the pivot, upper arm not measured)");
  // A torso IMU (docs/arm.md, 'Moving trunk'): used when arm.json describes it.
  const bool torso_cols = std::find(segs.begin(), segs.end(), "torso") != segs.end();
  const bool use_torso = config.torso_imu && mode == arm::TrackingMode::kFreeSpace;
  if (use_torso && !torso_cols)
    throw InputError(input + ":1: missing segment 'torso' (arm.json has segments.torso: columns "
                     "torso.gx…; or remove segments.torso to track without it)");
  if (torso_cols && !use_torso)
    message("warning: " + input + ": torso.* columns ignored (" + run.config_name +
            " has no segments.torso)");
  const io::ImuRecording torso =
      use_torso ? segment_of(table, input, "torso", "'torso'") : io::ImuRecording{};
  if (use_torso) message("torso IMU: the pose is relative to the trunk");
  const std::size_t n = fa.samples.size();
  if (n < 2) throw InputError(input + ": needs at least two samples");
  if (fa.rate_hz > 0 && std::abs(fa.rate_hz - config.rate_hz) > 0.05 * config.rate_hz) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " samples at %.2f Hz, ", fa.rate_hz);
    char rate[64];
    std::snprintf(rate, sizeof rate, " says rate_hz %.2f (using the latter)", config.rate_hz);
    message("warning: " + input + buf + run.config_name + rate);
  }
  const auto cable_col = table.find("cable_mm");

  io::CsvWriter w(run.output, arm_pose_columns(run.joints));
  arm::BoardTracker tracker(config, mode);
  std::vector<double> row;
  int last_pct = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (hooks.interrupted && hooks.interrupted()) return {};
    const double cable = cable_col ? table.at(i, *cable_col) : kNaN;
    const arm::ArmPose& p = tracker.update(upper ? &ua.samples[i] : nullptr, fa.samples[i], cable,
                                           use_torso ? &torso.samples[i] : nullptr);
    const Quat qu = canonical(p.upper_arm), qf = canonical(p.forearm);
    row = {p.t,
           p.elbow.x(),
           p.elbow.y(),
           p.elbow.z(),
           p.hook.x(),
           p.hook.y(),
           p.hook.z(),
           p.hook_open_mm,
           qu.w(),
           qu.x(),
           qu.y(),
           qu.z(),
           qf.w(),
           qf.x(),
           qf.y(),
           qf.z(),
           p.calibration == arm::CalibrationState::kTracking ? 1.0 : 0.0,
           p.at_rest ? 1.0 : 0.0};
    if (run.joints) {
      const auto& j = p.joints;
      row.insert(row.end(), {j.shoulder_plane, j.shoulder_elevation, j.shoulder_rotation,
                             j.elbow_flexion, j.elbow_carrying, j.pronation});
    }
    w.row(row);
    const int pct = static_cast<int>(100.0 * static_cast<double>(i + 1) / static_cast<double>(n));
    if (pct != last_pct) {
      last_pct = pct;
      if (hooks.progress) hooks.progress(pct);
    }
  }
  if (!tracker.calibration().done && config.start == "free-motion") {
    char conf[32];
    std::snprintf(conf, sizeof conf, "%.2f", tracker.pose().calibration_confidence);
    throw InputError(input + ": not enough motion to calibrate (free-motion start: the hinge "
                     "axes and the relative heading never became confident; confidence reached " +
                     std::string(conf) + " of 1; move the arm about the shoulder and the elbow)");
  }
  if (!tracker.calibration().done) {
    throw InputError(input + ": " + tracker.start_protocol_help());
  }
  if (tracker.slips() > 0)
    message("strap slips detected: " + std::to_string(tracker.slips()) +
            " (each slipped sensor's mounting re-estimated from the motion after it, without a "
            "restart)");
  w.commit();
  return {true, n, tracker.calibration().t_end};
}

}  // namespace armtrack::offline
