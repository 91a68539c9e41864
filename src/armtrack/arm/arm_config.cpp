#include "armtrack/arm/arm_config.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "armtrack/core/error.hpp"
#include "armtrack/core/physical_ranges.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/core/units.hpp"

namespace armtrack::arm {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw InputError(source + ": " + what);
}

double number(const json& j, const std::string& source, const std::string& path) {
  if (!j.is_number()) fail(source, path + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(source, path + ": not finite");
  return v;
}

Vec3 vec3(const json& j, const std::string& source, const std::string& path) {
  if (!j.is_array() || j.size() != 3) fail(source, path + ": expected an array of 3 numbers");
  return Vec3(number(j[0], source, path + "[0]"), number(j[1], source, path + "[1]"),
              number(j[2], source, path + "[2]"));
}

Eigen::Matrix3d rotation(const json& j, const std::string& source, const std::string& path) {
  if (!j.is_array() || j.size() != 3) fail(source, path + ": expected 3 rows of 3 numbers");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) m.row(r) = vec3(j[r], source, path + "[" + std::to_string(r) + "]");
  const double orth = (m * m.transpose() - Eigen::Matrix3d::Identity()).norm();
  if (orth > 1e-3 || m.determinant() < 0)
    fail(source, path + ": not a rotation matrix (rows must be orthonormal, determinant +1)");
  // Re-orthonormalise the rounding of a hand-written file.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

/// One segment; `mounting_optional`: a segment without an IMU (the upper arm of a table-top
/// arm.json) may omit its mounting (`*has_mounting` says whether it had one).
SegmentConfig segment(const json& segs, const char* name, const std::string& source,
                      bool mounting_optional = false, bool* has_mounting = nullptr) {
  const std::string path = std::string("segments.") + name;
  if (!segs.contains(name)) fail(source, path + ": missing segment");
  const json& s = segs[name];
  if (!s.is_object()) fail(source, path + ": expected an object");
  SegmentConfig out;
  if (!s.contains("length_m")) fail(source, path + ".length_m: missing");
  out.length_m = number(s["length_m"], source, path + ".length_m");
  if (!(out.length_m > 0.0)) fail(source, path + ".length_m must be > 0");
  if (out.length_m > 1.0) fail(source, path + ".length_m must be at most 1 m");
  if (has_mounting) *has_mounting = s.contains("mounting");
  if (!s.contains("mounting")) {
    if (!mounting_optional) fail(source, path + ".mounting: missing");
  } else {
    out.mounting = rotation(s["mounting"], source, path + ".mounting");
  }
  if (s.contains("sensor_position_m")) {
    out.sensor_position_m = vec3(s["sensor_position_m"], source, path + ".sensor_position_m");
    ranges::check(out.sensor_position_m, ranges::kSensorPositionM, source,
                  path + ".sensor_position_m");
    out.has_sensor_position = true;
  } else {
    out.sensor_position_m = Vec3(0.04, 0.0, -0.5 * out.length_m);
  }
  return out;
}

/// The torso IMU's segment: a mounting (required) and its position relative to the shoulder
/// centre (optional; default 18 cm medial, 10 cm in front, 12 cm below); no length.
SegmentConfig torso_segment(const json& s, const std::string& source) {
  const std::string path = "segments.torso";
  if (!s.is_object()) fail(source, path + ": expected an object");
  SegmentConfig out;
  if (!s.contains("mounting")) fail(source, path + ".mounting: missing");
  out.mounting = rotation(s["mounting"], source, path + ".mounting");
  if (s.contains("sensor_position_m")) {
    out.sensor_position_m = vec3(s["sensor_position_m"], source, path + ".sensor_position_m");
    if (out.sensor_position_m.norm() > 0.6)
      fail(source, path + ".sensor_position_m: must be within 0.6 m of the shoulder centre");
    out.has_sensor_position = true;
  } else {
    out.sensor_position_m = Vec3(-0.18, 0.10, -0.12);
  }
  return out;
}

SensorConfig sensor(const json& sensors, const char* name, const std::string& source,
                    const std::filesystem::path& base_dir) {
  SensorConfig out;
  if (!sensors.is_object() || !sensors.contains(name)) return out;  // no compensation
  const json& s = sensors[name];
  const std::string path = std::string("sensors.") + name;
  if (s.contains("calibration")) {
    if (!s["calibration"].is_string()) fail(source, path + ".calibration: expected a file name");
    out = calib::load(base_dir / s["calibration"].get<std::string>());
  }
  // Inline keys override the file's.
  const auto v = [&](const char* key, Vec3& dst) {
    if (s.contains(key)) dst = vec3(s[key], source, path + "." + key);
  };
  v("gyro_bias", out.gyro_bias);
  v("acc_offset", out.acc_offset);
  v("gyro_temp_coeff", out.gyro_temp_coeff);
  v("acc_temp_coeff", out.acc_temp_coeff);
  if (s.contains("acc_matrix")) {
    const json& m = s["acc_matrix"];
    if (!m.is_array() || m.size() != 3) fail(source, path + ".acc_matrix: expected 3 rows");
    for (std::size_t r = 0; r < 3; ++r)
      out.acc_matrix.row(Eigen::Index(r)) =
          vec3(m[r], source, path + ".acc_matrix[" + std::to_string(r) + "]").transpose();
  }
  if (s.contains("reference_temp_c"))
    out.reference_temp_c = number(s["reference_temp_c"], source, path + ".reference_temp_c");
  calib::check_calibration(out, source + ": " + path);
  return out;
}

}  // namespace

