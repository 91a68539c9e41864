// The vocabulary of the exercise engine: exercise kinds, range-of-motion movements, trial phases
// and outcomes, with the names used in plan JSON, events and CSV (docs/training.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace armtrack::train {

enum class ExerciseKind : std::uint8_t {
  kReach,          ///< touch a target with the hook tip and dwell on it
  kOpenToWidth,    ///< open the hook to a shown aperture and hold it
  kGraspAndPlace,  ///< pick up the cup, carry it to a target zone, release it there
  kBlocks,         ///< virtual Box and Blocks: move blocks over a partition in 60 s
  kRangeOfMotion,  ///< one joint sweep (shoulder flexion / abduction, elbow flexion)
};
inline constexpr int kExerciseKindCount = 5;

enum class RomMovement : std::uint8_t { kShoulderFlexion, kShoulderAbduction, kElbowFlexion };
inline constexpr int kRomMovementCount = 3;

/// What the patient is doing inside a trial. Movement time is the time in every phase but kHold.
enum class Phase : std::uint8_t {
  kNone,       ///< no trial running
  kReach,      ///< moving the hook towards the target / the object
  kGrasp,      ///< hook tip in the object's grasp zone, not holding it yet
  kTransport,  ///< holding the object, not yet over the target zone
  kRelease,    ///< holding the object over the target zone
  kOpen,       ///< open-to-width: opening outside the tolerance band
  kHold,       ///< reach dwell / open-to-width hold: inside the goal, waiting for the hold time
  kSweep,      ///< range of motion: sweeping the joint
};

enum class Outcome : std::uint8_t {
  kSuccess,
  kTimeout,  ///< the time limit passed before the goal
  kDrop,     ///< the object was dropped (grasp-and-place)
  kAborted,  ///< tracking was lost, the session was paused or stopped; the trial is repeated
  kSkipped,  ///< the patient or therapist moved on ("next"): counts as done, not for the levels
};

std::string_view exercise_name(ExerciseKind kind);
std::optional<ExerciseKind> exercise_from_name(std::string_view name);
std::string_view movement_name(RomMovement movement);
std::optional<RomMovement> movement_from_name(std::string_view name);
std::string_view phase_name(Phase phase);
std::string_view outcome_name(Outcome outcome);

}  // namespace armtrack::train
