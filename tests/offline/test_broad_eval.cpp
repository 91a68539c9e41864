#include "armtrack/offline/broad_eval.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "testing.hpp"

namespace armtrack::offline {
namespace {

TEST(BroadEval, DecimationAveragesTheGyroAndKeepsTheLastOfTheRest) {
  io::BroadTrial t;
  t.name = "x";
  t.rate_hz = 100;
  for (int i = 0; i < 7; ++i) {
    t.gyr.push_back(Vec3(i, 0, 0));
    t.acc.push_back(Vec3(0, 0, i));
    t.movement.push_back(i % 2 == 0);
  }
  const io::BroadTrial d = decimated(t, 3);
  EXPECT_DOUBLE_EQ(d.rate_hz, 100.0 / 3);
  ASSERT_EQ(d.size(), 2u);  // the incomplete last group is dropped
  EXPECT_DOUBLE_EQ(d.gyr[0].x(), 1.0);
  EXPECT_DOUBLE_EQ(d.gyr[1].x(), 4.0);
  EXPECT_DOUBLE_EQ(d.acc[1].z(), 5.0);
  EXPECT_EQ(d.movement, (std::vector<bool>{true, false}));
  EXPECT_TRUE(d.mag.empty());
  EXPECT_EQ(decimated(t, 1).size(), 7u);
}

TEST(BroadEval, ScoresEveryTrialFilterAndModeInOrder) {
  BroadEvaluation eval;
  eval.dir = testing::test_data() / "broad";
  eval.filters = {"baseline", "madgwick"};
  std::size_t calls = 0;
  BroadEvaluationHooks hooks;
  hooks.progress = [&](std::size_t trial, std::size_t trials, const std::string&,
                       const std::string&, const std::string&) {
    EXPECT_EQ(trial, 1u);
    EXPECT_EQ(trials, 1u);
    ++calls;
  };
  const BroadEvaluationResult r = evaluate_broad(eval, hooks);
  EXPECT_TRUE(r.completed);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.modes, (std::vector<std::string>{"6D", "9D"}));
  ASSERT_EQ(r.scores.size(), 4u);
  EXPECT_EQ(calls, 4u);
  EXPECT_EQ(r.scores[1].filter, "baseline");
  EXPECT_EQ(r.scores[1].mode, "9D");
  EXPECT_EQ(r.scores[2].filter, "madgwick");
  for (const auto& s : r.scores) {
    EXPECT_GT(s.err.samples, 0u);
    EXPECT_TRUE(std::isfinite(s.err.total));
  }
  // One trial: the mean is the trial's score.
  EXPECT_DOUBLE_EQ(mean_score(r, "madgwick", "9D").total, r.scores[3].err.total);

  testing::TempDir dir;
  write_broad_scores_csv((dir / "rows.csv").string(), r);
  const io::CsvTable t = io::read_csv((dir / "rows.csv").string());
  ASSERT_EQ(t.rows(), 4u);
  EXPECT_DOUBLE_EQ(t.at(3, *t.find("filter_index")), 1.0);
  EXPECT_DOUBLE_EQ(t.at(3, *t.find("mode_9d")), 1.0);
}

TEST(BroadEval, MissingFolderUnknownFilterAndInterruption) {
  BroadEvaluation eval;
  eval.dir = "/nonexistent/broad";
  EXPECT_THROW(evaluate_broad(eval), InputError);
  eval.dir = testing::test_data() / "broad";
  eval.filters = {"nope"};
  EXPECT_THROW(evaluate_broad(eval), UsageError);
  eval.filters = {"baseline"};
  BroadEvaluationHooks hooks;
  hooks.interrupted = [] { return true; };
  const BroadEvaluationResult r = evaluate_broad(eval, hooks);
  EXPECT_FALSE(r.completed);
  EXPECT_TRUE(r.scores.empty());
}

}  // namespace
}  // namespace armtrack::offline
