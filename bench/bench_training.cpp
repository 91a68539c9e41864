// Accuracy benchmark of the exercise engine on tracked poses (issue 12 targets): simulated
// `training-session`s (the default plan performed by the simulated patient, with its deliberate
// failures), each run through the emulated board into imu.csv exactly as `armtrack simulate`
// writes it, re-scored as `armtrack train` does (arm tracker → engine), and compared trial by
// trial with the engine on the true poses (truth_trials.csv).
//
//   bench_training [--seeds N] [--first-seed S] [--table-top] [--ideal] [--verbose] [--keep DIR]
//
// --table-top: the one-IMU board, scenario `training-session-table` (forearm IMU, elbow on the
// pivot, the table-top tracker). --ideal: error-free sensors (what is left is the tracker's own
// and the engine's).
//
// Targets: success/failure agreement 100 %, movement time within 0.1 s, range of motion within
// 2°, end-point error within 1 cm, aperture error within 0.5 mm.
#include <stdlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "armtrack/offline/rescore.hpp"
#include "armtrack/simulate/run_scenario.hpp"

namespace {

using namespace armtrack;
namespace fs = std::filesystem;

/// One row of a trials CSV by column name.
using Row = std::map<std::string, std::string>;

std::vector<Row> parse_trials_csv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> header;
  std::vector<Row> rows;
  const auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!l.empty() && l.back() == ',') cells.emplace_back();
    return cells;
  };
  while (std::getline(in, line)) {
    if (header.empty()) {
      header = split(line);
      continue;
    }
    const auto cells = split(line);
    Row r;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) r[header[i]] = cells[i];
    rows.push_back(std::move(r));
  }
  return rows;
}

double num(const Row& r, const char* key) {
  const auto it = r.find(key);
  return it == r.end() || it->second == "nan" ? NAN : std::stod(it->second);
}

/// Largest |tracked − true| of one metric, how many trials had it and how many of those were
/// within the target.
struct Worst {
  double target = 0.0;
  double max = 0.0;
  int n = 0;
  int within = 0;
  void add(double tracked, double truth) {
    if (std::isnan(tracked) && std::isnan(truth)) return;
    ++n;
    const double d = std::abs(tracked - truth);
    max = std::isnan(d) ? INFINITY : std::max(max, d);
    within += d <= target ? 1 : 0;
  }
  void merge(const Worst& o) {
    max = std::max(max, o.max);
    n += o.n;
    within += o.within;
  }
};

struct SeedScore {
  int trials = 0, agree = 0, failures = 0;
  bool same_trials = true;  ///< same number of trials, same exercises in the same order
  Worst movement_s{0.1}, rom_deg{2.0}, endpoint_m{0.01}, aperture_mm{0.5};
};

