// `armtrack arm --input FILE --config arm.json --output FILE [--joints]
// [--calibration SEGMENT=CAL.json]…`: the arm pose of every
// sample of a recording (design.md; two IMUs, or the forearm alone: table-top), by the same online
// tracker the live pipeline runs.
#include <cstdio>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/progress.hpp"
#include "armtrack/arm/arm_config.hpp"
#include "armtrack/calib/calibration_file.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/offline/arm_recording.hpp"

namespace armtrack::app {
namespace {

/// `--calibration SEGMENT=FILE`: the file replaces arm.json's `sensors.<segment>`.
void apply_calibrations(const std::vector<std::string>& specs, arm::ArmConfig& config) {
  for (const auto& spec : specs) {
    const auto eq = spec.find('=');
    const std::string seg = spec.substr(0, eq);
    if (eq == std::string::npos || (seg != "upper_arm" && seg != "forearm"))
      throw UsageError("--calibration must be upper_arm=FILE or forearm=FILE (got '" + spec + "')");
    const calib::Calibration cal = calib::load(spec.substr(eq + 1));
    (seg == "upper_arm" ? config.upper_arm_sensor : config.forearm_sensor) = cal;
    std::fprintf(stderr,
                 "%s: calibration of device '%s' (%s) from %s (replaces arm.json's "
                 "sensors.%s)\n",
                 seg.c_str(), cal.device_id.c_str(), cal.date.c_str(), spec.substr(eq + 1).c_str(),
                 seg.c_str());
  }
}

int run_arm(const std::string& input, const std::string& config_path, const std::string& output,
            bool joints, const std::vector<std::string>& calibrations) {
  std::vector<std::filesystem::path> inputs{input, config_path};
  for (const auto& spec : calibrations) inputs.emplace_back(spec.substr(spec.find('=') + 1));
  check_outputs({{"--output", output}}, inputs);
  offline::ArmRecordingRun run;
  run.config = arm::read_arm_config(config_path);
  apply_calibrations(calibrations, run.config);
  run.input = input;
  run.config_name = config_path;
  run.output = output;
  run.joints = joints;
  offline::ArmRecordingHooks hooks;
  hooks.message = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  ProgressLine progress("arm");
  hooks.progress = [&progress](int pct) { progress.percent(pct); };
  hooks.interrupted = interrupted;
  const offline::ArmRecordingResult r = offline::track_arm_recording(run, hooks);
  if (!r.completed) return 1;
  std::fprintf(stderr, "calibrated at t = %.2f s; wrote %zu poses to %s\n", r.calibrated_t,
               r.poses, output.c_str());
  return 0;
}

const Registration reg{
    "arm", "Arm pose, hook-tip position and hook opening from a recording (two IMUs or table-top)",
    [](CLI::App& sub) {
      auto input = std::make_shared<std::string>();
      auto config = std::make_shared<std::string>();
      auto output = std::make_shared<std::string>();
      auto joints = std::make_shared<bool>(false);
      auto calibrations = std::make_shared<std::vector<std::string>>();
      sub.add_option("--input", *input,
                     "IMU CSV with segment prefixes upper_arm.*, forearm.* (forearm.* alone: "
                     "table-top mode) and cable_mm")
          ->required();
      sub.add_option("--config", *config, "arm.json (segments, mountings, sensors, hook, start)")
          ->required();
      sub.add_option("--output", *output,
                     "Pose CSV t,elbow_*,hook_*,hook_open_mm,upper_arm.q*,forearm.q*,calibrated,"
                     "at_rest")
          ->required();
      sub.add_flag("--joints", *joints, "Also write the joint angles (rad)");
      sub.add_option("--calibration", *calibrations,
                     "SEGMENT=CAL.json (upper_arm or forearm; repeatable): that IMU's calibration "
                     "from `armtrack calibrate`, in place of arm.json's sensors.SEGMENT");
      return [=] { return run_arm(*input, *config, *output, *joints, *calibrations); };
    }};

}  // namespace
}  // namespace armtrack::app
