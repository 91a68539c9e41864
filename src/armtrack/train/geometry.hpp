// What a trial shows: its targets, objects and zones in the body frame (m), drawn by a viewer and
// used by the exercise logic; placed deterministically from the session seed and the trial number.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "armtrack/core/rotation.hpp"
#include "armtrack/train/exercise.hpp"
#include "armtrack/train/levels.hpp"

namespace armtrack::train {

class Workspace;

enum class ObjectKind : std::uint8_t { kCup, kBlock };

/// An object of the scene. Its position is its grasp point (where the hook tip closes on it);
/// resting objects have it in the table plane. A held object follows the hook tip.
struct ObjectState {
  int id = 0;
  ObjectKind kind = ObjectKind::kCup;
  Vec3 position = Vec3::Zero();  ///< m, body frame
  double width_mm = 0.0;         ///< width of the part the hook closes on
  bool held = false;
  bool placed = false;  ///< released on the target zone / moved over the partition
  nlohmann::json to_json() const;
  bool operator==(const ObjectState&) const = default;
};

/// A sphere the hook tip must enter (reach) or a zone on the table the object must be released
/// in (grasp-and-place; inside = horizontal distance below the radius).
struct Target {
  Vec3 position = Vec3::Zero();  ///< m, body frame
  double radius_m = 0.0;
  bool operator==(const Target&) const = default;
};

/// Box and Blocks layout: the partition stands on the table at lateral coordinate 0; the blocks
/// start on the arm's side (lateral > half the thickness) and count on the other side.
struct BlocksLayout {
  Vec3 partition_position = Vec3::Zero();    ///< foot of the partition's middle, on the table
  Vec3 partition_direction = Vec3::UnitY();  ///< horizontal unit vector along the partition
  double partition_length_m = 0.2;
  double partition_thickness_m = 0.01;
  double compartment_length_m = 0.2;       ///< each compartment's lateral extent
  Vec3 origin_centre = Vec3::Zero();       ///< centre of the start compartment, on the table
  Vec3 destination_centre = Vec3::Zero();  ///< centre of the other compartment
  std::vector<Vec3> supply;  ///< block spots in the start compartment (refilled when emptied)
  bool operator==(const BlocksLayout&) const = default;
};

struct TrialGeometry {
  int trial = 0;  ///< 1-based trial number of the session
  ExerciseKind exercise = ExerciseKind::kReach;
  int level = kMinLevel;
  std::optional<RomMovement> movement;  ///< range of motion only
  LevelParams params;                   ///< the settings this trial runs with
  /// Where the hook tip must be before the trial starts (reach, grasp-and-place, blocks).
  std::optional<Target> start;
  std::vector<Target> targets;
  std::vector<ObjectState> objects;  ///< at the trial start
  double aperture_mm = 0.0;          ///< open-to-width: the opening to show and hold
  double target_deg = 0.0;           ///< range of motion: the range to reach
  std::optional<BlocksLayout> blocks;
  nlohmann::json to_json() const;
};

/// The geometry of trial number `trial` (1-based) of a session seeded with `seed`: a pure function
/// of its arguments (the simulated patient and an offline re-scoring get the same targets).
TrialGeometry make_geometry(const Workspace& workspace, ExerciseKind exercise, int level,
                            const LevelParams& params, std::optional<RomMovement> movement,
                            std::uint64_t seed, int trial);

/// JSON array [x, y, z] of a vector.
nlohmann::json vec_json(const Vec3& v);
std::string_view object_kind_name(ObjectKind kind);

}  // namespace armtrack::train
