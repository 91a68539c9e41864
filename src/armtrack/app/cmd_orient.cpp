// `armtrack orient`: the orientation (q sensor → earth) of every sample of an IMU CSV or BROAD
// .hdf5 recording as the CSV `t,qw,qx,qy,qz`. See docs/orientation.md, 'Command line'.
#include <cstdio>
#include <iostream>

#include "armtrack/app/command.hpp"
#include "armtrack/calib/calibration_file.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/fusion/batch.hpp"
#include "armtrack/fusion/orientation_filter.hpp"
#include "armtrack/io/broad_hdf5.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/noise/noise_params_file.hpp"
#include "armtrack/noise/white_noise.hpp"

namespace armtrack::app {
namespace {

/// Sensor noise for the filters' rest detection: from the Allan characterisation (`FILE`), read
/// off the recording's still stretches (`auto`) or left at the filters' defaults (`none`). The
/// largest axis counts: rest detection must not mistake the noisiest axis for motion.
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
  std::fprintf(stderr, "sensor noise (%s): gyro %.4g °/√s, accelerometer %.4g m/s²/√Hz\n",
               how == "auto" ? "from the recording's still stretches" : how.c_str(),
               units::rad_to_deg(n.gyr_arw), n.acc_vrw);
  return n;
}

int run_orient(const std::string& input, const std::string& output, const std::string& filter,
               bool no_mag, const std::string& noise_file, const std::string& calibration) {
  const auto names = fusion::estimator_names();
  if (std::find(names.begin(), names.end(), filter) == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("unknown filter '" + filter + "' (known: " + known + ")");
  }
  std::fprintf(stderr, "reading %s\n", input.c_str());
  io::ImuRecording rec =
      io::is_hdf5(input) ? io::broad_to_imu(io::read_broad_hdf5(input)) : io::read_imu_csv(input);
  if (!calibration.empty()) {
    const calib::Calibration cal = calib::load(calibration);
    for (auto& s : rec.samples) calib::apply(cal, s);
    std::fprintf(stderr, "applied the calibration of device '%s' (%s) from %s\n",
                 cal.device_id.c_str(), cal.date.c_str(), calibration.c_str());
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
  series.noise = sensor_noise(noise_file, series);
  const bool use_mag = rec.has_mag && !no_mag;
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
  const auto result = fusion::estimate(filter, series, use_mag, [&](double f) {
    const int pct = int(f * 100);
    if (pct != last_pct) {
      last_pct = pct;
      std::fprintf(stderr, "\r%s: %3d%%", filter.c_str(), pct);
    }
  });
  std::fprintf(stderr, "\n");
  if (result.saturated) {
    std::fprintf(stderr, "warning: %zu samples with the gyro at its measurement range\n",
                 result.saturated);
  }
  io::CsvWriter w(output, {"t", "qw", "qx", "qy", "qz"});
  for (std::size_t i = 0; i < n; ++i) {
    if (interrupted()) return 1;
    const Quat& q = result.quat[i];
    w.row({rec.samples[i].t, q.w(), q.x(), q.y(), q.z()});
  }
  w.commit();
  std::fprintf(stderr, "wrote %zu orientations to %s\n", n, output.c_str());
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
