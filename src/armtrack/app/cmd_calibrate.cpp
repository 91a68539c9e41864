// `armtrack calibrate gyro-bias|temperature|flip|six-position|cable …`: the calibration procedures
// of thesis chapter 4, each writing (or updating) a calibration JSON the pipeline applies.
#include <cstdio>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/calib/calibration_file.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/offline/calibration_procedures.hpp"

namespace armtrack::app {
namespace {

struct CalArgs {
  std::vector<std::string> inputs;
  std::string output, update, device = "unknown";
  std::size_t power_up = 0;
  double scale = 0.0, r_hook = 10.0, r_cable = 4.5;
};

offline::CalibrationStart start(const CalArgs& a) {
  std::vector<std::filesystem::path> inputs(a.inputs.begin(), a.inputs.end());
  inputs.emplace_back(a.update);
  check_outputs({{"--output", a.output}}, inputs);
  return {a.inputs, a.update, a.device};
}

void print_line(const std::string& line) { std::printf("%s\n", line.c_str()); }

int finish(const CalArgs& a, const calib::Calibration& c) {
  calib::save(a.output, c);
  std::fprintf(stderr, "wrote %s\n", a.output.c_str());
  return 0;
}

int gyro_bias(const CalArgs& a) {
  return finish(a, offline::gyro_bias_calibration(start(a), a.power_up, print_line));
}

int temperature(const CalArgs& a) {
  return finish(a, offline::temperature_calibration(start(a), print_line));
}

int flip(const CalArgs& a) {
  if (a.inputs.size() != 2) throw UsageError("flip needs --input BEFORE.csv --input AFTER.csv");
  return finish(a, offline::flip_calibration(start(a), print_line));
}

int six_position(const CalArgs& a) {
  if (a.inputs.size() != 6)
    throw UsageError(
        "six-position needs six --input files: +x up, −x up, +y up, −y up, +z up, −z up");
  return finish(a, offline::six_position_calibration(start(a), print_line));
}

int cable(const CalArgs& a) {
  if (a.inputs.empty()) throw UsageError("cable needs --input READINGS.csv");
  if (!(a.r_hook > 0.0 && a.r_hook <= 100.0) || !(a.r_cable > 0.0 && a.r_cable <= 100.0))
    throw UsageError("cable: --r-hook and --r-cable must be in (0, 100] cm");
  if (!(a.scale >= 0.0 && a.scale <= 1e6))
    throw UsageError("cable: --scale must be in [0, 1e6] LSB/mm (0: from step_lsb)");
  return finish(a, offline::cable_calibration(start(a), {a.scale, a.r_hook, a.r_cable}, print_line));
}

const Registration reg{
    "calibrate",
    "Sensor calibration procedures (gyro-bias, temperature, flip, six-position, cable)",
    [](CLI::App& sub) {
      sub.require_subcommand(1);
      auto a = std::make_shared<CalArgs>();
      auto which = std::make_shared<std::string>();
      auto add = [&](const char* name, const char* help, const char* input_help) {
        CLI::App* s = sub.add_subcommand(name, help);
        s->add_option("--input", a->inputs, input_help)->required();
        s->add_option("--output", a->output, "Calibration JSON to write")->required();
        s->add_option("--update", a->update, "Start from this calibration JSON");
        s->add_option("--device", a->device, "Device id stored in the file");
        s->callback([which, name] { *which = name; });
        return s;
      };
      add("gyro-bias", "Gyro bias from still periods (automatic rest detection)", "IMU CSV")
          ->add_option("--power-up", a->power_up,
                       "Use the first N samples (the still time after power-up, thesis: 1000)");
      add("temperature", "Temperature coefficients by least squares per axis", "IMU CSV with temp");
      add("flip", "Accelerometer offset by the flip test", "IMU CSV before, then after the flip");
      add("six-position", "Accelerometer offset, scale and misalignment",
          "Six IMU CSVs: +x, -x, +y, -y, +z, -z up");
      CLI::App* cab =
          add("cable", "Cable-sensor scale, zero point and hook transfer",
              "CSV with step_lsb and/or zero_lsb,open_lsb,measured_mm[,hook_measured_mm]");
      cab->add_option("--scale", a->scale, "Scale, LSB/mm (thesis 35.5), unless step_lsb given");
      cab->add_option("--r-hook", a->r_hook, "Hook tip to pivot, cm (10)");
      cab->add_option("--r-cable", a->r_cable, "Cable attachment to pivot, cm (4.5)");
      return [a, which] {
        if (*which == "gyro-bias") return gyro_bias(*a);
        if (*which == "temperature") return temperature(*a);
        if (*which == "flip") return flip(*a);
        if (*which == "six-position") return six_position(*a);
        return cable(*a);
      };
    }};

}  // namespace
}  // namespace armtrack::app
