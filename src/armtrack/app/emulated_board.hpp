// The emulated sensor board as a live session's board: a scenario played round after round (next
// seed each round) by sim::VirtualDevice on a pseudo-terminal, whose path the session's serial
// acquisition opens like a real port. Used by `armtrack demo` and `armtrack serve --emulate`.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "armtrack/live/board_link.hpp"

namespace armtrack::sim {
class VirtualDevice;
}

namespace armtrack::app {

class LoopingScenarioSource;

class EmulatedBoard final : public live::BoardLink {
 public:
  /// Throws UsageError for an unknown scenario.
  EmulatedBoard(std::string scenario, std::uint64_t seed);
  ~EmulatedBoard() override;

  std::string name() const override;
  std::vector<std::string> segments() const override;
  /// The scenario's arm.json; UsageError when the scenario is not an arm session.
  arm::ArmConfig default_arm_config() const override;
  double default_rate_hz() const override;
  /// The scenario's plan.json (training-session), else "".
  std::string training_plan_json() const override;
  /// The seed of the scenario's first round (training-session), else 0.
  std::uint64_t training_seed() const override;
  /// Starts the board (not streaming: the acquisition configures and starts it) on a new pty.
  std::string open(const live::BoardLinkSettings& settings) override;
  void close() override;

 private:
  std::string scenario_;
  std::uint64_t seed_;
  std::unique_ptr<LoopingScenarioSource> source_;
  bool played_ = false;  // source_ has been sampled: the next open() needs a fresh one
  std::unique_ptr<sim::VirtualDevice> device_;
};

}  // namespace armtrack::app