SeedScore compare(const std::vector<Row>& truth, const std::vector<Row>& tracked, bool verbose) {
  SeedScore s;
  s.same_trials = truth.size() == tracked.size();
  for (std::size_t i = 0; i < std::min(truth.size(), tracked.size()); ++i) {
    const Row& a = truth[i];
    const Row& b = tracked[i];
    if (a.at("exercise") != b.at("exercise") || a.at("level") != b.at("level"))
      s.same_trials = false;
    ++s.trials;
    s.failures += a.at("success") == "0" ? 1 : 0;
    s.agree += a.at("success") == b.at("success") && a.at("outcome") == b.at("outcome") ? 1 : 0;
    s.movement_s.add(num(b, "movement_time_s"), num(a, "movement_time_s"));
    s.rom_deg.add(num(b, "rom_deg"), num(a, "rom_deg"));
    s.endpoint_m.add(num(b, "endpoint_error_m"), num(a, "endpoint_error_m"));
    s.aperture_mm.add(num(b, "aperture_error_mm"), num(a, "aperture_error_mm"));
    if (verbose) {
      std::printf(
          "  %2zu %-16s L%s %-8s/%-8s start %+.3f s  MT %+.3f s  ROM %+.2f°  EP %+.2f cm  "
          "AP %+.3f mm\n",
          i + 1, a.at("exercise").c_str(), a.at("level").c_str(), a.at("outcome").c_str(),
          b.at("outcome").c_str(), num(b, "start_s") - num(a, "start_s"),
          num(b, "movement_time_s") - num(a, "movement_time_s"),
          num(b, "rom_deg") - num(a, "rom_deg"),
          100 * (num(b, "endpoint_error_m") - num(a, "endpoint_error_m")),
          num(b, "aperture_error_mm") - num(a, "aperture_error_mm"));
    }
  }
  return s;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* mark(bool ok) { return ok ? "yes" : "NO"; }

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10;
  std::uint64_t first = 101;
  bool verbose = false;
  bool ideal = false;
  bool table_top = false;
  std::string keep;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--first-seed" && i + 1 < argc) {
      first = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--ideal") {
      ideal = true;
    } else if (a == "--table-top") {
      table_top = true;
    } else if (a == "--verbose") {
      verbose = true;
    } else if (a == "--keep" && i + 1 < argc) {
      keep = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: bench_training [--seeds N] [--first-seed S] [--table-top] [--ideal] "
                   "[--verbose] [--keep DIR]\n");
      return 2;
    }
  }
  std::string tmpl = (fs::temp_directory_path() / "bench-training-XXXXXX").string();
  const fs::path tmp = keep.empty() ? fs::path(::mkdtemp(tmpl.data())) : fs::path(keep);

  const std::string scenario = table_top ? "training-session-table" : "training-session";
  std::printf("%s seeds %llu–%llu: tracked poses (arm tracker on imu.csv) vs true "
              "poses, same engine\n\n",
              scenario.c_str(), static_cast<unsigned long long>(first),
              static_cast<unsigned long long>(first + seeds - 1));
  std::printf("| seed | trials | failures (true) | success agreement | max Δ movement time | "
              "max Δ ROM | max Δ end-point error | max Δ aperture error |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  SeedScore all;
  int all_trials = 0, all_agree = 0, all_failures = 0;
  bool all_same = true;
  for (int k = 0; k < seeds; ++k) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(k);
    simulate::ScenarioRun run;
    run.scenario = scenario;
    run.seed = seed;
    run.errors = !ideal;
    run.output = tmp / ("seed-" + std::to_string(seed));
    simulate::run_scenario(run);
    offline::RescoreRun re;
    re.input = run.output / "imu.csv";
    re.config = run.output / "arm.json";
    re.plan = run.output / "plan.json";
    const offline::RescoreResult r = offline::rescore(re);
    const auto truth = parse_trials_csv(read_file(run.output / "truth_trials.csv"));
    const auto tracked = parse_trials_csv(offline::trials_csv(r.trials));
    if (verbose) std::printf("seed %llu:\n", static_cast<unsigned long long>(seed));
    const SeedScore s = compare(truth, tracked, verbose);
    std::printf("| %llu | %d%s | %d | %d / %d | %.3f s | %.2f° | %.2f cm | %.3f mm |\n",
                static_cast<unsigned long long>(seed), s.trials,
                s.same_trials ? "" : " (trial lists differ)", s.failures, s.agree, s.trials,
                s.movement_s.max, s.rom_deg.max, 100 * s.endpoint_m.max, s.aperture_mm.max);
    std::fflush(stdout);
    all_trials += s.trials;
    all_agree += s.agree;
    all_failures += s.failures;
    all_same = all_same && s.same_trials;
    all.movement_s.merge(s.movement_s);
    all.rom_deg.merge(s.rom_deg);
    all.endpoint_m.merge(s.endpoint_m);
    all.aperture_mm.merge(s.aperture_mm);
  }
  if (keep.empty()) fs::remove_all(tmp);
  const bool ok_success = all_agree == all_trials && all_same;
  std::printf("\n| metric | trials compared | within target | worst | target | met |\n"
              "|---|---|---|---|---|---|\n");
  std::printf("| success/failure agreement | %d (%d failures) | %d | %d / %d agree | 100 %% | %s |\n",
              all_trials, all_failures, all_agree, all_agree, all_trials, mark(ok_success));
  const auto line = [](const char* name, const Worst& w, double scale, const char* unit,
                       const char* target) {
    std::printf("| %s | %d | %d | %.3f%s | %s | %s |\n", name, w.n, w.within, scale * w.max,
                unit, target, mark(w.within == w.n));
  };
  line("movement time", all.movement_s, 1.0, " s", "≤ 0.1 s");
  line("range of motion", all.rom_deg, 1.0, "°", "≤ 2°");
  line("end-point error", all.endpoint_m, 100.0, " cm", "≤ 1 cm");
  line("aperture error", all.aperture_mm, 1.0, " mm", "≤ 0.5 mm");
  return 0;
}
