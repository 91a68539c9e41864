#include "armtrack/offline/orient_recording.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "testing.hpp"

namespace armtrack::offline {
namespace {

/// `n` samples at 100 Hz of a still IMU lying flat, with a little alternating noise.
void write_still_csv(const std::filesystem::path& path, int n) {
  std::ofstream f(path);
  f << "t,gx,gy,gz,ax,ay,az\n";
  for (int i = 0; i < n; ++i) {
    const double e = (i % 2 ? 1 : -1) * 1e-3;
    f << i * 0.01 << "," << e << "," << -e << ",0," << e << ",0," << 9.81 + e << "\n";
  }
}

/// A baseline-filter run over a still recording of 300 samples written into `dir`.
OrientRecordingRun still_run(const testing::TempDir& dir) {
  write_still_csv(dir / "imu.csv", 300);
  OrientRecordingRun run;
  run.input = (dir / "imu.csv").string();
  run.output = (dir / "out.csv").string();
  run.filter = "baseline";
  return run;
}

TEST(OrientRecording, UnknownFilterIsAUsageErrorBeforeAnyReading) {
  OrientRecordingRun run;
  run.input = "/nonexistent/imu.csv";
  run.output = "/nonexistent/out.csv";
  run.filter = "kalman-of-the-future";
  std::vector<std::string> messages;
  OrientRecordingHooks hooks;
  hooks.message = [&](const std::string& m) { messages.push_back(m); };
  EXPECT_THROW(orient_recording(run, hooks), UsageError);
  EXPECT_TRUE(messages.empty());
}

TEST(OrientRecording, StillFlatImuStaysLevelAndEveryRowIsWritten) {
  testing::TempDir dir;
  OrientRecordingRun run = still_run(dir);
  run.noise = "none";
  std::vector<std::string> messages;
  int ends = 0;
  OrientRecordingHooks hooks;
  hooks.message = [&](const std::string& m) { messages.push_back(m); };
  hooks.progress_end = [&] { ++ends; };
  const OrientRecordingResult r = orient_recording(run, hooks);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.orientations, 300u);
  EXPECT_EQ(ends, 1);
  ASSERT_EQ(messages.size(), 1u);  // "reading …"; no noise line with "none"
  const io::CsvTable t = io::read_csv(run.output);
  ASSERT_EQ(t.rows(), 300u);
  const std::size_t qx = *t.find("qx"), qy = *t.find("qy");
  // Level: no rotation about a horizontal axis.
  EXPECT_LT(std::hypot(t.at(299, qx), t.at(299, qy)), 1e-3);
}

TEST(OrientRecording, AutoNoiseIsReportedAndInterruptionWritesNothing) {
  testing::TempDir dir;
  OrientRecordingRun run = still_run(dir);
  std::vector<std::string> messages;
  OrientRecordingHooks hooks;
  hooks.message = [&](const std::string& m) { messages.push_back(m); };
  hooks.interrupted = [] { return true; };
  EXPECT_FALSE(orient_recording(run, hooks).completed);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_EQ(messages[1].rfind("sensor noise (from the recording's still stretches): gyro ", 0),
            0u);
  EXPECT_FALSE(std::filesystem::exists(run.output));
}

}  // namespace
}  // namespace armtrack::offline