ArmConfig parse_arm_config(const std::string& text, const std::string& source,
                           const std::filesystem::path& base_dir) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    fail(source, "offset " + std::to_string(e.byte) + ": not valid JSON");
  } catch (const json::out_of_range&) {  // the parser's number overflow (fuzz_config_json)
    fail(source, "not valid JSON (a number out of range)");
  }
  if (!j.is_object()) fail(source, "expected a JSON object");
  ArmConfig c;
  if (j.contains("rate_hz")) {
    c.rate_hz = number(j["rate_hz"], source, "rate_hz");
    if (!(c.rate_hz > 0.0)) fail(source, "rate_hz must be > 0");
  }
  if (j.contains("start")) {
    if (!j["start"].is_string()) fail(source, "start: expected a protocol name");
    c.start = j["start"].get<std::string>();
  }
  if (!ArmConfig::known_protocol(c.start))
    fail(source, "start: unknown protocol '" + c.start +
                     "' (known: npose-elbow-shoulder, free-motion, table-top)");
  if (j.contains("elbow")) {
    if (!j["elbow"].is_string()) fail(source, "elbow: expected a joint name");
    c.elbow = j["elbow"].get<std::string>();
    if (c.elbow != "hinge" && c.elbow != "flexion-pronation")
      fail(source, "elbow: unknown joint '" + c.elbow + "' (known: hinge, flexion-pronation)");
  }
  const bool table_top = c.start == "table-top";
  if (j.contains("elbow_pivot_m")) {
    c.elbow_pivot_m = vec3(j["elbow_pivot_m"], source, "elbow_pivot_m");
    const double d = c.elbow_pivot_m->norm();
    if (!(d > 0.05 && d <= 1.0))
      fail(source, "elbow_pivot_m: must be 0.05..1 m from the shoulder centre");
  }
  if (!j.contains("segments") || !j["segments"].is_object()) fail(source, "segments: missing");
  if (table_top && !j["segments"].contains("upper_arm")) {
    // A forearm-only arm.json: the upper arm is only the pivot's distance from the shoulder.
    if (!c.elbow_pivot_m)
      fail(source,
           "segments.upper_arm: missing (a table-top arm.json without it needs elbow_pivot_m)");
    c.upper_arm.length_m = c.elbow_pivot_m->norm();
    c.upper_arm.sensor_position_m = Vec3(0.04, 0.0, -0.5 * c.upper_arm.length_m);
    c.upper_arm_imu = false;
  } else {
    c.upper_arm = segment(j["segments"], "upper_arm", source, table_top, &c.upper_arm_imu);
  }
  c.forearm = segment(j["segments"], "forearm", source);
  if (j["segments"].contains("torso")) {
    c.torso = torso_segment(j["segments"]["torso"], source);
    c.torso_imu = true;
    if (c.start != "npose-elbow-shoulder")
      fail(source, "segments.torso: a torso IMU is used with the 'npose-elbow-shoulder' start "
                   "only (got '" + c.start + "')");
  }
  if (j.contains("sensors")) {
    c.upper_arm_sensor = sensor(j["sensors"], "upper_arm", source, base_dir);
    c.forearm_sensor = sensor(j["sensors"], "forearm", source, base_dir);
    if (c.torso_imu) c.torso_sensor = sensor(j["sensors"], "torso", source, base_dir);
  }
  if (j.contains("hook")) {
    if (!j["hook"].is_object()) fail(source, "hook: expected an object");
    if (j["hook"].contains("hook_per_cable")) {
      c.hook_per_cable = number(j["hook"]["hook_per_cable"], source, "hook.hook_per_cable");
      if (!(c.hook_per_cable > 0.0)) fail(source, "hook.hook_per_cable must be > 0");
      ranges::check(c.hook_per_cable, ranges::kHookPerCable, source, "hook.hook_per_cable");
    }
  }
  return c;
}

