// Difficulty levels of each exercise: the table of target sizes, distances, time limits, object
// widths and tolerances (every number and its rationale in docs/training.md, "Levels").
#pragma once

#include <vector>

#include "armtrack/train/exercise.hpp"

namespace armtrack::train {

inline constexpr int kMinLevel = 1;
inline constexpr int kMaxLevel = 5;

/// The settings of one trial. Fields an exercise does not use are left at 0 / empty.
struct LevelParams {
  double time_limit_s = 0.0;  ///< from the trial start, s
  double hold_s = 0.0;        ///< reach dwell / open-to-width hold, s
  double target_radius_m =
      0.0;  ///< reach target sphere; grasp-and-place target zone (on the table)
  double distance_fraction = 0.0;  ///< reach: target distance / reach; grasp: object→target / reach
  std::vector<double> apertures_mm{};  ///< open-to-width: one is drawn per trial
  double tolerance_mm = 0.0;           ///< opening tolerance (open-to-width band, grasp band)
  double width_mm = 0.0;               ///< width of the object's graspable part (cup, block)
  double grasp_radius_m = 0.0;      ///< hook tip within this distance of the object = in grasp zone
  double partition_height_m = 0.0;  ///< blocks: height of the partition above the table
  int goal_blocks = 0;              ///< blocks: blocks to move for success
  double rom_fraction = 0.0;        ///< range of motion: target = fraction × normative range
  double target_deg = 0.0;  ///< range of motion: explicit target range (overrides the fraction)
};

/// The built-in settings of `kind` at `level` (clamped to kMinLevel..kMaxLevel).
LevelParams level_params(ExerciseKind kind, int level);

/// Normative active range of motion (AAOS), deg: shoulder flexion 180, abduction 180, elbow 150.
double normative_rom_deg(RomMovement movement);

/// The range a range-of-motion trial must reach, deg: target_deg if set, else the fraction of the
/// normative range.
double rom_target_deg(const LevelParams& params, RomMovement movement);

}  // namespace armtrack::train
