// `armtrack eval broad DIR`: the orientation estimators' per-trial and mean total / heading /
// inclination RMSE (degrees) on BROAD. See docs/orientation.md, 'Command line'.
#include <cstdio>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/offline/broad_eval.hpp"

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
  hooks.progress = [](std::size_t trial, std::size_t trials, const std::string& name,
                      const std::string& filter, const std::string& m) {
    std::fprintf(stderr, "\r[%zu/%zu] %-40s %-18s %s   ", trial, trials, name.c_str(),
                 filter.c_str(), m.c_str());
  };
  hooks.interrupted = interrupted;
  const offline::BroadEvaluationResult res = offline::evaluate_broad(eval, hooks);
  if (!res.completed) return 1;
  std::fprintf(stderr, "\r%100s\r", "");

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
