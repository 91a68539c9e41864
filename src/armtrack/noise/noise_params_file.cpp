#include "armtrack/noise/noise_params_file.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"

namespace armtrack::noise {
namespace {

using nlohmann::json;

Vec3 triad_vector(const json& block, const std::string& key, const std::string& where) {
  if (!block.contains(key)) return Vec3::Zero();
  const json& v = block.at(key);
  if (!v.is_array() || v.size() != 3)
    throw InputError(where + "." + key + ": expected an array of 3 numbers");
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    // params_json writes null for a parameter it could not read off the curve.
    if (v[i].is_null()) {
      out[i] = 0;
      continue;
    }
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()) || v[i].get<double>() < 0)
      throw InputError(where + "." + key + "[" + std::to_string(i) +
                       "]: expected a finite number >= 0");
    out[i] = v[i].get<double>();
  }
  return out;
}

std::optional<TriadNoise> triad(const json& j, const char* name, const std::string& src) {
  if (!j.contains(name)) return std::nullopt;
  const std::string where = src + ": " + name;
  const json& b = j.at(name);
  if (!b.is_object()) throw InputError(where + ": expected an object");
  if (!b.contains("noise_density")) throw InputError(where + ": missing noise_density");
  return TriadNoise{triad_vector(b, "noise_density", where),
                    triad_vector(b, "bias_instability", where),
                    triad_vector(b, "rate_random_walk", where)};
}

}  // namespace

ImuNoiseParams read_noise_params(const std::filesystem::path& path) {
  const std::string src = path.string();
  const std::string text = read_text_file(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(src + ": byte " + std::to_string(e.byte) + ": not valid JSON");
  } catch (const json::out_of_range&) {  // the parser's number overflow (fuzz_config_json)
    throw InputError(src + ": not valid JSON (a number out of range)");
  }
  if (!j.is_object()) throw InputError(src + ": expected a JSON object");
  ImuNoiseParams p{triad(j, "gyro", src), triad(j, "accel", src)};
  if (!p.gyro && !p.accel)
    throw InputError(src +
                     ": no \"gyro\" or \"accel\" block (write it with armtrack allan --imu "
                     "--params)");
  return p;
}

}  // namespace armtrack::noise
