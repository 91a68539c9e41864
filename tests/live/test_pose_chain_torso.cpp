// The live pose chain with a third IMU: a torso sensor that arm.json describes is grouped with the
// arm's by counter and passed to the tracker; one it does not describe is ignored (two-IMU frames).
#include <gtest/gtest.h>

#include "armtrack/live/pose_chain.hpp"

namespace armtrack::live {
namespace {

arm::ArmConfig arm_config(bool torso) {
  arm::ArmConfig c;
  c.upper_arm.length_m = 0.3;
  c.forearm.length_m = 0.33;
  c.torso_imu = torso;
  return c;
}

ImuSample still(std::uint8_t id, std::uint32_t counter) {
  ImuSample s;
  s.sensor_id = id;
  s.counter = counter;
  s.t = counter / 100.0;
  s.acc = Vec3(0, 0, 9.81);
  return s;
}

int frames(PoseChain& chain, int ids, int counters) {
  int n = 0;
  for (int c = 0; c < counters; ++c)
    for (int id = 0; id < ids; ++id)
      n += chain.add(still(static_cast<std::uint8_t>(id), static_cast<std::uint32_t>(c))) ? 1 : 0;
  return n;
}

TEST(PoseChainTorso, ATorsoImuArmJsonDescribesJoinsTheGroup) {
  PoseChain chain(arm_config(true), {"upper_arm", "forearm", "torso"});
  EXPECT_EQ(frames(chain, 3, 40), 40);
  // Without the torso's sample a counter is not complete.
  PoseChain missing(arm_config(true), {"upper_arm", "forearm", "torso"});
  EXPECT_EQ(frames(missing, 2, 40), 0);
}

TEST(PoseChainTorso, ATorsoImuArmJsonDoesNotDescribeIsIgnored) {
  // The torso's samples never come: the arm's two complete every counter (grouped with the
  // torso, none would).
  PoseChain chain(arm_config(false), {"upper_arm", "forearm", "torso"});
  EXPECT_EQ(frames(chain, 2, 40), 40);
  // A two-IMU board with a torso arm.json: tracked without it.
  PoseChain two(arm_config(true), {"upper_arm", "forearm"});
  EXPECT_EQ(frames(two, 2, 40), 40);
}

}  // namespace
}  // namespace armtrack::live
