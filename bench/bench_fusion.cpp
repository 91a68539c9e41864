// Speed of the online orientation filters (6-D and 9-D updates per second, one core) and of the
// offline smoother. Input: a recorded BROAD trial (fetched, else the one in tests/data).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>

#include "armtrack/fusion/batch.hpp"
#include "armtrack/fusion/orientation_filter.hpp"
#include "armtrack/io/broad_hdf5.hpp"

namespace {

const armtrack::fusion::ImuSeries& data() {
  static const armtrack::fusion::ImuSeries s = [] {
    // The fast-rotation trial when scripts/fetch-data has fetched it, else the repository's
    // slow-rotation trial (tests/data): real data either way.
    std::filesystem::path p = std::filesystem::path(ARMTRACK_DATA_DIR) / "broad" /
                              "07_undisturbed_fast_rotation_B.hdf5";
    if (!std::filesystem::exists(p))
      p = std::filesystem::path(ARMTRACK_TEST_DATA) / "broad" / "02_undisturbed_slow_rotation_B.hdf5";
    std::fprintf(stderr, "bench_fusion: input %s\n", p.c_str());
    const auto t = armtrack::io::read_broad_hdf5(p);
    armtrack::fusion::ImuSeries out;
    out.rate_hz = t.rate_hz;
    out.gyr = t.gyr;
    out.acc = t.acc;
    out.mag = t.mag;
    return out;
  }();
  return s;
}

void run_online(benchmark::State& state, const char* name, bool mag) {
  const auto& s = data();
  auto f = armtrack::fusion::make_filter(name, s.rate_hz);
  std::size_t i = 0;
  for (auto _ : state) {
    f->update(s.gyr[i], s.acc[i], mag ? &s.mag[i] : nullptr);
    benchmark::DoNotOptimize(f->quat());
    if (++i == s.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Armtrack6D(benchmark::State& st) {
  run_online(st, "armtrack", false);
}
void BM_Armtrack9D(benchmark::State& st) {
  run_online(st, "armtrack", true);
}
void BM_Vqf6D(benchmark::State& st) {
  run_online(st, "vqf", false);
}
void BM_Madgwick6D(benchmark::State& st) {
  run_online(st, "madgwick", false);
}
void BM_Mahony6D(benchmark::State& st) {
  run_online(st, "mahony", false);
}
BENCHMARK(BM_Armtrack6D);
BENCHMARK(BM_Armtrack9D);
BENCHMARK(BM_Vqf6D);
BENCHMARK(BM_Madgwick6D);
BENCHMARK(BM_Mahony6D);

void BM_Offline9D(benchmark::State& state) {
  const auto& s = data();
  for (auto _ : state)
    benchmark::DoNotOptimize(armtrack::fusion::estimate("armtrack-offline", s, true));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.size()));
}
BENCHMARK(BM_Offline9D)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
