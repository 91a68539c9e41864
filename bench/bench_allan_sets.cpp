// Stable32-style analyses (noise::analyse: σ, noise identification, EDF, bounds) on the full
// octave/decade/all averaging-factor sets, every deviation type, at 10⁴ and 5·10⁵ frequency
// points (white FM + random-walk FM + white PM). Arguments: type (0 adev, 1 oadev, 2 mdev,
// 3 tdev, 4 hdev, 5 ohdev, 6 totdev), set (0 octave, 1 decade, 2 all), N.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "allan_bench_data.hpp"
#include "armtrack/noise/allan.hpp"

namespace {

using namespace armtrack::noise;

constexpr DevType kTypes[] = {DevType::adev, DevType::oadev, DevType::mdev,  DevType::tdev,
                              DevType::hdev, DevType::ohdev, DevType::totdev};
constexpr const char* kSets[] = {"octave", "decade", "all"};

using armtrack::bench::mixed_noise;

void BM_Sets(benchmark::State& state) {
  const DevType dev = kTypes[state.range(0)];
  const auto set = static_cast<std::size_t>(state.range(1));
  const auto n = static_cast<std::size_t>(state.range(2));
  const auto y = mixed_noise(n);
  const std::size_t max_af = max_averaging_factor(dev, n);
  const auto factors = set == 0   ? octave_factors(max_af)
                       : set == 1 ? decade_factors(max_af)
                                  : all_factors(max_af);
  AllanOptions opt;
  opt.dev = dev;
  opt.data = DataType::freq;
  for (auto _ : state) benchmark::DoNotOptimize(analyse(y, opt, factors));
  state.SetLabel(std::string(dev_name(dev)) + " " + kSets[set]);
  state.counters["factors"] = static_cast<double>(factors.size());
  state.counters["threads"] = opt.threads;
}

void Args(benchmark::internal::Benchmark* b) {
  for (long n : {10'000L, 500'000L})
    for (long set : {1L, 2L})
      for (long t = 0; t < 7; ++t) b->Args({t, set, n});
}
BENCHMARK(BM_Sets)->Apply(Args)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
