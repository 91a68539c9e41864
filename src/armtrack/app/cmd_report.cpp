// `armtrack report --input STILL.csv --output report.html`: the thesis' chapter-4 figures from a
// stationary recording — temperature drift with the fitted line and r (Figs. 4.8–4.10, 4.17–4.19),
// raw vs temperature-compensated data (Figs. 4.11–4.13, 4.20–4.22) and the Allan deviation of
// every axis with fitted slopes and read-off points (Figs. 4.14–4.16, 4.23–4.25).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>

#include "armtrack/app/command.hpp"
#include "armtrack/offline/allan_analysis.hpp"
#include "armtrack/offline/allan_charts.hpp"
#include "armtrack/calib/temperature.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/io/html_report.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/noise/allan.hpp"

namespace armtrack::app {
namespace {

constexpr std::size_t kPlotPoints = 2500;

int run_report(const std::string& input, const std::string& output, double rate) {
  const io::ImuRecording rec = io::read_imu_csv(input);
  if (rec.samples.size() < 100) throw InputError(input + ": needs at least 100 samples");
  if (!(rate > 0)) rate = rec.rate_hz;
  if (!(rate > 0)) throw InputError(input + ": cannot infer the sample rate; give --rate");
  auto axes = offline::imu_axes(input, rate);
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
      io::Chart c{ax.name + " vs temperature",
                  "temperature (°C)",
                  ax.name + " (" + ax.unit + ")",
                  false,
                  false,
                  {},
                  {},
                  ""};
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
      io::Chart t{ax.name + " stationary",
                  "time (s)",
                  ax.name + " (" + ax.unit + ")",
                  false,
                  false,
                  {},
                  {},
                  ""};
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
  const auto results = noise::analyse_axes(axes, factors, opt, [](std::size_t d, std::size_t t) {
    std::fprintf(stderr, "\rreport: allan %3zu%%%s", 100 * d / t, d == t ? "\n" : "");
  });
  io::ReportSection allan{"Allan deviation (overlapping, temperature-compensated data)",
                          "Fitted slopes −½ (random walk, read at 1 s), +½ (rate random walk, read "
                          "at 3 s); bias instability = minimum / 0.664 (IEEE Std 952).",
                          {}};
  for (const auto& r : results) allan.charts.push_back(offline::allan_chart(r));
  rep.sections.push_back(allan);
  io::write_html(output, rep);
  std::fprintf(stderr, "wrote %s\n", output.c_str());
  return 0;
}

const Registration reg{
    "report", "HTML report of the chapter-4 sensor figures from a recording", [](CLI::App& sub) {
      auto input = std::make_shared<std::string>();
      auto output = std::make_shared<std::string>();
      auto rate = std::make_shared<double>(0.0);
      sub.add_option("--input", *input, "Stationary IMU CSV (with temp)")->required();
      sub.add_option("--output", *output, "HTML page to write")->required();
      sub.add_option("--rate", *rate, "Sample rate, Hz (default from t)");
      return [=] { return run_report(*input, *output, *rate); };
    }};

}  // namespace
}  // namespace armtrack::app
