#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "armtrack/core/error.hpp"
#include "armtrack/sim/scenario.hpp"


namespace armtrack::sim {

// ---- MotionScenario --------------------------------------------------------------------------

namespace {
CableSensorParams cable_params(const MotionScenarioSetup& setup, const ScenarioOptions& o) {
  CableSensorParams cp = setup.cable;
  if (!o.errors) {
    cp.rest_shift_span_mm = 0.0;
    cp.noise_counts = 0.0;
  }
  if (!o.cable_rest_shifts) cp.rest_shift_span_mm = 0.0;
  return cp;
}
}  // namespace

class MotionScenario::Source : public BoardSource {
 public:
  Source(const MotionScenarioSetup& setup, const ScenarioOptions& o) : setup_(setup) {
    const ImuErrorProfile profile = o.errors ? o.profile : ImuErrorProfile::ideal();
    for (std::size_t i = 0; i < setup.motion.size(); ++i) {
      models_.emplace_back(profile, o.seed * 1000003ull + i);
    }
    cable_.emplace(cable_params(setup, o), o.seed);
  }
  int imu_count() const override { return static_cast<int>(models_.size()); }
  double duration() const override { return setup_.duration; }
  BoardReading sample(double t) override {
    BoardReading r;
    for (std::size_t i = 0; i < models_.size(); ++i) {
      const RigidMotion& m = *setup_.motion[i];
      const TemperatureModel& temp = *setup_.temperature[i];
      r.imu[i] = models_[i].sample(
          [&](double tau) {
            const RigidState s = m.at(tau);
            return TrueImu{s.omega, specific_force(s), temp.at(tau)};
          },
          t);
    }
    if (setup_.cable_magnet_mm) {
      magnet_mm_ = setup_.cable_magnet_mm(t);
    } else if (setup_.cable_pull_mm) {
      magnet_mm_ = cable_->magnet_mm(setup_.cable_pull_mm(t));
    }
    r.cable_mm = magnet_mm_;
    return r;
  }

  const MotionScenarioSetup& setup_;
  std::vector<ImuErrorModel> models_;
  std::optional<CableSensorModel> cable_;
  double magnet_mm_ = 0.0;
};

MotionScenario::MotionScenario(MotionScenarioSetup setup, const ScenarioOptions& options)
    : setup_(std::move(setup)),
      rate_hz_(setup_.rate_hz > 0 ? setup_.rate_hz : options.profile.sample_rate_hz),
      source_(std::make_unique<Source>(setup_, options)),
      truth_cable_(
          std::make_unique<CableSensorModel>(cable_params(setup_, options), options.seed)) {
  if (setup_.motion.empty() || static_cast<int>(setup_.motion.size()) > kMaxImus) {
    throw std::invalid_argument("MotionScenario: 1..kMaxImus IMUs");
  }
  if (setup_.segments.size() != setup_.motion.size() ||
      setup_.temperature.size() != setup_.motion.size()) {
    throw std::invalid_argument("MotionScenario: segments, motion and temperature differ in size");
  }
}

MotionScenario::~MotionScenario() = default;

BoardSource& MotionScenario::source() {
  return *source_;
}

const ImuErrorModel& MotionScenario::error_model(int imu) const {
  return source_->models_.at(imu);
}

const CableSensorModel& MotionScenario::cable_model() const {
  return *source_->cable_;
}

ImuTruth MotionScenario::imu_truth(int imu, double t) const {
  const RigidState s = setup_.motion.at(imu)->at(t);
  return ImuTruth{s.q, s.omega, specific_force(s), s.pos, setup_.temperature.at(imu)->at(t)};
}

namespace {
std::string prefix(const std::string& segment) {
  return segment.empty() ? "" : segment + ".";
}
}  // namespace

std::vector<std::string> MotionScenario::truth_columns() const {
  std::vector<std::string> c{"t"};
  for (const std::string& seg : setup_.segments) {
    for (const char* n :
         {"qw", "qx", "qy", "qz", "px", "py", "pz", "gx", "gy", "gz", "ax", "ay", "az", "temp"}) {
      c.push_back(prefix(seg) + n);
    }
  }
  if (has_cable()) {
    for (const char* n : {"cable_pull_mm", "hook_open_mm", "magnet_mm"}) c.push_back(n);
  }
  c.insert(c.end(), setup_.extra_truth_columns.begin(), setup_.extra_truth_columns.end());
  return c;
}

void MotionScenario::truth_row(double t, std::vector<double>& row) const {
  row.clear();
  row.push_back(t);
  for (std::size_t i = 0; i < setup_.motion.size(); ++i) {
    const ImuTruth tr = imu_truth(static_cast<int>(i), t);
    const Quat q = canonical(tr.q);
    row.insert(row.end(),
               {q.w(), q.x(), q.y(), q.z(), tr.pos.x(), tr.pos.y(), tr.pos.z(), tr.gyr.x(),
                tr.gyr.y(), tr.gyr.z(), tr.acc.x(), tr.acc.y(), tr.acc.z(), tr.temp_c});
  }
  if (has_cable()) {
    double pull = 0.0, magnet = 0.0;
    if (setup_.cable_magnet_mm) {
      magnet = setup_.cable_magnet_mm(t);
    } else {
      pull = setup_.cable_pull_mm(t);
      magnet = truth_cable_->magnet_mm(pull);
    }
    row.insert(row.end(), {pull, hook_opening_mm(pull, setup_.cable), magnet});
  }
  if (setup_.extra_truth) setup_.extra_truth(t, row);
}

// ---- registry --------------------------------------------------------------------------------

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, ScenarioInfo, std::less<>> scenarios;
};

Registry& storage() {
  static Registry* r = new Registry;  // never destroyed: lookups may happen during shutdown
  return *r;
}

/// The storage with the built-in scenarios registered (once, on first use).
Registry& registry() {
  static std::once_flag builtins;
  std::call_once(builtins, [] {
    register_thesis_scenarios();
    register_arm_session_scenarios();
  });
  return storage();
}

}  // namespace

void register_scenario(ScenarioInfo info) {
  Registry& r = storage();  // not registry(): the built-in registrations call this from call_once
  std::lock_guard lock(r.mutex);
  std::string name = info.name;
  r.scenarios[name] = std::move(info);
}

std::vector<ScenarioInfo> list_scenarios() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<ScenarioInfo> out;
  for (const auto& [name, info] : r.scenarios) out.push_back(info);
  return out;
}

const ScenarioInfo* find_scenario(std::string_view name) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  auto it = r.scenarios.find(name);
  return it == r.scenarios.end() ? nullptr : &it->second;
}

std::unique_ptr<Scenario> make_scenario(std::string_view name, const ScenarioOptions& options) {
  const ScenarioInfo* info = find_scenario(name);
  if (!info) {
    std::string known;
    for (const ScenarioInfo& s : list_scenarios()) known += (known.empty() ? "" : ", ") + s.name;
    throw UsageError("unknown scenario '" + std::string(name) + "' (known: " + known + ")");
  }
  if (!std::isfinite(options.seconds) || options.seconds < 0) {
    throw UsageError("--seconds must be a finite number >= 0 (0 = the scenario's default)");
  }
  return info->make(options);
}

}  // namespace armtrack::sim
