#include "armtrack/offline/calibration_procedures.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "armtrack/calib/cable.hpp"
#include "armtrack/calib/offsets.hpp"
#include "armtrack/calib/temperature.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"

namespace armtrack::offline {
namespace {

__attribute__((format(printf, 1, 2))) std::string text(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

void say(const ReportLine& report, const std::string& line) {
  if (report) report(line);
}

calib::Calibration begin(const CalibrationStart& a) {
  calib::Calibration c;
  if (!a.update.empty()) c = calib::load(a.update);
  c.device_id = a.device != "unknown" || c.device_id.empty() ? a.device : c.device_id;
  c.date = calib::today();
  for (const auto& in : a.inputs)
    c.sources.push_back(std::filesystem::path(in).filename().string());
  return c;
}

io::ImuRecording read_one(const CalibrationStart& a, std::size_t index = 0) {
  if (a.inputs.size() <= index) throw UsageError("missing --input");
  io::ImuRecording r = io::read_imu_csv(a.inputs[index]);
  if (r.samples.size() < 10) throw InputError(a.inputs[index] + ": needs at least 10 samples");
  return r;
}

Eigen::Vector3d mean_acc(const io::ImuRecording& r) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& s : r.samples) m += s.acc;
  return m / static_cast<double>(r.samples.size());
}

}  // namespace

calib::Calibration gyro_bias_calibration(const CalibrationStart& a, std::size_t power_up,
                                         const ReportLine& report) {
  const auto rec = read_one(a);
  calib::GyroBias b;
  try {
    b = power_up ? calib::gyro_bias_power_up(rec.samples, power_up)
                 : calib::gyro_bias_from_rest(rec.samples);
  } catch (const std::invalid_argument& e) {
    throw InputError(a.inputs[0] + ": " + e.what());
  }
  auto c = begin(a);
  c.gyro_bias = b.bias;
  say(report, text("gyro bias (rad/s): %.6g %.6g %.6g from %zu still samples", b.bias.x(),
                   b.bias.y(), b.bias.z(), b.samples));
  return c;
}

calib::Calibration temperature_calibration(const CalibrationStart& a, const ReportLine& report) {
  const auto rec = read_one(a);
  if (!rec.has_temp) throw InputError(a.inputs[0] + ": no temp column");
  std::vector<double> time, t;
  for (const auto& s : rec.samples) {
    time.push_back(s.t);
    t.push_back(s.temp_c);
  }
  // A slope needs a temperature change: below kMinTemperatureSpanC (≈ 14 steps of the ADIS16350's
  // 0.14 °C temperature output) quantisation and bias wander decide the fit, not the temperature.
  const auto [t_min, t_max] = std::minmax_element(t.begin(), t.end());
  const double span = t.empty() ? 0.0 : *t_max - *t_min;
  if (!(span >= kMinTemperatureSpanC)) {
    throw InputError(a.inputs[0] + ": the temperature changed by only " + text("%.2f", span) +
                     " °C; a temperature calibration needs at least " +
                     text("%.0f", kMinTemperatureSpanC) +
                     " °C (warm or cool the board while it records, thesis §4.2.1)");
  }
  std::vector<std::vector<double>> channels(6);
  for (int k = 0; k < 6; ++k)
    for (const auto& s : rec.samples)
      channels[std::size_t(k)].push_back(k < 3 ? s.gyr[k] : s.acc[k - 3]);
  // The sense elements follow the temperature reading with a lag (§4.2.1's heat gun / cold spray
  // changes are fast): estimated from all six channels together and undone before the fits.
  const double lag = calib::estimate_thermal_lag(time, t, channels);
  const std::vector<double> element = calib::lagged_temperature(time, t, lag);
  say(report,
      text("thermal lag of the sense elements behind the temperature reading: %.2f s", lag));
  auto c = begin(a);
  const char* names[] = {"gx", "gy", "gz", "ax", "ay", "az"};
  for (int k = 0; k < 6; ++k) {
    const auto m = calib::fit_temperature(element, channels[std::size_t(k)]);
    (k < 3 ? c.gyro_temp_coeff : c.acc_temp_coeff)[k % 3] = m.coefficient();
    c.reference_temp_c = m.reference_temp_c;
    say(report, text("%s: %.6g ± %.2g %s/°C at %.0f °C, line r = %.4f%s", names[k],
                     m.coefficient(), m.coefficient_se, k < 3 ? "rad/s" : "m/s^2",
                     m.reference_temp_c, m.line.r,
                     m.use_poly ? (" (order-" + std::to_string(m.order) +
                                   " polynomial chosen over the line; its slope is stored)")
                                      .c_str()
                                : ""));
  }
  return c;
}

