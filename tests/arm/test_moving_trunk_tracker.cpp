// The tracker on a moving trunk (docs/arm.md, 'Moving trunk'): a walking, leaning, turning
// session with a torso IMU is tracked relative to the trunk; without one the arm stays bounded in
// the world-levelled frame; arm.json's segments.torso is parsed with one-line errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/moving_trunk.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/simulate/simulated_arm.hpp"

namespace armtrack {
namespace {

struct TrunkRun {
  double hook_rel_trunk = 0;  ///< RMS over the exercise blocks, m
  double hook_world = 0;      ///< RMS of the hook in the world-levelled shoulder frame, m
  bool finite = true;       ///< every pose finite
  bool calibrated = false;  ///< the start protocol was found
};

/// A `rehab-walking` session (2 exercise blocks, thesis error model) through the tracker;
/// `torso`: the session has a torso IMU and the tracker uses it.
TrunkRun run(std::uint64_t seed, bool torso) {
  sim::ScenarioOptions o;
  o.seed = seed;
  o.seconds = 150.0;
  auto sc = sim::make_arm_session_scenario(sim::walking_session_params(torso), o);
  const arm::ArmConfig config = simulate::arm_config_of(*sc.scenario->arm_description());
  EXPECT_EQ(config.torso_imu, torso);
  arm::ArmTracker tracker(config);
  sim::BoardSource& src = sc.scenario->source();
  const std::size_t n = sc.session->sample_count();
  TrunkRun out;
  double h = 0, w = 0;
  long m = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = sc.session->sample_time(k);
    const sim::BoardReading r = src.sample(t);
    const ImuSample ua = sim::imu_sample(r.imu[0], t), fa = sim::imu_sample(r.imu[1], t);
    const ImuSample ts = sim::imu_sample(r.imu[2], t);
    const arm::ArmPose& p = tracker.update(ua, fa, r.cable_mm, torso ? &ts : nullptr);
    out.finite = out.finite && p.hook.allFinite() && p.upper_arm.coeffs().allFinite();
    bool exercise = false;
    for (const sim::ArmBlock& b : sc.session->blocks())
      exercise = exercise || (b.exercise && t >= b.t0 && t < b.t1);
    if (!exercise) continue;
    const sim::ArmTruth tr = sc.session->truth(t);
    h += (p.hook - tr.hook).squaredNorm();
    w += (p.hook - tr.trunk.q * tr.hook).squaredNorm();
    ++m;
  }
  out.calibrated = tracker.calibration().done;
  out.hook_rel_trunk = std::sqrt(h / static_cast<double>(m));
  out.hook_world = std::sqrt(w / static_cast<double>(m));
  EXPECT_TRUE(out.calibrated) << "seed " << seed;
  EXPECT_TRUE(out.finite) << "seed " << seed;
  return out;
}

TEST(MovingTrunkTracker, WithATorsoImuTheArmIsTrackedRelativeToTheTrunk) {
  for (std::uint64_t seed : {1u, 2u}) {
    const TrunkRun r = run(seed, true);
    EXPECT_LT(r.hook_rel_trunk, 0.025) << "seed " << seed;
    // The trunk really turned and leant: the world-levelled pose is far from the trunk's.
    EXPECT_GT(r.hook_world, 0.10) << "seed " << seed;
  }
}

TEST(MovingTrunkTracker, WithoutATorsoImuTheArmStaysBoundedInTheWorld) {
  for (std::uint64_t seed : {1u, 2u}) {
    const TrunkRun r = run(seed, false);
    EXPECT_LT(r.hook_world, 0.03) << "seed " << seed;
  }
}

std::string arm_json_with_torso(const std::string& torso, const std::string& start = "") {
  return R"({"segments": {"upper_arm": {"length_m": 0.3, "mounting": [[0,0,1],[0,1,0],[-1,0,0]]},
             "forearm": {"length_m": 0.33, "mounting": [[0,0,1],[0,1,0],[-1,0,0]]},
             "torso": )" +
         torso + "}" + start + "}";
}

TEST(MovingTrunkTracker, TorsoSegmentOfArmJson) {
  const arm::ArmConfig c = arm::parse_arm_config(
      arm_json_with_torso(R"({"mounting": [[1,0,0],[0,1,0],[0,0,1]], "sensor_position_m": [-0.2, 0.1, -0.1]})"));
  EXPECT_TRUE(c.torso_imu);
  EXPECT_NEAR(c.torso.sensor_position_m.x(), -0.2, 1e-12);
  // Written and read back.
  const arm::ArmConfig back = arm::parse_arm_config(arm::arm_config_json(c));
  EXPECT_TRUE(back.torso_imu);
  EXPECT_NEAR((back.torso.sensor_position_m - c.torso.sensor_position_m).norm(), 0.0, 1e-12);
  arm::ArmConfig none = c;
  none.torso_imu = false;
  EXPECT_FALSE(arm::parse_arm_config(arm::arm_config_json(none)).torso_imu);
  const auto error_of = [](const std::string& text) {
    try {
      arm::parse_arm_config(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of(arm_json_with_torso("{}")).find("segments.torso.mounting: missing"),
            std::string::npos);
  EXPECT_NE(error_of(arm_json_with_torso("[1]")).find("segments.torso: expected an object"),
            std::string::npos);
  EXPECT_NE(error_of(arm_json_with_torso(R"({"mounting": [[1,0,0],[0,1,0],[0,0,2]]})"))
                .find("segments.torso.mounting: not a rotation"),
            std::string::npos);
  EXPECT_NE(error_of(arm_json_with_torso(
                         R"({"mounting": [[1,0,0],[0,1,0],[0,0,1]], "sensor_position_m": [1, 0, 0]})"))
                .find("within 0.6 m"),
            std::string::npos);
  EXPECT_NE(error_of(arm_json_with_torso(R"({"mounting": [[1,0,0],[0,1,0],[0,0,1]]})",
                                         R"(, "start": "free-motion")"))
                .find("'npose-elbow-shoulder' start only"),
            std::string::npos);
}

}  // namespace
}  // namespace armtrack
