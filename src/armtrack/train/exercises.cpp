#include "armtrack/train/exercises.hpp"

namespace armtrack::train {

std::unique_ptr<Trial> make_trial(TrialStart start) {
  switch (start.geometry.exercise) {
    case ExerciseKind::kReach:
      return make_reach_trial(std::move(start));
    case ExerciseKind::kOpenToWidth:
      return make_open_to_width_trial(std::move(start));
    case ExerciseKind::kGraspAndPlace:
      return make_grasp_place_trial(std::move(start));
    case ExerciseKind::kBlocks:
      return make_blocks_trial(std::move(start));
    case ExerciseKind::kRangeOfMotion:
      return make_rom_trial(std::move(start));
  }
  return nullptr;
}

}  // namespace armtrack::train