Vec3 ArmConfig::default_elbow_pivot(double upper_arm_m) {
  const double a = units::deg_to_rad(20.0);
  return upper_arm_m * Vec3(0.0, std::sin(a), -std::cos(a));
}

ArmConfig read_arm_config(const std::filesystem::path& path) {
  return parse_arm_config(read_text_file(path), path.string(), path.parent_path());
}

std::string arm_config_json(const ArmConfig& c) {
  const auto arr = [](const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); };
  const auto seg = [&](const SegmentConfig& s, bool imu) {
    json o = {{"length_m", s.length_m}};
    if (!imu) return o;
    json rows = json::array();
    for (int r = 0; r < 3; ++r) rows.push_back(arr(s.mounting.row(r).transpose()));
    o["mounting"] = rows;
    if (s.has_sensor_position) o["sensor_position_m"] = arr(s.sensor_position_m);
    return o;
  };
  const auto sen = [&](const SensorConfig& s) {
    json o = {{"gyro_temp_coeff", arr(s.gyro_temp_coeff)},
              {"acc_temp_coeff", arr(s.acc_temp_coeff)},
              {"reference_temp_c", s.reference_temp_c}};
    if (!s.gyro_bias.isZero()) o["gyro_bias"] = arr(s.gyro_bias);
    if (!s.acc_offset.isZero()) o["acc_offset"] = arr(s.acc_offset);
    if (!s.acc_matrix.isIdentity()) {
      json rows = json::array();
      for (int r = 0; r < 3; ++r) rows.push_back(arr(s.acc_matrix.row(r).transpose()));
      o["acc_matrix"] = rows;
    }
    return o;
  };
  json j;
  j["rate_hz"] = c.rate_hz;
  j["segments"] = {{"upper_arm", seg(c.upper_arm, c.upper_arm_imu)},
                   {"forearm", seg(c.forearm, true)}};
  j["sensors"] = {{"forearm", sen(c.forearm_sensor)}};
  if (c.upper_arm_imu) j["sensors"]["upper_arm"] = sen(c.upper_arm_sensor);
  if (c.torso_imu) {
    json t = seg(c.torso, true);
    t.erase("length_m");
    j["segments"]["torso"] = t;
    j["sensors"]["torso"] = sen(c.torso_sensor);
  }
  j["hook"] = {{"hook_per_cable", c.hook_per_cable}};
  j["start"] = c.start;
  if (c.start == "free-motion") j["elbow"] = c.elbow;
  if (c.elbow_pivot_m) j["elbow_pivot_m"] = arr(*c.elbow_pivot_m);
  return j.dump(2) + "\n";
}

}  // namespace armtrack::arm
