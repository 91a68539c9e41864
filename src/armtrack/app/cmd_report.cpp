// `armtrack report`: the thesis' chapter-4 figures (temperature drift, compensation, Allan
// deviation) from a stationary recording. See docs/noise-and-calibration.md, '`armtrack report`'.
#include <cstdio>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/progress.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/offline/sensor_report.hpp"

namespace armtrack::app {
namespace {

int run_report(const std::string& input, const std::string& output, double rate) {
  check_outputs({{"--output", output}}, {input});
  ProgressLine progress("report allan");
  offline::write_sensor_report({input, output, rate}, [&progress](std::size_t d, std::size_t t) {
    progress.fraction(d, t);
  });
  std::fprintf(stderr, "wrote %s\n", output.c_str());
  return 0;
}

const Registration reg{
    "report", "HTML report of the chapter-4 sensor figures from a recording", [](CLI::App& sub) {
      auto input = std::make_shared<std::string>();
      auto output = std::make_shared<std::string>();
      auto rate = std::make_shared<double>(0.0);
      sub.add_option("--input", *input, "Stationary IMU CSV (with temp)")->required();
      sub.add_option("--output", *output, "HTML page to write")->required();
      sub.add_option("--rate", *rate, "Sample rate, Hz (default from t)");
      return [=] { return run_report(*input, *output, *rate); };
    }};

}  // namespace
}  // namespace armtrack::app
