#include "armtrack/train/trial_result.hpp"

#include <charconv>
#include <cmath>

namespace armtrack::train {
namespace {

void append_number(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ec == std::errc() ? ptr : buf);
}

/// Counts are integers in JSON.
bool is_count(std::string_view name) {
  return name == "drops" || name == "blocks_moved";
}

}  // namespace

const std::vector<MetricColumn>& metric_columns() {
  static const std::vector<MetricColumn> columns = {
      {"movement_time_s", &TrialResult::movement_time_s},
      {"reach_s", &TrialResult::reach_s},
      {"grasp_s", &TrialResult::grasp_s},
      {"transport_s", &TrialResult::transport_s},
      {"release_s", &TrialResult::release_s},
      {"path_length_ratio", &TrialResult::path_length_ratio},
      {"peak_speed_mps", &TrialResult::peak_speed_mps},
      {"sparc", &TrialResult::sparc},
      {"endpoint_error_m", &TrialResult::endpoint_error_m},
      {"aperture_error_mm", &TrialResult::aperture_error_mm},
      {"aperture_overshoot_mm", &TrialResult::aperture_overshoot_mm},
      {"drops", &TrialResult::drops},
      {"rom_deg", &TrialResult::rom_deg},
      {"blocks_moved", &TrialResult::blocks_moved},
  };
  return columns;
}

nlohmann::json number_or_null(double v) {
  return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
}

const std::vector<std::string_view>& trial_csv_columns() {
  static const std::vector<std::string_view> columns = [] {
    std::vector<std::string_view> c = {"exercise", "level", "start_s", "end_s", "success"};
    for (const auto& m : metric_columns()) c.push_back(m.name);
    c.insert(c.end(), {"outcome", "movement", "trial"});
    return c;
  }();
  return columns;
}

std::string trial_csv_header() {
  std::string out;
  for (const auto& c : trial_csv_columns()) {
    if (!out.empty()) out += ',';
    out += c;
  }
  return out;
}

std::string TrialResult::to_csv_row() const {
  std::string out(exercise_name(exercise));
  out += ',' + std::to_string(level) + ',';
  append_number(out, start_s);
  out += ',';
  append_number(out, end_s);
  out += success ? ",1" : ",0";
  for (const auto& m : metric_columns()) {
    out += ',';
    append_number(out, this->*(m.member));
  }
  out += ',';
  out += outcome_name(outcome);
  out += ',';
  if (movement) out += movement_name(*movement);
  out += ',' + std::to_string(trial);
  return out;
}

nlohmann::json TrialResult::to_json() const {
  nlohmann::json j;
  j["trial"] = trial;
  j["exercise"] = exercise_name(exercise);
  j["level"] = level;
  j["movement"] = movement ? nlohmann::json(movement_name(*movement)) : nlohmann::json(nullptr);
  j["start_s"] = start_s;
  j["end_s"] = end_s;
  j["success"] = success;
  j["outcome"] = outcome_name(outcome);
  for (const auto& m : metric_columns()) {
    const double v = this->*(m.member);
    j[std::string(m.name)] = is_count(m.name) && !std::isnan(v)
                                 ? nlohmann::json(static_cast<long long>(v))
                                 : number_or_null(v);
  }
  return j;
}

nlohmann::json SessionSummary::to_json() const {
  nlohmann::json per = nlohmann::json::array();
  for (const auto& e : exercises)
    per.push_back({{"exercise", exercise_name(e.exercise)},
                   {"trials", e.trials},
                   {"successes", e.successes},
                   {"start_level", e.start_level},
                   {"final_level", e.final_level}});
  return {{"start_s", number_or_null(start_s)},
          {"end_s", number_or_null(end_s)},
          {"trials", trials},
          {"successes", successes},
          {"aborted", aborted},
          {"skipped", skipped},
          {"blocks_moved", static_cast<long long>(blocks_moved)},
          {"exercises", std::move(per)}};
}

}  // namespace armtrack::train
