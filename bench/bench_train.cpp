// Cost of the exercise engine per pose (issue 12 target: ≤ 5 µs per sample): the default plan
// played by the scripted patient of the engine's tests (minimum-jerk reaches, opening profiles,
// blocks, joint sweeps; 100 Hz), recorded once and replayed through a fresh TrainingEngine.
//
//   bench_train                      (Google Benchmark: mean time per sample, both modes)
//   bench_train --worst              (per-sample distribution: p50, p99, max, and the samples that
//                                     end a trial, which compute SPARC)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

#include "../tests/train/patient.hpp"  // the tests' scripted patient: one definition of it
#include "armtrack/train/training_engine.hpp"

namespace {

using namespace armtrack;
using namespace armtrack::train;

Workspace workspace(bool table_top) {
  return table_top ? Workspace::table_top(0.30, 0.33) : Workspace::free_space(0.30, 0.33);
}

const std::vector<arm::ArmPose>& stream(bool table_top) {
  static std::vector<arm::ArmPose> poses[2];
  auto& p = poses[table_top ? 1 : 0];
  if (p.empty()) {
    TrainingEngine engine(default_plan(), workspace(table_top), 1);
    testing::Patient patient(engine, workspace(table_top).home());
    patient.record_to(&p);
    while (!engine.done() && patient.t() < 900.0) testing::perform_next(engine, patient);
  }
  return p;
}

void BM_EngineUpdate(benchmark::State& state) {
  const bool table_top = state.range(0) != 0;
  const auto& poses = stream(table_top);
  std::size_t events = 0;
  for (auto _ : state) {
    TrainingEngine engine(default_plan(), workspace(table_top), 1);
    for (const auto& p : poses) events += engine.update(p).size();
    benchmark::DoNotOptimize(events);
  }
  const auto samples = static_cast<double>(state.iterations() * poses.size());
  // Seconds per sample (printed with an SI prefix: "150n" = 150 ns).
  state.counters["per_sample"] =
      benchmark::Counter(samples, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["samples"] = static_cast<double>(poses.size());
  state.SetLabel(table_top ? "table-top" : "free-space");
}
BENCHMARK(BM_EngineUpdate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// Times each update alone, over `repeats` replays; prints the distribution.
void worst_case(bool table_top, int repeats) {
  using clock = std::chrono::steady_clock;
  const auto& poses = stream(table_top);
  std::vector<double> all;
  std::vector<double> trial_ends;
  double worst_end[kExerciseKindCount] = {};
  for (int r = 0; r < repeats; ++r) {
    TrainingEngine engine(default_plan(), workspace(table_top), 1);
    for (const auto& p : poses) {
      const auto t0 = clock::now();
      const auto& ev = engine.update(p);
      const double ns = std::chrono::duration<double, std::nano>(clock::now() - t0).count();
      all.push_back(ns);
      for (const TrialEvent& e : ev) {
        if (e.type != EventType::kTrialEnd) continue;
        trial_ends.push_back(ns);
        double& w = worst_end[static_cast<int>(e.exercise)];
        w = std::max(w, ns);
      }
    }
  }
  auto pct = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  double mean = 0.0;
  for (double x : all) mean += x / static_cast<double>(all.size());
  std::printf(
      "%-10s samples %zu x %d: mean %.0f ns, p50 %.0f ns, p99 %.0f ns, max %.0f ns; "
      "trial-end samples: %zu, p50 %.0f ns, max %.0f ns\n",
      table_top ? "table-top" : "free-space", poses.size(), repeats, mean, pct(all, 0.5),
      pct(all, 0.99), pct(all, 1.0), trial_ends.size(), pct(trial_ends, 0.5), pct(trial_ends, 1.0));
  std::printf("           slowest trial end per exercise:");
  for (int k = 0; k < kExerciseKindCount; ++k)
    std::printf(" %s %.0f ns", exercise_name(static_cast<ExerciseKind>(k)).data(), worst_end[k]);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--worst") == 0) {
      worst_case(false, 20);
      worst_case(true, 20);
      return 0;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
