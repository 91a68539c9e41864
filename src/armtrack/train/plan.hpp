// A training plan: the list of exercises (level, repetitions, optional settings) with the rest
// between trials and the adaptive-difficulty rule; parsed from JSON with validation, written back
// by plan_to_json, and a built-in default plan. Format: docs/training.md, "Plan".
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/train/exercise.hpp"
#include "armtrack/train/levels.hpp"

namespace armtrack::train {

/// Settings of a plan entry that replace the level table's value at every level (units in the
/// names: m, s, mm, deg).
struct LevelOverrides {
  std::optional<double> time_limit_s;
  std::optional<double> hold_s;
  std::optional<double> target_radius_m;
  std::optional<double> distance_fraction;
  std::optional<double> aperture_mm;
  std::optional<double> tolerance_mm;
  std::optional<double> width_mm;
  std::optional<double> grasp_radius_m;
  std::optional<double> partition_height_m;
  std::optional<int> goal_blocks;
  std::optional<double> target_deg;
  bool operator==(const LevelOverrides&) const = default;
};

struct PlanItem {
  ExerciseKind exercise = ExerciseKind::kReach;
  int level = kMinLevel;  ///< starting level of this entry
  int repetitions = 1;    ///< trials (aborted trials are repeated and do not count)
  /// Range of motion only: the movement of every repetition; unset = the repetitions cycle
  /// through the movements the workspace allows.
  std::optional<RomMovement> movement;
  LevelOverrides overrides;
  /// The level table's settings at `level` with this entry's overrides applied.
  LevelParams params(int level) const;
  bool operator==(const PlanItem&) const = default;
};

/// Level up after `up_after` successes in a row, down after `down_after` failures in a row
/// (aborted trials do not count); streaks restart after a change and at each plan entry.
struct AdaptiveRule {
  bool enabled = true;
  int up_after = 3;
  int down_after = 2;
  bool operator==(const AdaptiveRule&) const = default;
};

struct TrainingPlan {
  double rest_s = 2.0;  ///< rest between trials, s
  AdaptiveRule adaptive;
  std::vector<PlanItem> exercises;
  bool operator==(const TrainingPlan&) const = default;
};

/// Parses plan JSON. `source` names the file in error messages. Throws InputError with one line
/// naming the field ("plan.json: exercises[2].width_mm: must be > 0 (got -3)"); nothing is
/// returned then.
TrainingPlan parse_plan(const std::string& text, const std::string& source = "plan.json");
/// Reads and parses a plan file (InputError if it cannot be read).
TrainingPlan read_plan(const std::filesystem::path& path);
/// The plan as JSON (the format parse_plan reads; only the overrides that are set are written).
nlohmann::json plan_to_json(const TrainingPlan& plan);

/// All five exercises, a few repetitions each, starting at level 1; adaptive difficulty on.
TrainingPlan default_plan();

}  // namespace armtrack::train
