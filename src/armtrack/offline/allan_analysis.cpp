#include "armtrack/offline/allan_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "armtrack/core/error.hpp"
#include "armtrack/io/atomic_file.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/html_report.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/offline/allan_charts.hpp"

namespace armtrack::offline {

std::vector<double> read_data_column(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::vector<double> v;
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    double d = 0.0;
    std::string rest;
    if (!(ss >> d) || (ss >> rest) || !std::isfinite(d))
      throw InputError(path + ":" + std::to_string(lineno) + ": expected one number, got '" +
                       line.substr(first) + "'");
    v.push_back(d);
  }
  if (v.size() < 3)
    throw InputError(path + ": needs at least 3 data points, has " + std::to_string(v.size()));
  return v;
}

std::vector<noise::AxisSeries> imu_axes(const std::string& path, double& rate_hz) {
  const io::ImuRecording rec = io::read_imu_csv(path);
  if (rec.samples.size() < 10) throw InputError(path + ": needs at least 10 samples");
  if (!(rate_hz > 0)) rate_hz = rec.rate_hz;
  if (!(rate_hz > 0)) throw InputError(path + ": cannot infer the sample rate; give --rate");
  std::vector<noise::AxisSeries> axes;
  const char* names[] = {"gx", "gy", "gz", "ax", "ay", "az"};
  for (int k = 0; k < 6; ++k) {
    noise::AxisSeries s{names[k], k < 3 ? "rad/s" : "m/s^2", {}};
    s.samples.reserve(rec.samples.size());
    for (const auto& smp : rec.samples) s.samples.push_back(k < 3 ? smp.gyr[k] : smp.acc[k - 3]);
    axes.push_back(std::move(s));
  }
  return axes;
}

std::vector<noise::AllanPoint> allan_of_column(const ColumnAllanRun& run,
                                               const noise::Progress& progress) {
  const std::vector<double> data = read_data_column(run.input);
  const auto factors =
      run.factors(noise::max_averaging_factor(run.options.dev, data.size()));
  const auto pts = noise::analyse(data, run.options, factors, progress);
  if (pts.empty()) throw InputError(run.input + ": too few data points for any averaging factor");
  io::CsvWriter w(run.output, {"tau", "m", "n", "dev", "dev_lo", "dev_hi", "alpha"});
  for (const auto& p : pts)
    w.row({p.tau, static_cast<double>(p.m), static_cast<double>(p.n), p.dev, p.dev_lo, p.dev_hi,
           static_cast<double>(p.alpha)});
  w.commit();
  return pts;
}

void write_column_allan_plot(const std::string& path, const ColumnAllanRun& run,
                             const std::string& dev_label,
                             const std::vector<noise::AllanPoint>& points) {
  noise::AxisResult r;
  r.name = dev_label;
  r.curve = points;
  std::vector<double> tau, dev_values;
  for (const auto& p : points) {
    tau.push_back(p.tau);
    dev_values.push_back(p.dev);
  }
  r.params = noise::extract_ieee952(tau, dev_values);
  io::write_html(path, {std::string(noise::dev_name(run.options.dev)) + " — " + run.input,
                        "",
                        {{dev_label, "", {allan_chart(r)}}}});
}

std::vector<noise::AxisResult> allan_of_imu(const ImuAllanRun& run,
                                            const noise::Progress& progress) {
  double rate = run.rate_hz;
  auto axes = imu_axes(run.input, rate);
  const std::size_t n = axes.front().samples.size();
  const auto factors = run.factors(std::max<std::size_t>(n / 9, 1));
  noise::ImuAllanOptions opt;
  opt.rate_hz = rate;
  const auto results = noise::analyse_axes(axes, factors, opt, progress);
  std::vector<std::string> cols = {"tau", "m"};
  for (const auto& r : results)
    for (const char* s : {"", "_lo", "_hi", "_alpha"}) cols.push_back(r.name + s);
  io::CsvWriter w(run.output, cols);
  for (std::size_t i = 0; i < results.front().curve.size(); ++i) {
    std::vector<double> row = {results.front().curve[i].tau,
                               static_cast<double>(results.front().curve[i].m)};
    for (const auto& r : results) {
      const auto& p = r.curve[i];
      row.insert(row.end(), {p.dev, p.dev_lo, p.dev_hi, static_cast<double>(p.alpha)});
    }
    w.row(row);
  }
  w.commit();
  return results;
}

void write_noise_params(const std::string& path, const std::vector<noise::AxisResult>& axes,
                        const std::string& source) {
  io::AtomicFile f(path);
  f.stream() << noise::params_json(axes, source);
  f.commit();
}

void write_imu_allan_plot(const std::string& path, const std::string& source,
                          const std::vector<noise::AxisResult>& axes) {
  io::Report rep{
      "Allan deviation — " + source, "Overlapping ADEV, 68.3 % bounds, IEEE Std 952 fits", {}};
  for (const auto& r : axes) rep.sections.push_back({r.name, params_note(r), {allan_chart(r)}});
  io::write_html(path, rep);
}

}  // namespace armtrack::offline
