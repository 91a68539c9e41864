// Cost of noise::analyse (σ + noise identification + EDF + bounds, 2 threads as `armtrack allan`)
// on the sets the peer comparison uses: 2 M frequency points with 252 log-spaced factors to N/3,
// and the octave/decade/all sets at 10⁴, 10⁵, 10⁶ points, for oadev, mdev, ohdev, hdev, tdev,
// totdev. `--write DIR` also writes the data (y_N.txt) and the factor sets (af_N_SET_DEV.txt) for
// bench/allan_peer.py. Results and commands: bench/README.md ("Allan cost model").
//
// Usage: bench_allan_cost [--write DIR] [--only SUBSTRING] [--devs oadev,mdev,...] [--reps R]
// (R runs per case, the least wall and CPU time reported: the machine is shared.)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "allan_bench_data.hpp"
#include "armtrack/noise/allan.hpp"

namespace {

using namespace armtrack::noise;

using armtrack::bench::mixed_noise;

// `count` distinct log-spaced factors 1 … hi (the fewest log_factors points that give that many).
std::vector<std::size_t> distinct_log_factors(std::size_t hi, std::size_t count) {
  for (std::size_t k = count;; ++k) {
    auto f = log_factors(1, hi, k);
    if (f.size() >= count || k > 100 * count) return f;
  }
}

double cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

struct Case {
  std::size_t n;
  std::string set;
};

std::vector<std::size_t> factor_set(const Case& c, DevType dev) {
  if (c.set == "log252") return distinct_log_factors(c.n / 3, 252);
  const std::size_t max_af = max_averaging_factor(dev, c.n);
  if (c.set == "octave") return octave_factors(max_af);
  if (c.set == "decade") return decade_factors(max_af);
  return all_factors(max_af);
}

void write_lines(const std::string& path, const auto& values) {
  std::ofstream f(path);
  f.precision(17);
  for (const auto& v : values) f << v << '\n';
  if (!f) std::fprintf(stderr, "bench_allan_cost: cannot write %s\n", path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, only, devs = "oadev,mdev,ohdev,hdev,tdev,totdev";
  int reps = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--write" && i + 1 < argc) {
      dir = argv[++i];
    } else if (a == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else if (a == "--devs" && i + 1 < argc) {
      devs = argv[++i];
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr,
                   "usage: bench_allan_cost [--write DIR] [--only SUBSTRING] [--devs a,b,...] "
                   "[--reps R]\n"
                   "  times noise::analyse on the peer-comparison sets (bench/README.md)\n");
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  std::vector<DevType> types;
  {
    std::stringstream ss(devs);
    for (std::string d; std::getline(ss, d, ',');)
      if (auto t = parse_dev_type(d)) types.push_back(*t);
  }
  std::vector<Case> cases = {{2'000'000, "log252"}};
  for (std::size_t n : {10'000UL, 100'000UL, 1'000'000UL})
    for (const char* s : {"octave", "decade", "all"}) cases.push_back({n, s});

  std::printf("file set dev factors wall_s cpu_s\n");
  std::size_t data_n = 0;
  std::vector<double> y;
  for (const Case& c : cases) {
    const std::string label = std::to_string(c.n) + "_" + c.set;
    if (!only.empty() && label.find(only) == std::string::npos) continue;
    if (data_n != c.n) {
      y = mixed_noise(c.n);
      data_n = c.n;
      if (!dir.empty()) write_lines(dir + "/y_" + std::to_string(c.n) + ".txt", y);
    }
    for (DevType dev : types) {
      const auto factors = factor_set(c, dev);
      if (!dir.empty()) write_lines(dir + "/af_" + label + "_" + dev_name(dev) + ".txt", factors);
      AllanOptions opt;
      opt.dev = dev;
      opt.data = DataType::freq;
      double wall = 1e300;
      double cpu = 1e300;
      std::size_t points = 0;
      for (int r = 0; r < reps; ++r) {
        const double c0 = cpu_s();
        const auto t0 = std::chrono::steady_clock::now();
        points = analyse(y, opt, factors).size();
        wall = std::min(
            wall, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        cpu = std::min(cpu, cpu_s() - c0);
      }
      std::printf("%zu %s %s %zu %.3f %.3f\n", c.n, c.set.c_str(), dev_name(dev), points, wall, cpu);
      std::fflush(stdout);
    }
  }
  return 0;
}
