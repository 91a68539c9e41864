// `armtrack eval broad DIR`: the orientation estimators' per-trial and mean total / heading /
// inclination RMSE (degrees) on BROAD. See docs/orientation.md, 'Command line'.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "armtrack/app/command.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/fusion/batch.hpp"
#include "armtrack/fusion/scoring.hpp"
#include "armtrack/io/broad_hdf5.hpp"
#include "armtrack/io/csv.hpp"

namespace armtrack::app {
namespace {

struct Row {
  std::string trial, filter, mode;
  fusion::ErrorRmse err;
};

/// The trial as a slower IMU would have recorded it: every `n`-th sample of the accelerometer,
/// magnetometer and reference, the gyro averaged over the `n` samples (the rotation of the
/// interval, as an integrating gyro output).
io::BroadTrial decimated(const io::BroadTrial& t, unsigned n) {
  if (n <= 1) return t;
  io::BroadTrial d;
  d.name = t.name;
  d.rate_hz = t.rate_hz / n;
  for (std::size_t i = 0; i + n <= t.size(); i += n) {
    Vec3 g = Vec3::Zero();
    for (std::size_t k = 0; k < n; ++k) g += t.gyr[i + k];
    const std::size_t last = i + n - 1;
    d.gyr.push_back(g / double(n));
    d.acc.push_back(t.acc[last]);
    if (!t.mag.empty()) d.mag.push_back(t.mag[last]);
    if (!t.opt_quat.empty()) d.opt_quat.push_back(t.opt_quat[last]);
    if (!t.movement.empty()) d.movement.push_back(t.movement[last]);
  }
  return d;
}

int run_eval_broad(const std::string& dir, std::vector<std::string> filters,
                   const std::string& mode, const std::string& output, unsigned decimate) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a directory");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".hdf5" || e.path().extension() == ".h5") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir + ": no .hdf5 trials");
  if (filters.empty()) filters = fusion::estimator_names();
  for (const auto& f : filters) {
    const auto names = fusion::estimator_names();
    if (std::find(names.begin(), names.end(), f) == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw UsageError("unknown filter '" + f + "' (known: " + known + ")");
    }
  }
  std::vector<std::string> modes;
  if (mode == "6d" || mode == "both") modes.push_back("6D");
  if (mode == "9d" || mode == "both") modes.push_back("9D");

  std::vector<Row> rows;
  for (std::size_t fi = 0; fi < files.size(); ++fi) {
    const auto trial = decimated(io::read_broad_hdf5(files[fi]), decimate);
    fusion::ImuSeries series{trial.rate_hz, trial.gyr, trial.acc, trial.mag, {}};
    if (trial.opt_quat.size() != trial.size() || trial.movement.size() != trial.size()) {
      throw InputError(files[fi].string() + ": needs 'opt_quat' and 'movement' for scoring");
    }
    for (const auto& f : filters) {
      for (const auto& m : modes) {
        if (interrupted()) return 1;
        std::fprintf(stderr, "\r[%zu/%zu] %-40s %-18s %s   ", fi + 1, files.size(),
                     trial.name.c_str(), f.c_str(), m.c_str());
        const bool nine = m == "9D";
        const auto est = fusion::estimate(f, series, nine);
        rows.push_back({trial.name, f, m,
                        fusion::broad_rmse(est.quat, trial.opt_quat, trial.movement, !nine)});
      }
    }
  }
  std::fprintf(stderr, "\r%100s\r", "");

  auto deg = [](double r) { return units::rad_to_deg(r); };
  std::printf(
      "BROAD orientation error, RMSE over movement phases, degrees (6D: no magnetometer, constant "
      "heading offset removed)%s\n",
      decimate > 1 ? (", decimated by " + std::to_string(decimate)).c_str() : "");
  std::printf("%-38s %-18s %-4s %7s %7s %7s\n", "trial", "filter", "mode", "total", "heading",
              "incl");
  for (const auto& r : rows) {
    std::printf("%-38s %-18s %-4s %7.3f %7.3f %7.3f\n", r.trial.c_str(), r.filter.c_str(),
                r.mode.c_str(), deg(r.err.total), deg(r.err.heading), deg(r.err.inclination));
  }
  std::printf("\nMean over %zu trials\n%-18s %-4s %7s %7s %7s\n", files.size(), "filter", "mode",
              "total", "heading", "incl");
  for (const auto& f : filters) {
    for (const auto& m : modes) {
      double t = 0, h = 0, i = 0;
      int k = 0;
      for (const auto& r : rows) {
        if (r.filter != f || r.mode != m) continue;
        t += r.err.total;
        h += r.err.heading;
        i += r.err.inclination;
        ++k;
      }
      std::printf("%-18s %-4s %7.3f %7.3f %7.3f\n", f.c_str(), m.c_str(), deg(t / k), deg(h / k),
                  deg(i / k));
    }
  }
  if (!output.empty()) {
    io::CsvWriter w(
        output, {"trial_index", "filter_index", "mode_9d", "total_deg", "heading_deg", "incl_deg"});
    for (const auto& r : rows) {
      const double ti =
          double(std::find_if(files.begin(), files.end(),
                              [&](const fs::path& p) { return p.stem().string() == r.trial; }) -
                 files.begin());
      const double fi =
          double(std::find(filters.begin(), filters.end(), r.filter) - filters.begin());
      w.row({ti, fi, r.mode == "9D" ? 1.0 : 0.0, deg(r.err.total), deg(r.err.heading),
             deg(r.err.inclination)});
    }
    w.commit();
  }
  return 0;
}

const Registration reg{
    "eval", "Evaluate orientation filters on a benchmark (BROAD)", [](CLI::App& sub) {
      auto dir = std::make_shared<std::string>();
      auto filters = std::make_shared<std::vector<std::string>>();
      auto mode = std::make_shared<std::string>("both");
      auto output = std::make_shared<std::string>();
      auto* broad =
          sub.add_subcommand("broad", "BROAD trials (.hdf5) in DIR: per-trial and mean RMSE table");
      broad->add_option("dir", *dir, "Directory with BROAD .hdf5 trials")->required();
      broad->add_option("--filter", *filters, "Estimator(s) to run (default: all)")->delimiter(',');
      broad->add_option("--mode", *mode, "6d, 9d or both")
          ->check(CLI::IsMember({"6d", "9d", "both"}));
      broad->add_option("--output", *output, "Also write the per-trial rows to this CSV");
      auto decimate = std::make_shared<unsigned>(1);
      broad
          ->add_option("--decimate", *decimate,
                       "Evaluate at 1/N of the recorded rate (gyro averaged over N samples): "
                       "how the filters do on a slower IMU")
          ->check(CLI::Range(1u, 100u));
      sub.require_subcommand(1);
      return [=]() -> int { return run_eval_broad(*dir, *filters, *mode, *output, *decimate); };
    }};

}  // namespace
}  // namespace armtrack::app
