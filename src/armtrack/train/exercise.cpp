#include "armtrack/train/exercise.hpp"

#include <array>

namespace armtrack::train {
namespace {

constexpr std::array<std::string_view, kExerciseKindCount> kExerciseNames = {
    "reach", "open_to_width", "grasp_and_place", "blocks", "range_of_motion"};
constexpr std::array<std::string_view, kRomMovementCount> kMovementNames = {
    "shoulder_flexion", "shoulder_abduction", "elbow_flexion"};

/// The enumerator whose name (its index in `names`) is `name`.
template <typename Enum, std::size_t N>
std::optional<Enum> from_name(const std::array<std::string_view, N>& names, std::string_view name) {
  for (std::size_t i = 0; i < N; ++i)
    if (names[i] == name) return static_cast<Enum>(i);
  return std::nullopt;
}

}  // namespace

std::string_view exercise_name(ExerciseKind kind) {
  return kExerciseNames[static_cast<std::size_t>(kind)];
}

std::optional<ExerciseKind> exercise_from_name(std::string_view name) {
  return from_name<ExerciseKind>(kExerciseNames, name);
}

std::string_view movement_name(RomMovement movement) {
  return kMovementNames[static_cast<std::size_t>(movement)];
}

std::optional<RomMovement> movement_from_name(std::string_view name) {
  return from_name<RomMovement>(kMovementNames, name);
}

std::string_view phase_name(Phase phase) {
  switch (phase) {
    case Phase::kNone:
      return "none";
    case Phase::kReach:
      return "reach";
    case Phase::kGrasp:
      return "grasp";
    case Phase::kTransport:
      return "transport";
    case Phase::kRelease:
      return "release";
    case Phase::kOpen:
      return "open";
    case Phase::kHold:
      return "hold";
    case Phase::kSweep:
      return "sweep";
  }
  return "none";
}

std::string_view outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kSuccess:
      return "success";
    case Outcome::kTimeout:
      return "timeout";
    case Outcome::kDrop:
      return "drop";
    case Outcome::kAborted:
      return "aborted";
    case Outcome::kSkipped:
      return "skipped";
  }
  return "aborted";
}

}  // namespace armtrack::train
