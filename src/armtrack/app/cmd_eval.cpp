// `armtrack eval broad DIR`: the orientation estimators' per-trial and mean total / heading /
// inclination RMSE (degrees) on BROAD (docs/orientation.md, 'Command line'). `armtrack eval ring
// DIR`: joint-rotation errors of the arm tracker and of independent filters on the RING dataset's
// real recordings (docs/arm.md, 'Real recordings').
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "armtrack/app/progress.hpp"
#include "armtrack/app/command.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/offline/broad_eval.hpp"
#include "armtrack/offline/ring_eval.hpp"

namespace armtrack::app {
namespace {

int run_eval_broad(const std::string& dir, const std::vector<std::string>& filters,
                   const std::string& mode, const std::string& output, unsigned decimate) {
  check_outputs({{"--output", output}}, {dir});
  offline::BroadEvaluation eval;
  eval.dir = dir;
  eval.filters = filters;
  eval.six_d = mode == "6d" || mode == "both";
  eval.nine_d = mode == "9d" || mode == "both";
  eval.decimate = decimate;
  offline::BroadEvaluationHooks hooks;
  ProgressLine progress("");
  hooks.progress = [&progress](std::size_t trial, std::size_t trials, const std::string& name,
                               const std::string& filter, const std::string& m) {
    char line[160];
    std::snprintf(line, sizeof line, "[%zu/%zu] %-40s %-18s %s", trial, trials, name.c_str(),
                  filter.c_str(), m.c_str());
    progress.status(line);
  };
  hooks.interrupted = interrupted;
  const offline::BroadEvaluationResult res = offline::evaluate_broad(eval, hooks);
  if (!res.completed) return 1;
  progress.clear();

  auto deg = [](double r) { return units::rad_to_deg(r); };
  std::printf(
      "BROAD orientation error, RMSE over movement phases, degrees (6D: no magnetometer, constant "
      "heading offset removed)%s\n",
      decimate > 1 ? (", decimated by " + std::to_string(decimate)).c_str() : "");
  std::printf("%-38s %-18s %-4s %7s %7s %7s\n", "trial", "filter", "mode", "total", "heading",
              "incl");
  for (const auto& r : res.scores) {
    std::printf("%-38s %-18s %-4s %7.3f %7.3f %7.3f\n", r.trial.c_str(), r.filter.c_str(),
                r.mode.c_str(), deg(r.err.total), deg(r.err.heading), deg(r.err.inclination));
  }
  std::printf("\nMean over %zu trials\n%-18s %-4s %7s %7s %7s\n", res.trials.size(), "filter",
              "mode", "total", "heading", "incl");
  for (const auto& f : res.filters) {
    for (const auto& m : res.modes) {
      const fusion::ErrorRmse mean = offline::mean_score(res, f, m);
      std::printf("%-18s %-4s %7.3f %7.3f %7.3f\n", f.c_str(), m.c_str(), deg(mean.total),
                  deg(mean.heading), deg(mean.inclination));
    }
  }
  if (!output.empty()) offline::write_broad_scores_csv(output, res);
  return 0;
}

/// `--time-offset`: "auto" (NaN: measured) or seconds within ±1 s.
double parse_time_offset(const std::string& text) {
  if (text == "auto") return kNaN;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(std::abs(v) <= 1.0))
    throw UsageError("--time-offset: expected 'auto' or seconds within +-1, got '" + text + "'");
  return v;
}

int run_eval_ring(const std::string& dir, const std::string& start, double warmup, double skip,
                  const std::string& convert, double time_offset) {
  offline::RingEvaluation eval;
  eval.skip_s = skip;
  eval.time_offset_s = time_offset;
  eval.dir = dir;
  eval.start = start;
  eval.warmup_s = warmup;
  eval.convert_dir = convert;
  offline::RingEvaluationHooks hooks;
  ProgressLine progress("");
  hooks.progress = [&progress](const std::string& what) { progress.status(what); };
  hooks.interrupted = interrupted;
  const offline::RingEvaluationResult res = offline::evaluate_ring(eval, hooks);
  if (!res.completed) return 1;
  progress.clear();
  auto deg = [](double r) { return units::rad_to_deg(r); };
  std::printf(
      "RING joint-rotation error, degrees: RMS over t >= t0 of |angle of the forearm's rotation "
      "relative to the upper arm since t0| tracked vs optical; hinge = joint-angle change error, "
      "constant offset removed; t0 = %.0f s warm-up (or the tracker's calibration, if later); "
      "dt = optical clock - IMU clock, ms\n",
      warmup);
  std::printf("%-10s %-10s %-9s %-13s %8s %8s %6s %5s %8s %6s\n", "trial", "pair", "attach",
              "method", "joint", "hinge", "t0", "dt", "t_calib", "conf");
  for (const auto& s : res.scores) {
    if (!s.calibrated) {
      std::printf("%-10s %-10s %-9s %-13s %s\n", s.trial.c_str(), s.pair.c_str(),
                  s.attachment.c_str(), s.method.c_str(), "not calibrated");
      continue;
    }
    if (s.method == "tracker")
      std::printf("%-10s %-10s %-9s %-13s %8.2f %8.2f %6.1f %5.0f %8.1f %6.2f\n", s.trial.c_str(),
                  s.pair.c_str(), s.attachment.c_str(), s.method.c_str(), deg(s.joint_rotation_rms),
                  deg(s.hinge_rms), s.t0, 1e3 * s.time_offset, s.calibrated_t, s.confidence);
    else
      std::printf("%-10s %-10s %-9s %-13s %8.2f %8.2f %6.1f %5.0f\n", s.trial.c_str(),
                  s.pair.c_str(), s.attachment.c_str(), s.method.c_str(), deg(s.joint_rotation_rms),
                  deg(s.hinge_rms), s.t0, 1e3 * s.time_offset);
  }
  std::vector<std::string> methods;
  for (const auto& s : res.scores)
    if (std::find(methods.begin(), methods.end(), s.method) == methods.end())
      methods.push_back(s.method);
  std::printf("\nMean over %zu trials x 3 pairs x 2 attachments\n%-13s %8s %8s %8s %s\n",
              res.trials.size(), "method", "joint", "hinge", "t_calib", "calibrated");
  for (const auto& m : methods) {
    double j = 0, h = 0, tc = 0;
    int n = 0, total = 0;
    for (const auto& s : res.scores) {
      if (s.method != m) continue;
      ++total;
      if (!s.calibrated) continue;
      j += s.joint_rotation_rms;
      h += s.hinge_rms;
      tc += s.method == "tracker" ? s.calibrated_t : 0.0;
      ++n;
    }
    if (n == 0) {
      std::printf("%-13s %8s %8s %8s %d/%d\n", m.c_str(), "-", "-", "-", n, total);
      continue;
    }
    std::printf("%-13s %8.2f %8.2f %8s %d/%d\n", m.c_str(), deg(j / n), deg(h / n),
                m == "tracker" ? std::to_string(tc / n).substr(0, 5).c_str() : "-", n, total);
  }
  return 0;
}

const Registration reg{
    "eval", "Evaluate on a benchmark: orientation filters (BROAD), the arm tracker (RING)",
    [](CLI::App& sub) {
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
      auto* ring = sub.add_subcommand(
          "ring",
          "RING dataset trials in DIR (real recordings, optical truth): the arm tracker vs "
          "independent per-segment filters, joint-rotation error per pair and attachment");
      auto ring_dir = std::make_shared<std::string>();
      auto start = std::make_shared<std::string>("free-motion");
      auto warmup = std::make_shared<double>(10.0);
      auto convert = std::make_shared<std::string>();
      ring->add_option("dir", *ring_dir, "Folder holding the trial folders (or one trial folder)")
          ->required();
      ring->add_option("--start", *start, "The tracker's start path (arm.json 'start')");
      ring->add_option("--warmup", *warmup, "Seconds before scoring starts")
          ->check(CLI::Range(0.0, 600.0));
      auto skip = std::make_shared<double>(0.0);
      ring->add_option("--skip", *skip,
                       "Start each recording this many seconds into the trial (the calibration "
                       "then sees another stretch of motion; warm-up and t_calib count from there)")
          ->check(CLI::Range(0.0, 600.0));
      ring->add_option(
          "--convert", *convert,
          "Also write each pair's imu.csv, arm.json and optical.csv under this folder");
      auto time_offset = std::make_shared<std::string>("auto");
      ring->add_option("--time-offset", *time_offset,
                       "Optical clock minus IMU clock, s, or 'auto' (default): measured per "
                       "stream from the segments' rate magnitudes, the same for every method");
      sub.require_subcommand(1);
      return [=]() -> int {
        if (ring->parsed())
          return run_eval_ring(*ring_dir, *start, *warmup, *skip, *convert,
                               parse_time_offset(*time_offset));
        return run_eval_broad(*dir, *filters, *mode, *output, *decimate);
      };
    }};

}  // namespace
}  // namespace armtrack::app