calib::Calibration flip_calibration(const CalibrationStart& a, const ReportLine& report) {
  const Eigen::Vector3d o = calib::flip_offset(mean_acc(read_one(a, 0)), mean_acc(read_one(a, 1)));
  auto c = begin(a);
  c.acc_offset = o;
  say(report, text("accelerometer offset (m/s^2): %.5g %.5g %.5g", o.x(), o.y(), o.z()));
  return c;
}

calib::Calibration six_position_calibration(const CalibrationStart& a, const ReportLine& report) {
  std::vector<Eigen::Vector3d> means;
  for (std::size_t k = 0; k < 6; ++k) means.push_back(mean_acc(read_one(a, k)));
  const auto r = calib::six_position(means);
  auto c = begin(a);
  c.acc_offset = r.offset;
  c.acc_matrix = r.matrix;
  say(report, text("offset (m/s^2): %.5g %.5g %.5g, residual %.3g m/s^2", r.offset.x(),
                   r.offset.y(), r.offset.z(), r.residual_rms));
  return c;
}

calib::Calibration cable_calibration(const CalibrationStart& a, const CableProcedure& cable,
                                     const ReportLine& report) {
  if (a.inputs.empty()) throw UsageError("missing --input");
  const io::CsvTable t = io::read_csv(a.inputs[0]);
  double scale = cable.scale;
  if (auto col = t.find("step_lsb")) {
    scale = calib::median_step_scale(t.column("step_lsb"));
    say(report, text("median step: %.4g LSB/mm (%.5f mm/LSB)", scale, 1.0 / scale));
  }
  if (!(scale > 0)) throw UsageError("give --scale LSB/mm or a step_lsb column");
  auto c = begin(a);
  c.cable_lsb_per_mm = scale;
  c.hook_per_cable = calib::hook_ratio(cable.r_hook, cable.r_cable);
  if (t.find("zero_lsb")) {
    const auto zero = t.column("zero_lsb"), open = t.column("open_lsb"),
               meas = t.column("measured_mm");
    c.cable_zero_lsb = calib::average_zero(zero);
    say(report, text("zero  open  diff  calc_mm  meas_mm  diff_%%  | averaged zero %.0f: diff  "
                     "calc_mm  diff_%%",
                     c.cable_zero_lsb));
    for (std::size_t i = 0; i < zero.size(); ++i) {
      const auto r = calib::cable_row(zero[i], open[i], meas[i], scale);
      const auto z = calib::cable_row(c.cable_zero_lsb, open[i], meas[i], scale);
      std::string line = text("%.0f  %.0f  %.0f  %.2f  %.2f  %.3g  | %.0f  %.2f  %.3g", r.zero_lsb,
                              r.open_lsb, r.difference_lsb, r.calculated_mm, r.measured_mm,
                              r.difference_pct, z.difference_lsb, z.calculated_mm,
                              z.difference_pct);
      if (t.find("hook_measured_mm")) {
        const auto h =
            calib::hook_row(z.calculated_mm, t.column("hook_measured_mm")[i], c.hook_per_cable);
        line += text("  | hook %.2f vs %.2f mm: %.3g %%", h.hook_calculated_mm,
                     h.hook_measured_mm, h.difference_pct);
      }
      say(report, line);
    }
  }
  return c;
}

}  // namespace armtrack::offline
