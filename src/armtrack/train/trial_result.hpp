// The metrics of one trial (docs/training.md, "Metrics"): SI units (m, s, m/s) unless the name says
// _mm or _deg; NaN where a metric does not apply (null in JSON, "nan" in CSV).
#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "armtrack/train/exercise.hpp"

namespace armtrack::train {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct TrialResult {
  int trial = 0;  ///< 1-based trial number of the session
  ExerciseKind exercise = ExerciseKind::kReach;
  int level = 0;
  std::optional<RomMovement> movement;  ///< range of motion only
  double start_s = kNaN;                ///< pose time of the trial start, s
  double end_s = kNaN;                  ///< pose time of the trial end, s
  bool success = false;
  Outcome outcome = Outcome::kTimeout;
  double movement_time_s = kNaN;  ///< time in every phase but the dwell/hold
  double reach_s = kNaN;          ///< time in each phase (sums over a blocks trial)
  double grasp_s = kNaN;
  double transport_s = kNaN;
  double release_s = kNaN;
  double path_length_ratio =
      kNaN;  ///< hook-tip path length / straight distance through the key points
  double peak_speed_mps = kNaN;     ///< highest hook-tip speed, m/s
  double sparc = kNaN;              ///< smoothness of the speed profile (sparc.hpp)
  double endpoint_error_m = kNaN;   ///< reach: tip–target; grasp: cup–target zone centre, m
  double aperture_error_mm = kNaN;  ///< open-to-width: mean over the last hold; grasp: while held
  double aperture_overshoot_mm = kNaN;  ///< peak opening above the needed one, ≥ 0
  double drops = kNaN;
  double rom_deg = kNaN;  ///< range of motion of the swept joint angle, deg
  double blocks_moved = kNaN;

  nlohmann::json to_json() const;
  /// The CSV row (columns of trial_csv_columns(), no newline).
  std::string to_csv_row() const;
};

/// A metric of TrialResult (a double, NaN where it does not apply) and its column name.
struct MetricColumn {
  std::string_view name;
  double TrialResult::*member;
};
/// The metric columns, in the trials CSV's order (after `success`): movement_time_s … blocks_moved.
const std::vector<MetricColumn>& metric_columns();

/// Columns of the trials CSV: exercise, level, start_s, end_s, success, then the metrics, then
/// outcome, movement and trial. The JSON keys of TrialResult::to_json are the same names.
const std::vector<std::string_view>& trial_csv_columns();
/// trial_csv_columns() joined with commas (no newline).
std::string trial_csv_header();

/// Per exercise: trials, successes and the level reached.
struct ExerciseSummary {
  ExerciseKind exercise = ExerciseKind::kReach;
  int trials = 0;
  int successes = 0;
  int start_level = 0;
  int final_level = 0;
};

struct SessionSummary {
  double start_s = kNaN;  ///< first calibrated pose, s
  double end_s = kNaN;
  int trials = 0;  ///< completed (not aborted, not skipped)
  int successes = 0;
  int aborted = 0;
  int skipped = 0;  ///< ended by skip() ("next"); not in `trials`
  double blocks_moved = 0.0;
  std::vector<ExerciseSummary> exercises;  ///< in plan order, one per exercise kind present
  nlohmann::json to_json() const;
};

/// JSON number or null for NaN.
nlohmann::json number_or_null(double v);

}  // namespace armtrack::train
