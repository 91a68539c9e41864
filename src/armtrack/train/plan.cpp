#include "armtrack/train/plan.hpp"

#include <array>
#include <cmath>
#include <cstdio>

#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"

namespace armtrack::train {
namespace {

using nlohmann::json;

constexpr unsigned bit(ExerciseKind k) {
  return 1U << static_cast<unsigned>(k);
}
constexpr unsigned kReachBit = bit(ExerciseKind::kReach);
constexpr unsigned kOpenBit = bit(ExerciseKind::kOpenToWidth);
constexpr unsigned kGraspBit = bit(ExerciseKind::kGraspAndPlace);
constexpr unsigned kBlocksBit = bit(ExerciseKind::kBlocks);
constexpr unsigned kRomBit = bit(ExerciseKind::kRangeOfMotion);
constexpr unsigned kAllBits = kReachBit | kOpenBit | kGraspBit | kBlocksBit | kRomBit;

/// One optional numeric setting of a plan entry: JSON key, member, the exercises it applies to
/// and its valid range (low exclusive, high inclusive).
struct DoubleSetting {
  const char* key;
  std::optional<double> LevelOverrides::*member;
  unsigned exercises;
  double low;
  double high;
};

constexpr std::array<DoubleSetting, 10> kDoubleSettings = {{
    {"time_limit_s", &LevelOverrides::time_limit_s, kAllBits, 0.0, 3600.0},
    {"hold_s", &LevelOverrides::hold_s, kReachBit | kOpenBit, 0.0, 60.0},
    {"target_radius_m", &LevelOverrides::target_radius_m, kReachBit | kGraspBit, 0.0, 0.5},
    {"distance_fraction", &LevelOverrides::distance_fraction, kReachBit | kGraspBit, 0.0, 0.95},
    {"aperture_mm", &LevelOverrides::aperture_mm, kOpenBit, 0.0, 150.0},
    {"tolerance_mm", &LevelOverrides::tolerance_mm, kOpenBit | kGraspBit | kBlocksBit, 0.0, 50.0},
    {"width_mm", &LevelOverrides::width_mm, kGraspBit | kBlocksBit, 0.0, 150.0},
    {"grasp_radius_m", &LevelOverrides::grasp_radius_m, kGraspBit | kBlocksBit, 0.0, 0.2},
    {"partition_height_m", &LevelOverrides::partition_height_m, kBlocksBit, 0.0, 0.4},
    {"target_deg", &LevelOverrides::target_deg, kRomBit, 0.0, 180.0},
}};

[[noreturn]] void fail(const std::string& source, const std::string& field,
                       const std::string& what) {
  throw InputError(source + ": " + field + (field.empty() ? "" : ": ") + what);
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

double number(const json& v, const std::string& source, const std::string& field) {
  if (!v.is_number()) fail(source, field, "must be a number");
  return v.get<double>();
}

int integer(const json& v, const std::string& source, const std::string& field, int low, int high) {
  if (!v.is_number_integer()) fail(source, field, "must be an integer");
  const auto x = v.get<long long>();
  if (x < low || x > high)
    fail(source, field,
         "must be in " + std::to_string(low) + ".." + std::to_string(high) + " (got " +
             std::to_string(x) + ")");
  return static_cast<int>(x);
}

void check_range(double x, double low, double high, const std::string& source,
                 const std::string& field) {
  if (!std::isfinite(x) || x <= low || x > high) {
    const std::string range = low == 0.0 ? "must be > 0" : "must be > " + number_text(low);
    fail(source, field, range + " and <= " + number_text(high) + " (got " + number_text(x) + ")");
  }
}

PlanItem parse_item(const json& j, const std::string& source, const std::string& at) {
  if (!j.is_object()) fail(source, at, "must be an object");
  PlanItem item;
  if (!j.contains("exercise")) fail(source, at + ".exercise", "missing");
  if (!j["exercise"].is_string()) fail(source, at + ".exercise", "must be a string");
  const auto name = j["exercise"].get<std::string>();
  const auto kind = exercise_from_name(name);
  if (!kind)
    fail(source, at + ".exercise",
         "unknown exercise \"" + name +
             "\" (known: reach, open_to_width, grasp_and_place, blocks, range_of_motion)");
  item.exercise = *kind;
  const unsigned kbit = bit(*kind);
  for (const auto& [key, value] : j.items()) {
    const std::string field = at + "." + key;
    if (key == "exercise") continue;
    if (key == "level") {
      item.level = integer(value, source, field, kMinLevel, kMaxLevel);
      continue;
    }
    if (key == "repetitions") {
      item.repetitions = integer(value, source, field, 1, 1000);
      continue;
    }
    if (key == "movement") {
      if (*kind != ExerciseKind::kRangeOfMotion)
        fail(source, field, "only range_of_motion has a movement");
      if (!value.is_string()) fail(source, field, "must be a string");
      const auto m = movement_from_name(value.get<std::string>());
      if (!m)
        fail(source, field,
             "unknown movement \"" + value.get<std::string>() +
                 "\" (known: shoulder_flexion, shoulder_abduction, elbow_flexion)");
      item.movement = *m;
      continue;
    }
    if (key == "goal_blocks") {
      if (*kind != ExerciseKind::kBlocks) fail(source, field, "not a setting of " + name);
      item.overrides.goal_blocks = integer(value, source, field, 1, 1000);
      continue;
    }
    const DoubleSetting* setting = nullptr;
    for (const auto& s : kDoubleSettings)
      if (key == s.key) setting = &s;
    if (!setting) fail(source, field, "unknown key");
    if (!(setting->exercises & kbit)) fail(source, field, "not a setting of " + name);
    const double x = number(value, source, field);
    check_range(x, setting->low, setting->high, source, field);
    item.overrides.*(setting->member) = x;
  }
  if (!j.contains("level")) fail(source, at + ".level", "missing");
  if (!j.contains("repetitions")) fail(source, at + ".repetitions", "missing");
  // Consistency at every level the adaptive rule may reach.
  for (int level = kMinLevel; level <= kMaxLevel; ++level) {
    const LevelParams p = item.params(level);
    if (p.hold_s >= p.time_limit_s)
      fail(source, at + ".hold_s",
           "must be shorter than time_limit_s (" + number_text(p.hold_s) +
               " >= " + number_text(p.time_limit_s) + " at level " + std::to_string(level) + ")");
    if ((kbit & (kGraspBit | kBlocksBit)) && p.tolerance_mm >= p.width_mm)
      fail(source, at + ".tolerance_mm",
           "must be smaller than width_mm (" + number_text(p.tolerance_mm) +
               " >= " + number_text(p.width_mm) + " at level " + std::to_string(level) + ")");
  }
  return item;
}

}  // namespace

LevelParams PlanItem::params(int at_level) const {
  LevelParams p = level_params(exercise, at_level);
  const LevelOverrides& o = overrides;
  if (o.time_limit_s) p.time_limit_s = *o.time_limit_s;
  if (o.hold_s) p.hold_s = *o.hold_s;
  if (o.target_radius_m) p.target_radius_m = *o.target_radius_m;
  if (o.distance_fraction) p.distance_fraction = *o.distance_fraction;
  if (o.aperture_mm) p.apertures_mm = {*o.aperture_mm};
  if (o.tolerance_mm) p.tolerance_mm = *o.tolerance_mm;
  if (o.width_mm) p.width_mm = *o.width_mm;
  if (o.grasp_radius_m) p.grasp_radius_m = *o.grasp_radius_m;
  if (o.partition_height_m) p.partition_height_m = *o.partition_height_m;
  if (o.goal_blocks) p.goal_blocks = *o.goal_blocks;
  if (o.target_deg) p.target_deg = *o.target_deg;
  return p;
}

TrainingPlan parse_plan(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    fail(source, "", "offset " + std::to_string(e.byte) + ": not valid JSON");
  } catch (const json::out_of_range&) {  // the parser's number overflow (fuzz_config_json)
    fail(source, "", "not valid JSON (a number out of range)");
  }
  if (!j.is_object()) fail(source, "", "expected a JSON object");
  TrainingPlan plan;
  for (const auto& [key, value] : j.items()) {
    if (key == "rest_s") {
      plan.rest_s = number(value, source, key);
      if (!std::isfinite(plan.rest_s) || plan.rest_s < 0.0 || plan.rest_s > 600.0)
        fail(source, key, "must be in 0..600 (got " + number_text(plan.rest_s) + ")");
    } else if (key == "adaptive") {
      if (!value.is_object()) fail(source, key, "must be an object");
      for (const auto& [akey, avalue] : value.items()) {
        const std::string field = "adaptive." + akey;
        if (akey == "enabled") {
          if (!avalue.is_boolean()) fail(source, field, "must be true or false");
          plan.adaptive.enabled = avalue.get<bool>();
        } else if (akey == "up_after") {
          plan.adaptive.up_after = integer(avalue, source, field, 1, 100);
        } else if (akey == "down_after") {
          plan.adaptive.down_after = integer(avalue, source, field, 1, 100);
        } else {
          fail(source, field, "unknown key");
        }
      }
    } else if (key == "exercises") {
      // Parsed below, after the other keys, so the order of keys does not matter.
    } else {
      fail(source, key, "unknown key");
    }
  }
  if (!j.contains("exercises")) fail(source, "exercises", "missing");
  const json& list = j["exercises"];
  if (!list.is_array()) fail(source, "exercises", "must be an array");
  if (list.empty()) fail(source, "exercises", "must not be empty");
  for (std::size_t i = 0; i < list.size(); ++i)
    plan.exercises.push_back(parse_item(list[i], source, "exercises[" + std::to_string(i) + "]"));
  return plan;
}

TrainingPlan read_plan(const std::filesystem::path& path) {
  return parse_plan(read_text_file(path), path.string());
}

json plan_to_json(const TrainingPlan& plan) {
  json j;
  j["rest_s"] = plan.rest_s;
  j["adaptive"] = {{"enabled", plan.adaptive.enabled},
                   {"up_after", plan.adaptive.up_after},
                   {"down_after", plan.adaptive.down_after}};
  json list = json::array();
  for (const PlanItem& item : plan.exercises) {
    json e;
    e["exercise"] = exercise_name(item.exercise);
    e["level"] = item.level;
    e["repetitions"] = item.repetitions;
    if (item.movement) e["movement"] = movement_name(*item.movement);
    for (const auto& s : kDoubleSettings)
      if (const auto& v = item.overrides.*(s.member)) e[s.key] = *v;
    if (item.overrides.goal_blocks) e["goal_blocks"] = *item.overrides.goal_blocks;
    list.push_back(std::move(e));
  }
  j["exercises"] = std::move(list);
  return j;
}

TrainingPlan default_plan() {
  TrainingPlan plan;
  plan.exercises = {
      {ExerciseKind::kReach, 1, 6, std::nullopt, {}},
      {ExerciseKind::kOpenToWidth, 1, 4, std::nullopt, {}},
      {ExerciseKind::kGraspAndPlace, 1, 4, std::nullopt, {}},
      {ExerciseKind::kBlocks, 1, 1, std::nullopt, {}},
      {ExerciseKind::kRangeOfMotion, 1, 3, std::nullopt, {}},
  };
  return plan;
}

}  // namespace armtrack::train
