// Workspace geometry and target placement: reachable, in front, on the table, deterministic.
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/train/geometry.hpp"
#include "armtrack/train/levels.hpp"
#include "armtrack/train/prng.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::train {
namespace {

TEST(Workspace, FreeSpaceHomeAndTable) {
  const Workspace ws = Workspace::free_space(0.30, 0.33);
  EXPECT_DOUBLE_EQ(ws.reach(), 0.63);
  EXPECT_TRUE(ws.home().isApprox(Vec3(0.0, 0.33, -0.30)));
  EXPECT_DOUBLE_EQ(ws.table_z(), -0.30);
  EXPECT_GT(ws.table_span(), 0.2);
  for (double s : {-ws.table_span(), -0.1, 0.0, 0.17, ws.table_span()}) {
    const Vec3 p = ws.table_point(s);
    EXPECT_NEAR(ws.lateral(p), s, 1e-12);
    EXPECT_NEAR(ws.height(p), 0.0, 1e-12);
    EXPECT_LE(p.norm(), 0.9 * ws.reach() + 1e-12);
  }
  EXPECT_GT(ws.table_point(0.1).x(), 0.0);  // positive lateral = towards the (right) arm's side
  EXPECT_LT(Workspace::free_space(0.30, 0.33, true).table_point(0.1).x(), 0.0);
}

TEST(Workspace, TableTopArcAboutThePivot) {
  const Workspace ws = Workspace::table_top(0.30, 0.33);
  EXPECT_DOUBLE_EQ(ws.reach(), 0.33);
  EXPECT_NEAR((ws.home() - ws.centre()).norm(), 0.33, 1e-12);
  EXPECT_NEAR(ws.centre().norm(), 0.30, 1e-12);
  for (double s : {-ws.table_span(), -0.05, 0.0, 0.2, ws.table_span()}) {
    const Vec3 p = ws.table_point(s);
    EXPECT_NEAR((p - ws.centre()).norm(), 0.33, 1e-12);  // the forearm's tip can be there
    EXPECT_NEAR(ws.lateral(p), s, 1e-12);
    EXPECT_NEAR(ws.height(p), 0.0, 1e-12);
  }
}

TEST(Workspace, ReachTargetsAreReachableAndInFront) {
  for (const Workspace& ws : {Workspace::free_space(0.27, 0.30), Workspace::free_space(0.33, 0.37),
                              Workspace::table_top(0.30, 0.33)}) {
    for (int level = kMinLevel; level <= kMaxLevel; ++level) {
      const LevelParams p = level_params(ExerciseKind::kReach, level);
      for (int trial = 1; trial <= 200; ++trial) {
        Prng prng = Prng::for_trial(7, trial);
        const Vec3 t = ws.reach_target(p.distance_fraction, prng);
        const double from_centre = (t - ws.centre()).norm();
        EXPECT_LE(from_centre, ws.reach() + 1e-12);
        EXPECT_GT(t.y(), ws.centre().y());  // in front
        if (ws.mode() == WorkspaceMode::kFreeSpace) {
          EXPECT_NEAR(from_centre, p.distance_fraction * ws.reach(), 1e-12);
          EXPECT_GE((t - ws.home()).norm(), 0.1);
          EXPECT_LE(t.z(), from_centre * std::sin(10.0 * M_PI / 180.0) + 1e-12);
        } else {
          EXPECT_NEAR((t - ws.home()).norm(), p.distance_fraction * ws.forearm_m(), 1e-12);
        }
      }
    }
  }
}

TEST(Geometry, DeterministicPerSeedAndTrial) {
  const Workspace ws = Workspace::free_space(0.30, 0.33);
  const LevelParams p = level_params(ExerciseKind::kGraspAndPlace, 3);
  const auto a = make_geometry(ws, ExerciseKind::kGraspAndPlace, 3, p, std::nullopt, 11, 4);
  const auto b = make_geometry(ws, ExerciseKind::kGraspAndPlace, 3, p, std::nullopt, 11, 4);
  const auto c = make_geometry(ws, ExerciseKind::kGraspAndPlace, 3, p, std::nullopt, 11, 5);
  EXPECT_EQ(a.to_json().dump(), b.to_json().dump());
  EXPECT_NE(a.to_json().dump(), c.to_json().dump());
  // Cup and target on the table, reachable, the requested distance apart.
  ASSERT_EQ(a.objects.size(), 1u);
  ASSERT_EQ(a.targets.size(), 1u);
  EXPECT_NEAR(ws.height(a.objects[0].position), 0.0, 1e-12);
  EXPECT_NEAR((a.objects[0].position - a.targets[0].position).norm(),
              p.distance_fraction * ws.reach(), 1e-12);
  EXPECT_LE(a.objects[0].position.norm(), 0.9 * ws.reach());
}

TEST(Geometry, BlocksOnTheArmsSide) {
  for (const Workspace& ws :
       {Workspace::free_space(0.30, 0.33), Workspace::table_top(0.30, 0.33)}) {
    const LevelParams p = level_params(ExerciseKind::kBlocks, 1);
    const auto g = make_geometry(ws, ExerciseKind::kBlocks, 1, p, std::nullopt, 1, 1);
    ASSERT_TRUE(g.blocks.has_value());
    ASSERT_EQ(g.objects.size(), 3u);
    for (const auto& o : g.objects) {
      EXPECT_GT(ws.lateral(o.position) - p.width_mm * 0.5e-3,
                g.blocks->partition_thickness_m / 2.0);
      EXPECT_LE(std::abs(ws.lateral(o.position)), ws.table_span());
    }
    EXPECT_LT(ws.lateral(g.blocks->destination_centre), 0.0);
  }
}

TEST(Prng, FixedSequence) {
  Prng a(42);
  Prng b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
  Prng c(1);
  for (int i = 0; i < 1000; ++i) {
    const double u = c.uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    const int k = c.below(5);
    EXPECT_GE(k, 0);
    EXPECT_LT(k, 5);
  }
  // SplitMix64's published first output for seed 0 (reference implementation).
  Prng z(0);
  EXPECT_EQ(z.next(), 0xE220A8397B1DCDAFULL);
}

}  // namespace
}  // namespace armtrack::train
