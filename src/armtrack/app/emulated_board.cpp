#include "armtrack/app/emulated_board.hpp"

#include <cmath>
#include <limits>

#include "armtrack/core/error.hpp"
#include "armtrack/sim/scenario.hpp"
#include "armtrack/sim/virtual_device.hpp"
#include "armtrack/simulate/simulated_arm.hpp"

namespace armtrack::app {

/// Plays a scenario over and over (a fresh instance, next seed, each round) so that an
/// emulated session runs until interrupted while every instance sees increasing times only.
class LoopingScenarioSource final : public sim::BoardSource {
 public:
  LoopingScenarioSource(std::string name, std::uint64_t seed)
      : name_(std::move(name)), seed_(seed) {
    make();
  }
  int imu_count() const override { return scenario_->source().imu_count(); }
  sim::BoardReading sample(double t) override {
    while (std::isfinite(length_) && t - offset_ >= length_) {
      offset_ += length_;
      ++round_;
      make();
    }
    return scenario_->source().sample(t - offset_);
  }
  double duration() const override { return std::numeric_limits<double>::infinity(); }
  const sim::Scenario& scenario() const { return *scenario_; }

 private:
  void make() {
    sim::ScenarioOptions o;
    o.seed = seed_ + round_;
    scenario_ = sim::make_scenario(name_, o);
    length_ = scenario_->duration();
    if (!(length_ > 1.0)) length_ = std::numeric_limits<double>::infinity();
  }
  std::string name_;
  std::uint64_t seed_;
  std::uint64_t round_ = 0;
  double offset_ = 0.0;
  double length_ = 0.0;
  std::unique_ptr<sim::Scenario> scenario_;
};

EmulatedBoard::EmulatedBoard(std::string scenario, std::uint64_t seed)
    : scenario_(std::move(scenario)),
      seed_(seed),
      source_(std::make_unique<LoopingScenarioSource>(scenario_, seed_)) {}

EmulatedBoard::~EmulatedBoard() {
  close();
}

std::string EmulatedBoard::name() const {
  return "emulated:" + scenario_;
}

std::vector<std::string> EmulatedBoard::segments() const {
  return source_->scenario().segments();
}

arm::ArmConfig EmulatedBoard::default_arm_config() const {
  const auto arm = source_->scenario().arm_description();
  if (!arm) {
    throw UsageError("scenario '" + scenario_ +
                     "' is not an arm session (no arm.json); choose e.g. rehab-session");
  }
  return simulate::arm_config_of(*arm);
}

double EmulatedBoard::default_rate_hz() const {
  return source_->scenario().rate_hz();
}

std::string EmulatedBoard::training_plan_json() const {
  for (const auto& [name, content] : source_->scenario().extra_files())
    if (name == "plan.json") return content;
  return {};
}

std::uint64_t EmulatedBoard::training_seed() const {
  return training_plan_json().empty() ? 0 : seed_;
}

std::string EmulatedBoard::open(const live::BoardLinkSettings& settings) {
  close();
  if (played_) source_ = std::make_unique<LoopingScenarioSource>(scenario_, seed_);
  played_ = true;
  sim::VirtualDeviceSettings vs;
  vs.firmware.sample_period_us = settings.sample_period_us;
  vs.firmware.wire = settings.wire;
  vs.firmware.imu_count = static_cast<std::uint8_t>(settings.imu_count);
  vs.firmware.streaming = false;
  device_ = std::make_unique<sim::VirtualDevice>(*source_, vs);
  device_->start();
  return device_->slave_path();
}

void EmulatedBoard::close() {
  if (device_) device_->stop();
  device_.reset();
}

}  // namespace armtrack::app
