#include "armtrack/offline/arm_recording.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"

namespace armtrack::offline {
namespace {

io::ImuRecording segment_of(const io::CsvTable& table, const std::string& input,
                            const std::string& segment) {
  const auto segs = io::imu_segments(table);
  if (std::find(segs.begin(), segs.end(), segment) == segs.end()) {
    std::string have;
    for (const auto& s : segs) have += (have.empty() ? "" : ", ") + (s.empty() ? "(none)" : s);
    throw InputError(input + ":1: missing segment '" + segment + "' (columns " + segment +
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
  const io::ImuRecording ua = segment_of(table, input, "upper_arm");
  const io::ImuRecording fa = segment_of(table, input, "forearm");
  const std::size_t n = ua.samples.size();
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
  arm::ArmTracker tracker(config);
  std::vector<double> row;
  int last_pct = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (hooks.interrupted && hooks.interrupted()) return {};
    const double cable = cable_col ? table.at(i, *cable_col) : kNaN;
    const arm::ArmPose& p = tracker.update(ua.samples[i], fa.samples[i], cable);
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
    throw InputError(input + ": the start protocol '" + config.start +
                     "' was not found (needs ≥ 3 s still in the N-pose, 3 elbow flexion cycles, "
                     "2 shoulder flexion cycles, then a rest)");
  }
  w.commit();
  return {true, n, tracker.calibration().t_end};
}

}  // namespace armtrack::offline
