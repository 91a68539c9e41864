// Scenarios by name: a motion with its ground truth seen through the sensor models.
// See docs/simulation.md, 'Scenario registry'.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "armtrack/sim/arm_description.hpp"
#include "armtrack/sim/board_source.hpp"
#include "armtrack/sim/cable_sensor.hpp"
#include "armtrack/sim/imu_error_model.hpp"
#include "armtrack/sim/motion.hpp"
#include "armtrack/sim/temperature_model.hpp"

namespace armtrack::sim {

struct ScenarioOptions {
  double seconds = 0.0;    ///< length, s; 0 = the scenario's default
  std::uint64_t seed = 1;  ///< every random draw of the scenario derives from it
  /// Error profile of every IMU (each IMU gets its own seed-derived draws).
  ImuErrorProfile profile = ImuErrorProfile::adis16350();
  bool errors = true;  ///< false: ImuErrorProfile::ideal() — sensors report the truth
  /// false: the CS109AV magnet keeps its rest point (a foreign cable model takes its place).
  bool cable_rest_shifts = true;
};

/// Ground truth of one IMU at one instant.
struct ImuTruth {
  Quat q = Quat::Identity();  ///< sensor → earth (ENU)
  Vec3 gyr = Vec3::Zero();    ///< true angular rate, sensor frame, rad/s
  Vec3 acc = Vec3::Zero();    ///< true specific force at the sensor, sensor frame, m/s²
  Vec3 pos = Vec3::Zero();    ///< sensor position, earth frame, m
  double temp_c = 25.0;       ///< die temperature, °C
};

class Scenario {
 public:
  virtual ~Scenario() = default;
  /// The sensor side: board readings with every sensor error applied.
  virtual BoardSource& source() = 0;
  /// Segment of each IMU, the IMU CSV column prefix ("" for a single IMU; "upper_arm", …).
  virtual std::vector<std::string> segments() const = 0;
  virtual double rate_hz() const = 0;
  virtual double duration() const = 0;
  virtual bool has_cable() const = 0;
  /// Truth of IMU `imu` at time t (deterministic, any order of t).
  virtual ImuTruth imu_truth(int imu, double t) const = 0;
  /// Columns of the truth CSV (the first is "t") and one row of it.
  virtual std::vector<std::string> truth_columns() const = 0;
  virtual void truth_row(double t, std::vector<double>& row) const = 0;
  /// What arm.json records of an arm scenario (simulate/ writes the file); empty otherwise.
  virtual std::optional<ArmDescription> arm_description() const { return std::nullopt; }
  /// Further top-level keys of the scenario's arm.json, as the text of a JSON object (e.g. a
  /// training session's {"training": {"seed", "mode"}}); "" for none.
  virtual std::string arm_json_additions() const { return {}; }
  /// Further files a run writes into the output folder, name → content (e.g. a training
  /// session's plan.json and truth_trials.csv); none by default.
  virtual std::vector<std::pair<std::string, std::string>> extra_files() const { return {}; }
  /// The error model of IMU `imu` (its drawn device errors are part of the truth).
  virtual const ImuErrorModel& error_model(int imu) const = 0;
};

/// How a scenario's IMUs move and warm up; MotionScenario turns it into a Scenario.
struct MotionScenarioSetup {
  std::vector<std::string> segments;                       ///< one per IMU
  std::vector<std::shared_ptr<const RigidMotion>> motion;  ///< per IMU: the sensor's motion
  std::vector<std::shared_ptr<const TemperatureModel>> temperature;  ///< per IMU
  /// Cable pull over time, mm (0 = hook closed); empty = no cable sensor in this scenario.
  std::function<double(double)> cable_pull_mm;
  /// Bench tests move the magnet directly (no hook, no rest-point shift): position over time, mm.
  /// Takes precedence over cable_pull_mm.
  std::function<double(double)> cable_magnet_mm;
  CableSensorParams cable;
  double duration = 0.0;
  /// Output sample rate, Hz; 0 = the profile's sample_rate_hz.
  double rate_hz = 0.0;
  std::optional<ArmDescription> arm;  ///< arm scenarios: what their arm.json records
  std::string arm_json_additions;     ///< Scenario::arm_json_additions()
  /// Scenario::extra_files(): name → content.
  std::vector<std::pair<std::string, std::string>> extra_files;
  /// Extra truth columns (after the per-IMU ones) and their values at t.
  std::vector<std::string> extra_truth_columns;
  std::function<void(double t, std::vector<double>& row)> extra_truth;
};

/// The generic scenario: per-IMU rigid motions + temperature models + error models (+ cable).
/// Truth CSV: t, then per IMU `<seg.>qw,qx,qy,qz,px,py,pz,gx,gy,gz,ax,ay,az,temp` (true
/// orientation sensor → earth, position, angular rate, specific force, die temperature), then
/// `cable_pull_mm,hook_open_mm,magnet_mm` when there is a cable, then the extra columns.
/// `magnet_mm` is the true magnet position (with the shifting rest point); the rest point moves
/// when the hook closes, so truth_row() must be called in time order at the sample times (as
/// the board samples the source) for it to match what the sensor saw.
class MotionScenario : public Scenario {
 public:
  MotionScenario(MotionScenarioSetup setup, const ScenarioOptions& options);
  ~MotionScenario() override;
  BoardSource& source() override;
  std::vector<std::string> segments() const override { return setup_.segments; }
  double rate_hz() const override { return rate_hz_; }
  double duration() const override { return setup_.duration; }
  bool has_cable() const override {
    return static_cast<bool>(setup_.cable_pull_mm) || static_cast<bool>(setup_.cable_magnet_mm);
  }
  ImuTruth imu_truth(int imu, double t) const override;
  std::vector<std::string> truth_columns() const override;
  void truth_row(double t, std::vector<double>& row) const override;
  std::optional<ArmDescription> arm_description() const override { return setup_.arm; }
  std::string arm_json_additions() const override { return setup_.arm_json_additions; }
  std::vector<std::pair<std::string, std::string>> extra_files() const override {
    return setup_.extra_files;
  }
  const ImuErrorModel& error_model(int imu) const override;
  /// The cable model (its current rest point is part of the truth).
  const CableSensorModel& cable_model() const;

 private:
  class Source;
  MotionScenarioSetup setup_;
  double rate_hz_;
  std::unique_ptr<Source> source_;
  std::unique_ptr<CableSensorModel> truth_cable_;  // replays the source's rest-point draws
};

using ScenarioFactory = std::function<std::unique_ptr<Scenario>(const ScenarioOptions&)>;

struct ScenarioInfo {
  std::string name;            ///< e.g. "rotate-y-90"
  std::string summary;         ///< one line for --help
  double default_seconds = 0;  ///< length when ScenarioOptions::seconds is 0
  ScenarioFactory make;
};

/// Adds a scenario (a later one with the same name replaces the earlier).
void register_scenario(ScenarioInfo info);
/// All scenarios, sorted by name.
std::vector<ScenarioInfo> list_scenarios();
/// The scenario of that name, or nullptr.
const ScenarioInfo* find_scenario(std::string_view name);
/// Builds a scenario; throws UsageError "unknown scenario 'x' (known: a, b, …)" or on bad options
/// (seconds < 0 or not finite).
std::unique_ptr<Scenario> make_scenario(std::string_view name, const ScenarioOptions& options);

/// The thesis' experiments (thesis_scenarios.cpp).
void register_thesis_scenarios();
/// The rehabilitation sessions on the two-segment arm (arm_session.cpp).
void register_arm_session_scenarios();

}  // namespace armtrack::sim
