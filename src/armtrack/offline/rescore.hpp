// Re-scoring a recorded (or simulated) session offline: the recording through the same online
// tracker the live pipeline runs (two IMUs: arm::ArmTracker; the forearm alone: the table-top
// arm::ForearmTracker), its poses through train::TrainingEngine with the
// session's plan and seed, one row per trial into the trials CSV (docs/training.md). `armtrack
// train` is this; the training benchmark and the simulated patient use its CSV writer.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/train/trial_result.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::offline {

/// arm.json's optional `"training"` object: what a session needs besides the arm to be
/// re-scored exactly — the engine's seed (it places the targets) and the workspace mode.
struct TrainingSection {
  std::optional<std::uint64_t> seed;
  std::optional<train::WorkspaceMode> mode;
};
/// Reads `training` of arm.json text (absent: both unset). Throws InputError naming the key.
TrainingSection parse_training_section(const std::string& arm_json,
                                       const std::string& source = "arm.json");
/// The `training` object for arm.json: {"seed": S, "mode": "free_space" | "table_top"}.
nlohmann::json training_section_json(std::uint64_t seed, train::WorkspaceMode mode);

struct RescoreRun {
  std::filesystem::path input;   ///< IMU CSV with forearm.* (and upper_arm.*) columns, cable_mm
  std::filesystem::path config;  ///< arm.json
  std::filesystem::path plan;    ///< plan JSON (train::read_plan)
  /// Engine seed; unset: arm.json's training.seed, else 1.
  std::optional<std::uint64_t> seed;
};

struct RescoreHooks {
  std::function<void(int percent)> progress;  ///< after each percent of the samples
  std::function<bool()> interrupted;          ///< polled; true stops with InputError
};

struct RescoreResult {
  std::vector<train::TrialResult> trials;  ///< every trial, in order (aborted ones included)
  std::uint64_t seed = 1;
  train::WorkspaceMode mode = train::WorkspaceMode::kFreeSpace;
  std::size_t samples = 0;
  double calibrated_at_s = 0.0;  ///< when the start protocol completed (device time, s)
  bool plan_complete = false;    ///< the plan ended before the recording did
};

/// Reads the plan and arm.json first (a bad one fails before any work), then the recording.
/// Throws InputError with one line for a bad plan, config or recording, a recording without the
/// forearm, a training.mode that does not fit its IMUs, or one whose start protocol never
/// completes.
RescoreResult rescore(const RescoreRun& run, const RescoreHooks& hooks = {});

/// The trials CSV: train::trial_csv_header(), then one TrialResult::to_csv_row() a line.
std::string trials_csv(const std::vector<train::TrialResult>& trials);
/// Writes it atomically (InputError if the file cannot be written).
void write_trials_csv(const std::filesystem::path& path,
                      const std::vector<train::TrialResult>& trials);

}  // namespace armtrack::offline
