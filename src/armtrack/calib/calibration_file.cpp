#include "armtrack/calib/calibration_file.hpp"

#include <cmath>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/core/physical_ranges.hpp"
#include "armtrack/core/text_file.hpp"

namespace armtrack::calib {

void apply(const Calibration& c, ImuSample& s) {
  Eigen::Vector3d gyr = s.gyr - c.gyro_bias;
  Eigen::Vector3d acc = s.acc;
  if (std::isfinite(s.temp_c)) {
    const double dt = s.temp_c - c.reference_temp_c;
    gyr -= c.gyro_temp_coeff * dt;
    acc -= c.acc_temp_coeff * dt;
  }
  s.gyr = gyr;
  s.acc = c.acc_matrix * (acc - c.acc_offset);
}

namespace {
using nlohmann::json;
json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d get_vec(const json& j, const char* key, const std::string& src) {
  if (!j.contains(key)) return Eigen::Vector3d::Zero();
  const json& a = j.at(key);
  if (!a.is_array() || a.size() != 3)
    throw InputError(src + ": key '" + key + "' must be an array of three numbers");
  return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
}
}  // namespace

void check_calibration(const Calibration& c, const std::string& where) {
  ranges::check(c.gyro_bias, ranges::kGyroBiasRadS, where, "gyro_bias");
  ranges::check(c.acc_offset, ranges::kAccOffsetMS2, where, "acc_offset");
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      ranges::check(c.acc_matrix(r, k),
                    r == k ? ranges::kAccMatrixDiagonal : ranges::kAccMatrixOffDiagonal, where,
                    "acc_matrix[" + std::to_string(r) + "][" + std::to_string(k) + "]");
  ranges::check(c.gyro_temp_coeff, ranges::kGyroTempCoeff, where, "gyro_temp_coeff");
  ranges::check(c.acc_temp_coeff, ranges::kAccTempCoeff, where, "acc_temp_coeff");
  ranges::check(c.reference_temp_c, ranges::kTemperatureC, where, "reference_temp_c");
  ranges::check(std::abs(c.cable_lsb_per_mm), ranges::kCableLsbPerMm, where,
                "|cable.lsb_per_mm|");
  ranges::check(c.cable_zero_lsb, ranges::kCableZeroLsb, where, "cable.zero_lsb");
  ranges::check(c.hook_per_cable, ranges::kHookPerCable, where, "hook.hook_per_cable");
}

std::string to_json(const Calibration& c) {
  json m = json::array();
  for (int r = 0; r < 3; ++r)
    m.push_back({c.acc_matrix(r, 0), c.acc_matrix(r, 1), c.acc_matrix(r, 2)});
  json j = {{"device_id", c.device_id},
            {"date", c.date},
            {"sources", c.sources},
            {"gyro_bias", vec(c.gyro_bias)},
            {"acc_offset", vec(c.acc_offset)},
            {"acc_matrix", m},
            {"gyro_temp_coeff", vec(c.gyro_temp_coeff)},
            {"acc_temp_coeff", vec(c.acc_temp_coeff)},
            {"reference_temp_c", c.reference_temp_c},
            {"cable", {{"lsb_per_mm", c.cable_lsb_per_mm}, {"zero_lsb", c.cable_zero_lsb}}},
            {"hook", {{"hook_per_cable", c.hook_per_cable}}}};
  return j.dump(2) + "\n";
}

Calibration from_json(const std::string& text, const std::string& src) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(src + ": byte " + std::to_string(e.byte) + ": not valid JSON");
  } catch (const json::out_of_range&) {  // the parser's number overflow (fuzz_config_json)
    throw InputError(src + ": not valid JSON (a number out of range)");
  }
  Calibration c;
  try {
    c.device_id = j.value("device_id", "");
    c.date = j.value("date", "");
    c.sources = j.value("sources", std::vector<std::string>{});
    c.gyro_bias = get_vec(j, "gyro_bias", src);
    c.acc_offset = get_vec(j, "acc_offset", src);
    c.gyro_temp_coeff = get_vec(j, "gyro_temp_coeff", src);
    c.acc_temp_coeff = get_vec(j, "acc_temp_coeff", src);
    c.reference_temp_c = j.value("reference_temp_c", 25.0);
    if (j.contains("acc_matrix"))
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
          c.acc_matrix(r, k) = j.at("acc_matrix").at(r).at(k).get<double>();
    if (j.contains("cable")) {
      c.cable_lsb_per_mm = j["cable"].value("lsb_per_mm", 35.5);
      c.cable_zero_lsb = j["cable"].value("zero_lsb", 0.0);
    }
    if (j.contains("hook")) c.hook_per_cable = j["hook"].value("hook_per_cable", 2.22);
  } catch (const json::exception& e) {
    throw InputError(src + ": " + e.what());
  }
  check_calibration(c, src);
  return c;
}

void save(const std::filesystem::path& path, const Calibration& cal) {
  try {
    check_calibration(cal, "estimate");
  } catch (const InputError& e) {
    throw InputError(path.string() + ": not written: " + e.what() +
                     " (degenerate input?)");
  }
  check_output_writable(path);
  const auto tmp = path.string() + ".partial";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path.string() + ": cannot write");
    out << to_json(cal);
    if (!out.flush()) throw InputError(path.string() + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

Calibration load(const std::filesystem::path& path) {
  return from_json(read_text_file(path), path.string());
}

std::string today() {
  return utc_now("%Y-%m-%d");
}

}  // namespace armtrack::calib
