// Recording when the disk fills: the raw log is cut back to its last whole record and closed,
// the error names the file, later writes do nothing, and what was written reads back whole.
// The disk is "full" through the file-size limit (RLIMIT_FSIZE), which needs no privileges.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

#include "armtrack/core/error.hpp"
#include "armtrack/io/raw_log.hpp"
#include "testing.hpp"

using namespace armtrack;

namespace {

/// Lowers this process's file-size limit for the scope (SIGXFSZ ignored: write fails EFBIG).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit r = saved_;
    r.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &r);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit saved_{};
  void (*old_handler_)(int) = nullptr;
};

TEST(RawLogDiskFull, WriteFailureKeepsWholeRecordsAndStopsWriting) {
  armtrack::testing::TempDir dir;
  const auto path = dir / "s.atlog";
  std::vector<std::uint8_t> chunk(700, 0x5a);
  std::string error;
  int written = 0;
  {
    const FileSizeLimit limit(20000);
    io::RawLogWriter log(path);
    log.config("{}");
    log.stream_start(0);
    try {
      for (int i = 0; i < 1000; ++i) {
        log.serial(chunk, static_cast<std::uint64_t>(i) * 1000);
        ++written;
      }
    } catch (const InputError& e) {
      error = e.what();
    }
    EXPECT_NO_THROW(log.serial(chunk, 1));  // after the failure: nothing, no error
    log.close();
  }
  EXPECT_NE(error.find("s.atlog: write failed: File too large"), std::string::npos) << error;
  EXPECT_LE(std::filesystem::file_size(path), 20000u);
  std::uint64_t serial = 0;
  const auto r = io::read_raw_log(path, [&](const io::LogRecord& rec) {
    if (rec.type == io::LogRecordType::kSerial) ++serial;
  });
  EXPECT_EQ(r.tail_error, "") << "the log must end on a whole record";
  EXPECT_EQ(serial, static_cast<std::uint64_t>(written));
  EXPECT_GT(written, 20);
}

}  // namespace
