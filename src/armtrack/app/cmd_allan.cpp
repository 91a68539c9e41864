// `armtrack allan`: Stable32-style stability analysis of a column of phase or frequency data, or
// (--imu) overlapping ADEV of every axis of an IMU CSV with the IEEE Std 952 noise parameters.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>

#include "armtrack/app/progress.hpp"
#include "armtrack/app/command.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/offline/allan_analysis.hpp"
#include "armtrack/offline/allan_charts.hpp"

namespace armtrack::app {

namespace {

std::vector<std::size_t> parse_factors(const std::string& af, const std::string& taus,
                                       std::size_t max_af) {
  if (!af.empty()) {
    std::vector<std::size_t> out;
    std::stringstream ss(af);
    std::string item;
    while (std::getline(ss, item, ',')) {
      char* end = nullptr;
      const long long m = std::strtoll(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0' || m < 1)
        throw UsageError("--af: '" + item + "' is not a positive integer");
      out.push_back(static_cast<std::size_t>(m));
    }
    return out;
  }
  if (taus == "octave") return noise::octave_factors(max_af);
  if (taus == "decade") return noise::decade_factors(max_af);
  if (taus == "all") return noise::all_factors(max_af);
  if (taus.rfind("log:", 0) == 0) {
    char* end = nullptr;
    const long long n = std::strtoll(taus.c_str() + 4, &end, 10);
    if (*end != '\0' || n < 1) throw UsageError("--taus log:N needs a positive N");
    return noise::log_factors(1, std::max<std::size_t>(max_af, 1), static_cast<std::size_t>(n));
  }
  throw UsageError("--taus must be octave, decade, all or log:N (got '" + taus + "')");
}


struct AllanArgs {
  std::string input, output, plot, params, data = "freq", dev = "oadev", af, taus;
  double rate = 0.0;
  bool imu = false;
};

int run_imu(const AllanArgs& a) {
  offline::ImuAllanRun run;
  run.input = a.input;
  run.output = a.output;
  run.rate_hz = a.rate;
  run.factors = [&a](std::size_t max_af) {
    return parse_factors(a.af, a.taus.empty() ? "log:200" : a.taus, max_af);
  };
  ProgressLine progress("allan", true);
  const auto results = offline::allan_of_imu(
      run, [&progress](std::size_t d, std::size_t t) { progress.fraction(d, t); });
  for (const auto& r : results) std::printf("%s\n", offline::params_note(r).c_str());
  if (!a.params.empty()) offline::write_noise_params(a.params, results, a.input);
  if (!a.plot.empty()) offline::write_imu_allan_plot(a.plot, a.input, results);
  return 0;
}

int run_allan(const AllanArgs& a) {
  if (!(a.rate > 0.0) && !a.imu) throw UsageError("--rate must be a positive sample rate in Hz");
  if (!a.af.empty() && !a.taus.empty()) throw UsageError("give either --af or --taus, not both");
  check_outputs({{"--output", a.output}, {"--plot", a.plot}, {"--params", a.params}}, {a.input});
  if (a.imu) return run_imu(a);
  const auto dev = noise::parse_dev_type(a.dev);
  if (!dev) throw UsageError("--dev must be adev, oadev, mdev, hdev, ohdev, tdev or totdev");
  if (a.data != "freq" && a.data != "phase") throw UsageError("--data must be freq or phase");
  offline::ColumnAllanRun run;
  run.input = a.input;
  run.output = a.output;
  run.options.dev = *dev;
  run.options.data = a.data == "phase" ? noise::DataType::phase : noise::DataType::freq;
  run.options.rate_hz = a.rate;
  run.factors = [&a](std::size_t max_af) {
    return parse_factors(a.af, a.taus.empty() ? "octave" : a.taus, max_af);
  };
  ProgressLine progress("allan", true);
  const auto pts = offline::allan_of_column(
      run, [&progress](std::size_t d, std::size_t t) { progress.fraction(d, t); });
  if (!a.plot.empty()) offline::write_column_allan_plot(a.plot, run, a.dev, pts);
  std::fprintf(stderr, "wrote %zu points to %s\n", pts.size(), a.output.c_str());
  return 0;
}

const Registration reg{
    "allan",
    "Allan-variance family (Stable32 conventions) of a data column, or of every IMU axis (--imu)",
    [](CLI::App& sub) {
      auto a = std::make_shared<AllanArgs>();
      sub.add_option("--input", a->input,
                     "One number a line (# comments), or an IMU CSV with --imu")
          ->required();
      sub.add_option("--output", a->output, "CSV tau,m,n,dev,dev_lo,dev_hi,alpha")->required();
      sub.add_option("--rate", a->rate, "Sample rate, Hz (IMU mode: default from the file's t)");
      sub.add_option("--data", a->data, "freq (default) or phase");
      sub.add_option("--dev", a->dev, "adev, oadev (default), mdev, hdev, ohdev, tdev, totdev");
      sub.add_option("--af", a->af, "Explicit averaging factors m1,m2,…");
      sub.add_option("--taus", a->taus, "octave (default), decade, all or log:N");
      sub.add_flag("--imu", a->imu, "Input is an IMU CSV: every axis, IEEE Std 952 parameters");
      sub.add_option("--params", a->params, "IMU mode: write the noise parameters as JSON");
      sub.add_option("--plot", a->plot, "Also write an interactive HTML plot page");
      return [a] { return run_allan(*a); };
    }};

}  // namespace
}  // namespace armtrack::app
