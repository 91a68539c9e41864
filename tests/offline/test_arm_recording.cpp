#include "armtrack/offline/arm_recording.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <vector>

#include "armtrack/core/error.hpp"
#include "testing.hpp"

namespace armtrack::offline {
namespace {

arm::ArmConfig small_arm() {
  arm::ArmConfig c;
  c.upper_arm.length_m = 0.3;
  c.forearm.length_m = 0.33;
  return c;
}

/// `n` still samples of both IMUs at 100 Hz, gravity along +z.
void write_still_arm_csv(const std::filesystem::path& path, int n) {
  std::ofstream f(path);
  f << "t,upper_arm.gx,upper_arm.gy,upper_arm.gz,upper_arm.ax,upper_arm.ay,upper_arm.az,"
       "forearm.gx,forearm.gy,forearm.gz,forearm.ax,forearm.ay,forearm.az\n";
  for (int i = 0; i < n; ++i) f << i * 0.01 << ",0,0,0,0,0,9.81,0,0,0,0,0,9.81\n";
}

TEST(ArmRecording, NamesTheSegmentsFoundWhenOneIsMissing) {
  testing::TempDir dir;
  std::ofstream(dir / "one.csv") << "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.81\n0.01,0,0,0,0,0,9.81\n";
  ArmRecordingRun run{(dir / "one.csv").string(), small_arm(), "arm.json",
                      (dir / "out.csv").string(), false};
  try {
    track_arm_recording(run);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing segment 'upper_arm'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("segments found: (none)"), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
}

/// What track_arm_recording throws ("" when it does not).
std::string arm_error(const ArmRecordingRun& run, const ArmRecordingHooks& hooks = {}) {
  try {
    track_arm_recording(run, hooks);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ArmRecording, ATorsoInArmJsonNeedsTorsoColumnsAndBadTorsoValuesAreNamed) {
  testing::TempDir dir;
  write_still_arm_csv(dir / "two.csv", 50);
  arm::ArmConfig c = small_arm();
  c.torso_imu = true;
  ArmRecordingRun run{(dir / "two.csv").string(), c, "arm.json", (dir / "out.csv").string(), false};
  EXPECT_NE(arm_error(run).find("missing segment 'torso' (arm.json has segments.torso"),
            std::string::npos);
  // Torso columns with a value that is not a number: the file and line.
  {
    std::ofstream f(dir / "three.csv");
    f << "t,upper_arm.gx,upper_arm.gy,upper_arm.gz,upper_arm.ax,upper_arm.ay,upper_arm.az,"
         "forearm.gx,forearm.gy,forearm.gz,forearm.ax,forearm.ay,forearm.az,"
         "torso.gx,torso.gy,torso.gz,torso.ax,torso.ay,torso.az\n";
    for (int i = 0; i < 50; ++i)
      f << i * 0.01 << ",0,0,0,0,0,9.81,0,0,0,0,0,9.81,0,0," << (i == 7 ? "nan" : "0")
        << ",0,0,9.81\n";
  }
  run.input = (dir / "three.csv").string();
  const std::string e = arm_error(run);
  EXPECT_NE(e.find("three.csv:9"), std::string::npos) << e;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
  // Torso columns that arm.json does not describe are ignored, with a warning.
  run.config = small_arm();
  std::vector<std::string> messages;
  ArmRecordingHooks hooks;
  hooks.message = [&](const std::string& m) { messages.push_back(m); };
  arm_error(run, hooks);
  EXPECT_TRUE(std::any_of(messages.begin(), messages.end(), [](const std::string& m) {
    return m.find("torso.* columns ignored") != std::string::npos;
  }));
}

TEST(ArmRecording, WithoutTheStartProtocolReportsAllProgressAndWritesNothing) {
  testing::TempDir dir;
  write_still_arm_csv(dir / "still.csv", 50);
  ArmRecordingRun run{(dir / "still.csv").string(), small_arm(), "arm.json",
                      (dir / "out.csv").string(), true};
  std::vector<std::string> messages;
  std::vector<int> percents;
  ArmRecordingHooks hooks;
  hooks.message = [&](const std::string& m) { messages.push_back(m); };
  hooks.progress = [&](int p) { percents.push_back(p); };
  EXPECT_THROW(track_arm_recording(run, hooks), InputError);
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages.front(), "reading " + run.input);
  ASSERT_FALSE(percents.empty());
  EXPECT_EQ(percents.back(), 100);
  EXPECT_EQ(std::count(percents.begin(), percents.end(), 100), 1);
  EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
}

TEST(ArmRecording, FreeMotionWithoutMotionSaysSoAndWritesNothing) {
  testing::TempDir dir;
  write_still_arm_csv(dir / "still.csv", 3000);
  arm::ArmConfig c = small_arm();
  c.start = "free-motion";
  ArmRecordingRun run{(dir / "still.csv").string(), c, "arm.json", (dir / "out.csv").string(),
                      false};
  try {
    track_arm_recording(run);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not enough motion to calibrate"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
}

TEST(ArmRecording, WarnsWhenTheRecordingsRateDiffersFromTheConfig) {
  testing::TempDir dir;
  write_still_arm_csv(dir / "still.csv", 20);
  arm::ArmConfig c = small_arm();
  c.rate_hz = 50;
  ArmRecordingRun run{(dir / "still.csv").string(), c, "my-arm.json", (dir / "out.csv").string(),
                      false};
  std::vector<std::string> messages;
  ArmRecordingHooks hooks;
  hooks.message = [&](const std::string& m) { messages.push_back(m); };
  hooks.interrupted = [] { return true; };
  const ArmRecordingResult r = track_arm_recording(run, hooks);
  EXPECT_FALSE(r.completed);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_EQ(messages[1], "warning: " + run.input +
                             " samples at 100.00 Hz, my-arm.json says rate_hz 50.00 (using the "
                             "latter)");
  EXPECT_FALSE(std::filesystem::exists(dir / "out.csv"));
}

TEST(ArmRecording, PoseColumnsWithAndWithoutJoints) {
  EXPECT_EQ(arm_pose_columns(false).size(), 18u);
  const auto with = arm_pose_columns(true);
  ASSERT_EQ(with.size(), 24u);
  EXPECT_EQ(with.front(), "t");
  EXPECT_EQ(with.back(), "pronation");
}

}  // namespace
}  // namespace armtrack::offline
