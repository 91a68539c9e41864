#include "armtrack/train/levels.hpp"

#include <algorithm>
#include <array>

namespace armtrack::train {
namespace {

using Table = std::array<LevelParams, kMaxLevel - kMinLevel + 1>;

// One row per level, 1..5 (docs/training.md, "Levels", gives the rationale of each number).
const Table& reach_table() {
  static const Table t = {{
      {.time_limit_s = 10, .hold_s = 0.3, .target_radius_m = 0.06, .distance_fraction = 0.55},
      {.time_limit_s = 8, .hold_s = 0.3, .target_radius_m = 0.05, .distance_fraction = 0.65},
      {.time_limit_s = 6, .hold_s = 0.3, .target_radius_m = 0.04, .distance_fraction = 0.72},
      {.time_limit_s = 5, .hold_s = 0.3, .target_radius_m = 0.03, .distance_fraction = 0.80},
      {.time_limit_s = 4, .hold_s = 0.3, .target_radius_m = 0.02, .distance_fraction = 0.88},
  }};
  return t;
}

const Table& open_table() {
  static const Table t = {{
      {.time_limit_s = 10, .hold_s = 2, .apertures_mm = {25, 40}, .tolerance_mm = 6},
      {.time_limit_s = 10, .hold_s = 2, .apertures_mm = {10, 25, 40}, .tolerance_mm = 5},
      {.time_limit_s = 8, .hold_s = 2, .apertures_mm = {10, 25, 40}, .tolerance_mm = 4},
      {.time_limit_s = 8, .hold_s = 2, .apertures_mm = {10, 20, 30, 40, 50}, .tolerance_mm = 3},
      {.time_limit_s = 6, .hold_s = 2, .apertures_mm = {10, 20, 30, 40, 50}, .tolerance_mm = 2},
  }};
  return t;
}

LevelParams grasp_row(double time, double radius, double fraction, double tol, double width,
                      double grasp) {
  return {.time_limit_s = time,
          .target_radius_m = radius,
          .distance_fraction = fraction,
          .tolerance_mm = tol,
          .width_mm = width,
          .grasp_radius_m = grasp};
}

const Table& grasp_table() {
  // time limit s, target zone radius m, cup→target / reach, tolerance mm, width mm, grasp zone m
  static const Table t = {{
      grasp_row(20, 0.08, 0.30, 10, 50, 0.05),
      grasp_row(18, 0.07, 0.40, 8, 45, 0.045),
      grasp_row(16, 0.06, 0.50, 6, 40, 0.04),
      grasp_row(14, 0.05, 0.55, 5, 35, 0.035),
      grasp_row(12, 0.04, 0.60, 4, 30, 0.03),
  }};
  return t;
}

LevelParams blocks_row(double tol, double width, double grasp, double partition, int goal) {
  return {.time_limit_s = 60,
          .tolerance_mm = tol,
          .width_mm = width,
          .grasp_radius_m = grasp,
          .partition_height_m = partition,
          .goal_blocks = goal};
}

const Table& blocks_table() {
  // tolerance mm, block width mm, grasp zone m, partition height m, blocks to move
  static const Table t = {{
      blocks_row(10, 50, 0.045, 0.04, 4),
      blocks_row(8, 40, 0.04, 0.06, 6),
      blocks_row(7, 35, 0.035, 0.08, 8),
      blocks_row(6, 30, 0.03, 0.10, 10),
      blocks_row(5, 25, 0.025, 0.12, 12),
  }};
  return t;
}

const Table& rom_table() {
  static const Table t = {{
      {.time_limit_s = 12, .rom_fraction = 0.4},
      {.time_limit_s = 12, .rom_fraction = 0.5},
      {.time_limit_s = 10, .rom_fraction = 0.6},
      {.time_limit_s = 10, .rom_fraction = 0.7},
      {.time_limit_s = 8, .rom_fraction = 0.8},
  }};
  return t;
}

const Table& table(ExerciseKind kind) {
  switch (kind) {
    case ExerciseKind::kReach:
      return reach_table();
    case ExerciseKind::kOpenToWidth:
      return open_table();
    case ExerciseKind::kGraspAndPlace:
      return grasp_table();
    case ExerciseKind::kBlocks:
      return blocks_table();
    case ExerciseKind::kRangeOfMotion:
      return rom_table();
  }
  return reach_table();
}

}  // namespace

LevelParams level_params(ExerciseKind kind, int level) {
  return table(kind)[static_cast<std::size_t>(std::clamp(level, kMinLevel, kMaxLevel) - kMinLevel)];
}

double normative_rom_deg(RomMovement movement) {
  switch (movement) {
    case RomMovement::kShoulderFlexion:
      return 180.0;
    case RomMovement::kShoulderAbduction:
      return 180.0;
    case RomMovement::kElbowFlexion:
      return 150.0;
  }
  return 180.0;
}

double rom_target_deg(const LevelParams& params, RomMovement movement) {
  return params.target_deg > 0 ? params.target_deg
                               : params.rom_fraction * normative_rom_deg(movement);
}

}  // namespace armtrack::train
