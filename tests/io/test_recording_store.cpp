// Recordings-folder housekeeping (io/recording_store.hpp): stale `*.partial-PID` files of dead
// processes, and retention by age and by size, oldest first, never the recording being written;
// plus the config-record checks that keep a crafted log from breaking the session files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/recording.hpp"
#include "armtrack/io/recording_store.hpp"
#include "testing.hpp"

using namespace armtrack;
namespace fs = std::filesystem;

namespace {

// A PID that surely no longer runs: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

void write_bytes(const fs::path& p, std::size_t n, bool raw_log) {
  std::ofstream f(p, std::ios::binary);
  if (raw_log) f.write("ATLOG1\n\0", 8);
  f << std::string(n, 'x');
}

// A recording NAME.atlog + NAME.csv of about `mb` MB, last written `days` ago.
void recording(const fs::path& dir, const std::string& name, double mb, double days) {
  const auto bytes = static_cast<std::size_t>(mb * 1e6 / 2);
  write_bytes(dir / (name + ".atlog"), bytes, true);
  write_bytes(dir / (name + ".csv"), bytes, false);
  const auto t = fs::file_time_type::clock::now() -
                 std::chrono::duration_cast<fs::file_time_type::duration>(
                     std::chrono::duration<double>(days * 86400.0));
  fs::last_write_time(dir / (name + ".atlog"), t);
  fs::last_write_time(dir / (name + ".csv"), t);
}

}  // namespace

TEST(RecordingStore, RemovesOnlyPartialsOfDeadProcesses) {
  armtrack::testing::TempDir dir;
  const pid_t dead = dead_pid();
  std::ofstream(dir / ("s.csv.partial-" + std::to_string(dead))) << "x";
  std::ofstream(dir / ("s.txt.partial-" + std::to_string(::getpid()))) << "x";  // alive: us
  std::ofstream(dir / "s.partial-notapid") << "x";
  std::ofstream(dir / "s.csv") << "x";
  const auto removed = io::remove_stale_partials(dir.path());
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0].filename(), "s.csv.partial-" + std::to_string(dead));
  EXPECT_TRUE(fs::exists(dir / ("s.txt.partial-" + std::to_string(::getpid()))));
  EXPECT_TRUE(fs::exists(dir / "s.partial-notapid"));
  EXPECT_TRUE(fs::exists(dir / "s.csv"));
}

TEST(RecordingStore, RetentionByAgeThenSizeOldestFirstNeverTheCurrentOne) {
  armtrack::testing::TempDir dir;
  recording(dir.path(), "a", 1.0, 40);  // oldest
  recording(dir.path(), "b", 1.0, 20);
  recording(dir.path(), "c", 1.0, 10);
  recording(dir.path(), "d", 1.0, 0.5);
  recording(dir.path(), "now", 1.0, 90);  // the one being written (a stale mtime even)
  write_bytes(dir / "notes.csv", 3'000'000, false);       // not a recording
  write_bytes(dir / "fake.atlog", 3'000'000, false);      // no raw-log magic
  const auto keep = dir / "now.atlog";
  // Age: a (40 d) goes; b (20 d) and the current one stay.
  auto r = io::apply_retention(dir.path(), {30.0, 0.0}, keep);
  ASSERT_EQ(r.removed.size(), 1u);
  EXPECT_EQ(r.removed[0].filename(), "a.atlog");
  EXPECT_FALSE(fs::exists(dir / "a.csv"));
  // Size: 4 recordings of ≈1 MB, cap 2.5 MB: the oldest (b, c) go, d and the current one stay.
  r = io::apply_retention(dir.path(), {0.0, 2.5}, keep);
  ASSERT_EQ(r.removed.size(), 2u);
  EXPECT_EQ(r.removed[0].filename(), "b.atlog");
  EXPECT_EQ(r.removed[1].filename(), "c.atlog");
  EXPECT_TRUE(fs::exists(dir / "d.atlog"));
  EXPECT_TRUE(fs::exists(keep));
  EXPECT_LE(r.kept_bytes, 2'500'000u);
  // A cap below the current recording alone: everything else goes, it stays.
  r = io::apply_retention(dir.path(), {0.0, 0.1}, keep);
  EXPECT_TRUE(fs::exists(keep));
  EXPECT_FALSE(fs::exists(dir / "d.atlog"));
  EXPECT_TRUE(fs::exists(dir / "notes.csv"));
  EXPECT_TRUE(fs::exists(dir / "fake.atlog"));
  // No policy: nothing happens.
  EXPECT_TRUE(io::apply_retention(dir.path(), {}, keep).removed.empty());
}

TEST(SessionConfig, CraftedConfigRecordsAreErrorsNotBrokenFiles) {
  const auto base = [](const std::string& period, const std::string& seg) {
    return R"({"format":"armtrack","mode":"binary","sample_period_us":)" + period +
           R"(,"gyro_range_dps":300,"imus":1,"segments":[")" + seg + R"("],"port":"p"})";
  };
  EXPECT_NO_THROW(io::SessionConfig::from_json(base("10380", "forearm"), "log"));
  for (const std::string period : {"-1", "0", "-10380", "4294967295", "1000001"}) {
    try {
      io::SessionConfig::from_json(base(period, ""), "log");
      ADD_FAILURE() << period;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("sample_period_us " + period), std::string::npos)
          << e.what();
    }
  }
  for (const std::string& seg : {std::string("a,b"), std::string("a\\nb"), std::string("a\\rb"),
                                std::string("x\\\"y"), std::string(40, 'a')}) {
    try {
      io::SessionConfig::from_json(base("10380", seg), "log");
      ADD_FAILURE() << seg;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("log: bad config record: segment name"),
                std::string::npos)
          << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  // Floats and huge numbers in the integer fields (fuzz_config_json: get<int>() of 1e300 was a
  // float-to-int overflow, undefined behaviour) are one-line errors naming the field.
  const std::string ok = base("10380", "forearm");
  for (const std::string field : {"sample_period_us", "gyro_range_dps", "imus"}) {
    for (const std::string bad : {"1e300", "300.5", "-1e300", "18446744073709551615"}) {
      std::string text = ok;
      const auto at = text.find("\"" + field + "\":") + field.size() + 3;
      text.replace(at, text.find_first_of(",}", at) - at, bad);
      try {
        io::SessionConfig::from_json(text, "log");
        ADD_FAILURE() << field << " " << bad;
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("log: bad config record: " + field),
                  std::string::npos)
            << e.what();
      }
    }
  }
  EXPECT_THROW(io::SessionConfig::from_json(ok.substr(0, ok.size() - 1) + R"(,"max_rows":1e300})",
                                            "log"),
               InputError);
  // The CSV writer refuses such a column itself.
  armtrack::testing::TempDir dir;
  EXPECT_THROW(io::CsvWriter(dir / "x.csv", {"t", "a,b.gx"}), InputError);
}
