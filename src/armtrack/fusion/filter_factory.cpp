#include <memory>

#include "armtrack/core/error.hpp"
#include "armtrack/fusion/armtrack_filter.hpp"
#include "armtrack/fusion/classic_filters.hpp"
#include "armtrack/fusion/orientation_filter.hpp"

namespace armtrack::fusion {

std::vector<std::string> filter_names() {
  return {"armtrack", "vqf", "madgwick", "mahony", "baseline"};
}

std::unique_ptr<OrientationFilter> make_filter(const std::string& name, double rate_hz,
                                               const SensorNoise& noise) {
  if (!(rate_hz > 0))
    throw UsageError("sample rate must be positive, got " + std::to_string(rate_hz));
  if (name == "armtrack")
    return std::make_unique<Vqf>(with_sensor_noise(armtrack_params(), noise, rate_hz), rate_hz);
  if (name == "vqf")
    return std::make_unique<Vqf>(with_sensor_noise(vqf_params(), noise, rate_hz), rate_hz);
  if (name == "madgwick") return std::make_unique<MadgwickFilter>(MadgwickParams{}, rate_hz);
  if (name == "mahony") return std::make_unique<MahonyFilter>(MahonyParams{}, rate_hz);
  if (name == "baseline") return std::make_unique<BaselineFilter>(BaselineParams{}, rate_hz);
  std::string known;
  for (const auto& n : filter_names()) known += (known.empty() ? "" : ", ") + n;
  throw UsageError("unknown filter '" + name + "' (known: " + known + ")");
}

}  // namespace armtrack::fusion
