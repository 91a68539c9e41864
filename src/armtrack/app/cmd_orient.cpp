// `armtrack orient`: the orientation (q sensor → earth) of every sample of an IMU CSV or BROAD
// .hdf5 recording as the CSV `t,qw,qx,qy,qz`. See docs/orientation.md, 'Command line'.
#include <cstdio>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/progress.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/fusion/orientation_filter.hpp"
#include "armtrack/offline/orient_recording.hpp"

namespace armtrack::app {
namespace {

int run_orient(const std::string& input, const std::string& output, const std::string& filter,
               bool no_mag, const std::string& noise_file, const std::string& calibration) {
  check_outputs({{"--output", output}}, {input, noise_file, calibration});
  offline::OrientRecordingRun run;
  run.input = input;
  run.output = output;
  run.filter = filter;
  run.use_mag = !no_mag;
  run.noise = noise_file;
  run.calibration = calibration;
  offline::OrientRecordingHooks hooks;
  hooks.message = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  ProgressLine progress(filter);
  hooks.progress = [&progress](int pct) { progress.percent(pct); };
  hooks.progress_end = [&progress] { progress.percent(100); };
  hooks.interrupted = interrupted;
  const offline::OrientRecordingResult r = offline::orient_recording(run, hooks);
  if (!r.completed) return 1;
  std::fprintf(stderr, "wrote %zu orientations to %s\n", r.orientations, output.c_str());
  return 0;
}

const Registration reg{
    "orient", "Estimate orientation from an IMU CSV or BROAD .hdf5 file", [](CLI::App& sub) {
      auto input = std::make_shared<std::string>();
      auto output = std::make_shared<std::string>();
      auto filter = std::make_shared<std::string>(fusion::filter_names().front());
      auto no_mag = std::make_shared<bool>(false);
      auto noise_file = std::make_shared<std::string>("auto");
      auto calibration = std::make_shared<std::string>();
      sub.add_option("--input", *input, "IMU CSV or BROAD .hdf5")->required();
      sub.add_option("--output", *output, "Orientation CSV t,qw,qx,qy,qz")->required();
      sub.add_option("--filter", *filter,
                     "Estimator: armtrack (default), vqf, madgwick, mahony, baseline, "
                     "armtrack-offline");
      sub.add_flag("--no-mag", *no_mag, "Ignore the magnetometer");
      sub.add_option("--noise", *noise_file,
                     "Sensor white noise for rest detection: a JSON from `armtrack allan --imu "
                     "--params`, auto (default: read off the recording's still stretches) or "
                     "none (the filters' defaults)");
      sub.add_option("--calibration", *calibration,
                     "Calibration JSON from `armtrack calibrate`: gyro bias, accelerometer "
                     "offset/matrix and temperature coefficients applied to every sample first");
      return
          [=] { return run_orient(*input, *output, *filter, *no_mag, *noise_file, *calibration); };
    }};

}  // namespace
}  // namespace armtrack::app
