#include "armtrack/offline/orient_recording.hpp"

#include <algorithm>
#include <cstdio>

#include "armtrack/calib/calibration_file.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/io/broad_hdf5.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/noise/noise_params_file.hpp"
#include "armtrack/noise/white_noise.hpp"

namespace armtrack::offline {

fusion::SensorNoise sensor_noise(const std::string& how, const fusion::ImuSeries& series) {
  fusion::SensorNoise n;
  if (how == "none") return n;
  if (how == "auto") {
    n.gyr_arw = noise::white_noise_density(series.gyr, series.rate_hz).maxCoeff();
    n.acc_vrw = noise::white_noise_density(series.acc, series.rate_hz).maxCoeff();
  } else {
    const auto p = noise::read_noise_params(how);
    if (p.gyro) n.gyr_arw = p.gyro->noise_density.maxCoeff();
    if (p.accel) n.acc_vrw = p.accel->noise_density.maxCoeff();
  }
  return n;
}

OrientRecordingResult orient_recording(const OrientRecordingRun& run,
                                       const OrientRecordingHooks& hooks) {
  const auto message = [&](const std::string& line) {
    if (hooks.message) hooks.message(line);
  };
  const std::string& input = run.input;
  const auto names = fusion::estimator_names();
  if (std::find(names.begin(), names.end(), run.filter) == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("unknown filter '" + run.filter + "' (known: " + known + ")");
  }
  message("reading " + input);
  io::ImuRecording rec =
      io::is_hdf5(input) ? io::broad_to_imu(io::read_broad_hdf5(input)) : io::read_imu_csv(input);
  if (!run.calibration.empty()) {
    const calib::Calibration cal = calib::load(run.calibration);
    for (auto& s : rec.samples) calib::apply(cal, s);
    message("applied the calibration of device '" + cal.device_id + "' (" + cal.date +
            ") from " + run.calibration);
  }
  if (rec.samples.size() < 2 || !(rec.rate_hz > 0)) {
    throw InputError(input + ": needs at least two samples with increasing time");
  }
  fusion::ImuSeries series;
  series.rate_hz = rec.rate_hz;
  const std::size_t n = rec.samples.size();
  series.gyr.reserve(n);
  series.acc.reserve(n);
  for (const auto& s : rec.samples) {
    series.gyr.push_back(s.gyr);
    series.acc.push_back(s.acc);
  }
  series.noise = sensor_noise(run.noise, series);
  if (run.noise != "none") {
    char buf[160];
    std::snprintf(buf, sizeof buf, "): gyro %.4g °/√s, accelerometer %.4g m/s²/√Hz",
                  units::rad_to_deg(series.noise.gyr_arw), series.noise.acc_vrw);
    message("sensor noise (" +
            (run.noise == "auto" ? std::string("from the recording's still stretches")
                                 : run.noise) +
            buf);
  }
  const bool use_mag = rec.has_mag && run.use_mag;
  if (use_mag) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!rec.samples[i].mag.allFinite()) {
        throw InputError(
            input + ": sample " + std::to_string(i) + " (t=" + std::to_string(rec.samples[i].t) +
            "): non-finite magnetometer value (use --no-mag to ignore the magnetometer)");
      }
      series.mag.push_back(rec.samples[i].mag);
    }
  }
  int last_pct = -1;
  const auto result = fusion::estimate(run.filter, series, use_mag, [&](double f) {
    const int pct = int(f * 100);
    if (pct != last_pct) {
      last_pct = pct;
      if (hooks.progress) hooks.progress(pct);
    }
  });
  if (hooks.progress_end) hooks.progress_end();
  if (result.saturated) {
    message("warning: " + std::to_string(result.saturated) +
            " samples with the gyro at its measurement range");
  }
  io::CsvWriter w(run.output, {"t", "qw", "qx", "qy", "qz"});
  for (std::size_t i = 0; i < n; ++i) {
    if (hooks.interrupted && hooks.interrupted()) return {};
    const Quat& q = result.quat[i];
    w.row({rec.samples[i].t, q.w(), q.x(), q.y(), q.z()});
  }
  w.commit();
  return {true, n, result.saturated};
}

}  // namespace armtrack::offline
