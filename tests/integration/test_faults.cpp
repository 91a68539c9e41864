// Faults that used to hang or flood: an input FIFO without a writer, an endless input (pipe,
// /dev/zero), SIGTERM while reading, and a live session whose record folder cannot be written
// (tracking and streaming go on, one clear error).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <string>

#include "testing.hpp"

namespace {

using armtrack::testing::armtrack_exe;
using armtrack::testing::run_command;
using armtrack::testing::TempDir;
using Clock = std::chrono::steady_clock;

/// Runs `armtrack ARGS` in the background, sends SIGTERM after `after` seconds and returns
/// "rc=<exit code>" plus what it printed.
armtrack::testing::CommandResult term_after(const std::string& args, double after) {
  const std::string cmd = "('" + armtrack_exe().string() + "' " + args + " & p=$!; sleep " +
                          std::to_string(after) + "; kill -TERM $p; wait $p; echo rc=$?)";
  return run_command(cmd);  // (…) 2>&1: the background command's stderr is captured too
}

TEST(Faults, OrientOnAFifoWithoutWriterHonoursSigterm) {
  TempDir dir;
  const auto fifo = dir / "in.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = Clock::now();
  const auto r = term_after("orient --input '" + fifo.string() + "' --output '" +
                                (dir / "o.csv").string() + "'",
                            0.5);
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(4)) << r.output;
  EXPECT_NE(r.output.find("rc=130"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("interrupted while reading"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.csv"));
}

TEST(Faults, SigtermWhileAnEndlessInputIsReadStopsAtOnce) {
  TempDir dir;
  const auto fifo = dir / "in.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // A writer that never ends: valid rows, increasing time.
  const std::string writer =
      "awk 'BEGIN{print \"t,gx,gy,gz,ax,ay,az\"; for(i=1;;i++) printf \"%d,0,0,0,0,0,9.81\\n\", "
      "i}' > '" + fifo.string() + "' 2>/dev/null & w=$!; ";
  const std::string cmd = writer + "'" + armtrack_exe().string() + "' orient --input '" +
                          fifo.string() + "' --output '" + (dir / "o.csv").string() +
                          "' & p=$!; sleep 1.5; kill -TERM $p; wait $p; echo rc=$?; kill $w";
  const auto t0 = Clock::now();
  const auto r = run_command("(" + cmd + ")");
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(6)) << r.output;
  EXPECT_NE(r.output.find("rc=130"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("interrupted while reading"), std::string::npos) << r.output;
}

TEST(Faults, DevZeroAsInputIsAnErrorNotUnboundedMemory) {
  if (armtrack::testing::kSanitized) GTEST_SKIP() << "ulimit -v and a sanitizer's shadow memory";
  TempDir dir;
  const auto t0 = Clock::now();
  // 1 GiB of address space: far more than the bounded reader needs, far less than endless.
  const auto r = run_command("ulimit -v 1048576; '" + armtrack_exe().string() +
                             "' orient --input /dev/zero --output '" +
                             (dir / "o.csv").string() + "'");
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(10)) << r.output;
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("/dev/zero:1: line longer than 1 MiB"), std::string::npos) << r.output;
}

TEST(Faults, UnwritableRecordFolderStillTracksAndStreams) {
  TempDir dir;
  std::ofstream(dir / "a-file") << "not a folder";
  const auto r = run_command("'" + armtrack_exe().string() +
                             "' demo --http-port 0 --seconds 6 --no-training --record-dir '" +
                             (dir / "a-file" / "sessions").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("NOT RECORDING: " + (dir / "a-file" / "sessions").string() +
                          ": cannot create the recording folder"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("tracking and streaming go on"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("streaming,"), std::string::npos) << "status: tracking went on\n"
                                                            << r.output;
}

}  // namespace
