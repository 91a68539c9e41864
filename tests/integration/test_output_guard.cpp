// The shared output-file guard (core/output_file.hpp) on every writing command: an output that is
// an input — by name, `./name`, absolute path or a symlink — or an existing non-regular file
// (/dev/null, a FIFO, a folder) is refused with one line and exit code 2, the input untouched.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>

#include "testing.hpp"

namespace armtrack {
namespace {

using testing::run_armtrack;
using testing::run_command;
using testing::TempDir;

const std::string kContent = "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.81\n0.01,0,0,0,0,0,9.81\n";

std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

class OutputGuard : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ofstream(dir_ / "in.csv") << kContent;
    std::filesystem::create_symlink(dir_ / "in.csv", dir_ / "link.csv");
  }
  // Runs `armtrack ARGS` in the temporary folder; expects the refusal and an untouched input.
  void expect_refused(const std::string& args, const std::string& why) {
    SCOPED_TRACE(args);
    const auto r = run_command("cd '" + dir_.path().string() + "' && '" +
                               testing::armtrack_exe().string() + "' " + args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_EQ(read_file(dir_ / "in.csv"), kContent);
    EXPECT_TRUE(std::filesystem::is_symlink(dir_ / "link.csv"));
  }
  TempDir dir_;
};

constexpr const char* kIsInput = "is the input";
constexpr const char* kNotRegular = "not a regular file";

TEST_F(OutputGuard, OrientRefusesEverySpellingOfItsInput) {
  const std::string abs = (dir_ / "in.csv").string();
  expect_refused("orient --input in.csv --output in.csv", kIsInput);
  expect_refused("orient --input in.csv --output ./in.csv", kIsInput);
  expect_refused("orient --input in.csv --output '" + abs + "'", kIsInput);
  expect_refused("orient --input ./in.csv --output link.csv", kIsInput);
  expect_refused("orient --input link.csv --output '" + abs + "'", kIsInput);
}

TEST_F(OutputGuard, EveryWritingCommandRefusesItsInput) {
  expect_refused("allan --imu --input in.csv --output ./in.csv", kIsInput);
  expect_refused("allan --imu --input in.csv --output out.csv --params link.csv", kIsInput);
  expect_refused("allan --rate 1 --input in.csv --output link.csv", kIsInput);
  expect_refused("arm --input in.csv --config arm.json --output ./in.csv", kIsInput);
  std::ofstream(dir_ / "arm.json") << "{}";
  expect_refused("arm --input x.csv --config arm.json --output arm.json", kIsInput);
  expect_refused("calibrate temperature --input in.csv --output link.csv", kIsInput);
  expect_refused("report --input in.csv --output ./in.csv", kIsInput);
  std::ofstream(dir_ / "plan.json") << "{}";
  expect_refused("train --input in.csv --config arm.json --plan plan.json --output plan.json",
                 kIsInput);
}

TEST_F(OutputGuard, ConvertComparesFilesNotNames) {
  // A raw log kept as log.csv: `--output ./log` would write ./log.csv over it.
  std::filesystem::copy_file(dir_ / "in.csv", dir_ / "log.csv");
  expect_refused("convert --input log.csv --output ./log", kIsInput);
  EXPECT_EQ(read_file(dir_ / "log.csv"), kContent);
  expect_refused("convert --input in.csv --output ./in", kIsInput);
}

TEST_F(OutputGuard, RefusesDeviceNodesFifosAndFolders) {
  expect_refused("orient --input in.csv --output /dev/null", kNotRegular);
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null was replaced";
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  expect_refused("allan --rate 1 --input in.csv --output fifo", "is a FIFO");
  std::filesystem::create_directory(dir_ / "folder");
  expect_refused("report --input in.csv --output folder", "is a folder");
  expect_refused("calibrate temperature --input in.csv --output /dev/null", kNotRegular);
}

}  // namespace
}  // namespace armtrack
