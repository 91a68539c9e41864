// Training plans: the default plan, JSON round trip, and the validation of bad plans (one clear
// line naming the field, nothing returned).
#include <gtest/gtest.h>

#include <string>

#include "armtrack/core/error.hpp"
#include "armtrack/train/plan.hpp"

namespace armtrack::train {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_plan(text, "plan.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TrainingPlan, DefaultPlanHasAllFiveExercises) {
  const TrainingPlan plan = default_plan();
  ASSERT_EQ(plan.exercises.size(), 5u);
  for (int k = 0; k < kExerciseKindCount; ++k) {
    EXPECT_EQ(plan.exercises[static_cast<std::size_t>(k)].exercise, static_cast<ExerciseKind>(k));
    EXPECT_EQ(plan.exercises[static_cast<std::size_t>(k)].level, kMinLevel);
    EXPECT_GE(plan.exercises[static_cast<std::size_t>(k)].repetitions, 1);
  }
  EXPECT_TRUE(plan.adaptive.enabled);
  EXPECT_EQ(plan.adaptive.up_after, 3);
  EXPECT_EQ(plan.adaptive.down_after, 2);
}

TEST(TrainingPlan, JsonRoundTrip) {
  TrainingPlan plan = default_plan();
  EXPECT_EQ(parse_plan(plan_to_json(plan).dump(2)), plan);
  plan.rest_s = 3.5;
  plan.adaptive = {false, 4, 1};
  plan.exercises[1].overrides.aperture_mm = 33.0;
  plan.exercises[1].overrides.tolerance_mm = 2.5;
  plan.exercises[3].overrides.goal_blocks = 20;
  plan.exercises[4].movement = RomMovement::kShoulderAbduction;
  plan.exercises[4].overrides.target_deg = 95.0;
  plan.exercises[2].overrides.width_mm = 62.5;
  const std::string text = plan_to_json(plan).dump();
  const TrainingPlan back = parse_plan(text);
  EXPECT_EQ(back, plan);
  EXPECT_EQ(plan_to_json(back).dump(), text);
}

TEST(TrainingPlan, OverridesReplaceTheLevelTable) {
  const TrainingPlan plan = parse_plan(R"({"exercises": [
      {"exercise": "open_to_width", "level": 3, "repetitions": 2, "aperture_mm": 17,
       "hold_s": 1.5}]})");
  const LevelParams p = plan.exercises[0].params(5);
  ASSERT_EQ(p.apertures_mm.size(), 1u);
  EXPECT_EQ(p.apertures_mm[0], 17.0);
  EXPECT_EQ(p.hold_s, 1.5);
  EXPECT_EQ(p.tolerance_mm, level_params(ExerciseKind::kOpenToWidth, 5).tolerance_mm);
}

TEST(TrainingPlan, BadPlansNameTheField) {
  const std::string ok = R"("level": 1, "repetitions": 2)";
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "juggle", )" + ok + "}]}"),
            "plan.json: exercises[0].exercise: unknown exercise \"juggle\" (known: reach, "
            "open_to_width, grasp_and_place, blocks, range_of_motion)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", )" + ok +
                     R"(}, {"exercise": "grasp_and_place", )" + ok + R"(, "width_mm": -3}]})"),
            "plan.json: exercises[1].width_mm: must be > 0 and <= 150 (got -3)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", "level": 6, "repetitions": 1}]})"),
            "plan.json: exercises[0].level: must be in 1..5 (got 6)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", "level": 0, "repetitions": 1}]})"),
            "plan.json: exercises[0].level: must be in 1..5 (got 0)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", "level": 1.5, "repetitions": 1}]})"),
            "plan.json: exercises[0].level: must be an integer");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", "level": 1,)"),
            "plan.json: offset 49: not valid JSON");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", "repetitions": 1}]})"),
            "plan.json: exercises[0].level: missing");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", "level": 1}]})"),
            "plan.json: exercises[0].repetitions: missing");
  EXPECT_EQ(error_of(R"({"exercises": [{"level": 1, "repetitions": 1}]})"),
            "plan.json: exercises[0].exercise: missing");
  EXPECT_EQ(error_of(R"({"rest_s": 2})"), "plan.json: exercises: missing");
  EXPECT_EQ(error_of(R"({"exercises": []})"), "plan.json: exercises: must not be empty");
  EXPECT_EQ(error_of(R"([1, 2])"), "plan.json: expected a JSON object");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", )" + ok + R"(, "width_mm": 30}]})"),
            "plan.json: exercises[0].width_mm: not a setting of reach");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", )" + ok + R"(, "radius": 3}]})"),
            "plan.json: exercises[0].radius: unknown key");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "blocks", )" + ok +
                     R"(, "width_mm": 20, "tolerance_mm": 25}]})"),
            "plan.json: exercises[0].tolerance_mm: must be smaller than width_mm (25 >= 20 at "
            "level 1)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", )" + ok + R"(, "hold_s": 8}]})"),
            "plan.json: exercises[0].hold_s: must be shorter than time_limit_s (8 >= 8 at level "
            "2)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "range_of_motion", )" + ok +
                     R"(, "movement": "wave"}]})"),
            "plan.json: exercises[0].movement: unknown movement \"wave\" (known: "
            "shoulder_flexion, shoulder_abduction, elbow_flexion)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", )" + ok + R"(}], "rest_s": -1})"),
            "plan.json: rest_s: must be in 0..600 (got -1)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", )" + ok +
                     R"(}], "adaptive": {"up_after": 0}})"),
            "plan.json: adaptive.up_after: must be in 1..100 (got 0)");
  EXPECT_EQ(error_of(R"({"exercises": [{"exercise": "reach", "level": 1, "repetitions": -2}]})"),
            "plan.json: exercises[0].repetitions: must be in 1..1000 (got -2)");
}

}  // namespace
}  // namespace armtrack::train

// Found by fuzz_config_json: a number too large for a double (nlohmann's out_of_range.406, not a
// parse_error) escaped every JSON reader as an unexpected exception; now a one-line InputError.
TEST(Plan, ANumberOutOfRangeIsAnInputError) {
  const std::string text = R"({"exercises": [{"exercise": "reach", "repetitions": 9.5e643767}]})";
  EXPECT_THROW((void)armtrack::train::parse_plan(text, "plan.json"), armtrack::InputError);
}
