#include "armtrack/offline/sensor_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "armtrack/calib/temperature.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/io/html_report.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/offline/allan_analysis.hpp"
#include "armtrack/offline/allan_charts.hpp"

namespace armtrack::offline {

namespace {

constexpr std::size_t kPlotPoints = 2500;

/// A chart with linear axes of one axis's values (y labelled with its name and unit).
io::Chart linear_chart(const std::string& title, const std::string& x_label,
                       const noise::AxisSeries& axis) {
  return {title, x_label, axis.name + " (" + axis.unit + ")", false, false, {}, {}, ""};
}

}  // namespace

void write_sensor_report(const SensorReportRun& run, const noise::Progress& progress) {
  const std::string& input = run.input;
  double rate = run.rate_hz;
  const io::ImuRecording rec = io::read_imu_csv(input);
  if (rec.samples.size() < 100) throw InputError(input + ": needs at least 100 samples");
  if (!(rate > 0)) rate = rec.rate_hz;
  if (!(rate > 0)) throw InputError(input + ": cannot infer the sample rate; give --rate");
  auto axes = imu_axes(input, rate);
  const std::size_t n = rec.samples.size();
  const std::size_t step = std::max<std::size_t>(1, n / kPlotPoints);
  io::Report rep{"armtrack sensor report — " + input,
                 std::to_string(n) + " samples at " + std::to_string(rate) + " Hz",
                 {}};

  std::vector<double> temp;
  for (const auto& s : rec.samples) temp.push_back(s.temp_c);
  if (rec.has_temp) {
    io::ReportSection drift{"Temperature drift",
                            "Least-squares line per axis (thesis §4.2); a polynomial "
                            "where the Bayesian information criterion prefers one (the x gyro).",
                            {}};
    io::ReportSection comp{"Raw vs temperature-compensated (normalised to 25 °C)", "", {}};
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return temp[a] < temp[b]; });
    for (auto& ax : axes) {
      const auto m = calib::fit_temperature(temp, ax.samples);
      io::Chart c = linear_chart(ax.name + " vs temperature", "temperature (°C)", ax);
      io::ChartSeries data{"measured", {}, "#1f77b4", true},
          line{"fitted line", {}, "#d62728", false, true};
      io::ChartSeries poly{"order-" + std::to_string(m.order) + " fit", {}, "#2ca02c", false, true};
      for (std::size_t k = 0; k < n; k += step) {
        const std::size_t i = order[k];
        c.x.push_back(temp[i]);
        data.y.push_back(ax.samples[i]);
        line.y.push_back(m.line.at(temp[i]));
        poly.y.push_back(m.use_poly ? m.poly.at(temp[i]) : NAN);
      }
      c.series = {data, line};
      if (m.use_poly) c.series.push_back(poly);
      char note[200];
      std::snprintf(note, sizeof note, "y = %.5g·T %+.5g   r = %.4f%s", m.line.slope,
                    m.line.intercept, m.line.r,
                    m.use_poly ? ("   (order-" + std::to_string(m.order) +
                                  " polynomial preferred: slope at the reference " +
                                  std::to_string(m.coefficient()) + ")")
                                     .c_str()
                               : "");
      c.note = note;
      drift.charts.push_back(c);
      io::Chart t = linear_chart(ax.name + " stationary", "time (s)", ax);
      io::ChartSeries raw{"raw", {}, "#ff7f0e"}, fixed{"compensated", {}, "#1f77b4"};
      for (std::size_t i = 0; i < n; ++i) ax.samples[i] -= m.offset(temp[i]);
      for (std::size_t i = 0; i < n; i += step) {
        t.x.push_back(rec.samples[i].t);
        raw.y.push_back(ax.samples[i] + m.offset(temp[i]));
        fixed.y.push_back(ax.samples[i]);
      }
      t.series = {raw, fixed};
      comp.charts.push_back(t);
    }
    rep.sections.push_back(drift);
    rep.sections.push_back(comp);
  }
  noise::ImuAllanOptions opt;
  opt.rate_hz = rate;
  const auto factors = noise::log_factors(1, std::max<std::size_t>(n / 9, 1), 150);
  const auto results = noise::analyse_axes(axes, factors, opt, progress);
  io::ReportSection allan{"Allan deviation (overlapping, temperature-compensated data)",
                          "Fitted slopes −½ (random walk, read at 1 s), +½ (rate random walk, read "
                          "at 3 s); bias instability = minimum / 0.664 (IEEE Std 952).",
                          {}};
  for (const auto& r : results) allan.charts.push_back(allan_chart(r));
  rep.sections.push_back(allan);
  io::write_html(run.output, rep);
}

}  // namespace armtrack::offline
