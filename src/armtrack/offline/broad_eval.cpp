#include "armtrack/offline/broad_eval.hpp"

#include <algorithm>

#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/fusion/batch.hpp"
#include "armtrack/io/csv.hpp"

namespace armtrack::offline {

namespace fs = std::filesystem;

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

BroadEvaluationResult evaluate_broad(const BroadEvaluation& eval,
                                     const BroadEvaluationHooks& hooks) {
  const fs::path& dir = eval.dir;
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": not a directory");
  BroadEvaluationResult res;
  std::vector<fs::path>& files = res.trials;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".hdf5" || e.path().extension() == ".h5") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir.string() + ": no .hdf5 trials");
  res.filters = eval.filters.empty() ? fusion::estimator_names() : eval.filters;
  for (const auto& f : res.filters) {
    const auto names = fusion::estimator_names();
    if (std::find(names.begin(), names.end(), f) == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw UsageError("unknown filter '" + f + "' (known: " + known + ")");
    }
  }
  if (eval.six_d) res.modes.push_back("6D");
  if (eval.nine_d) res.modes.push_back("9D");

  for (std::size_t fi = 0; fi < files.size(); ++fi) {
    const auto trial = decimated(io::read_broad_hdf5(files[fi]), eval.decimate);
    fusion::ImuSeries series{trial.rate_hz, trial.gyr, trial.acc, trial.mag, {}};
    if (trial.opt_quat.size() != trial.size() || trial.movement.size() != trial.size()) {
      throw InputError(files[fi].string() + ": needs 'opt_quat' and 'movement' for scoring");
    }
    for (const auto& f : res.filters) {
      for (const auto& m : res.modes) {
        if (hooks.interrupted && hooks.interrupted()) return res;
        if (hooks.progress) hooks.progress(fi + 1, files.size(), trial.name, f, m);
        const bool nine = m == "9D";
        const auto est = fusion::estimate(f, series, nine);
        res.scores.push_back(
            {trial.name, f, m, fusion::broad_rmse(est.quat, trial.opt_quat, trial.movement, !nine)});
      }
    }
  }
  res.completed = true;
  return res;
}

fusion::ErrorRmse mean_score(const BroadEvaluationResult& result, const std::string& filter,
                             const std::string& mode) {
  double t = 0, h = 0, i = 0;
  int k = 0;
  for (const auto& r : result.scores) {
    if (r.filter != filter || r.mode != mode) continue;
    t += r.err.total;
    h += r.err.heading;
    i += r.err.inclination;
    ++k;
  }
  fusion::ErrorRmse mean;
  mean.total = t / k;
  mean.heading = h / k;
  mean.inclination = i / k;
  return mean;
}

void write_broad_scores_csv(const std::string& path, const BroadEvaluationResult& result) {
  auto deg = [](double r) { return units::rad_to_deg(r); };
  const auto& files = result.trials;
  const auto& filters = result.filters;
  io::CsvWriter w(
      path, {"trial_index", "filter_index", "mode_9d", "total_deg", "heading_deg", "incl_deg"});
  for (const auto& r : result.scores) {
    const double ti =
        double(std::find_if(files.begin(), files.end(),
                            [&](const fs::path& p) { return p.stem().string() == r.trial; }) -
               files.begin());
    const double fi = double(std::find(filters.begin(), filters.end(), r.filter) - filters.begin());
    w.row({ti, fi, r.mode == "9D" ? 1.0 : 0.0, deg(r.err.total), deg(r.err.heading),
           deg(r.err.inclination)});
  }
  w.commit();
}

}  // namespace armtrack::offline
