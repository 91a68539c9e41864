// The input-range layer (core/physical_ranges.hpp) end to end: one huge finite value in an IMU
// CSV, arm.json or a calibration file, and calibrations estimated from degenerate input, are
// refused with one line naming the file, the row/column or key and the accepted range — exit 1
// (2 for a bad flag), no output written.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "testing.hpp"

namespace armtrack {
namespace {

using testing::run_armtrack;
using testing::TempDir;
namespace fs = std::filesystem;

constexpr const char* kIdentity = "[[1,0,0],[0,1,0],[0,0,1]]";

/// A still single-IMU recording, z up, `rows` samples at 100 Hz; row `bad_row` (0-based, if any)
/// gets `bad_cell` in column gx.
void write_still(const fs::path& p, int rows, int bad_row = -1, const char* bad_cell = "") {
  std::ofstream f(p);
  f << "t,gx,gy,gz,ax,ay,az,temp\n";
  for (int i = 0; i < rows; ++i) {
    const double wobble = 1e-4 * std::sin(0.7 * i);
    f << 0.01 * i << ",";
    if (i == bad_row) f << bad_cell;
    else f << wobble;
    f << "," << -wobble << "," << wobble << "," << wobble << "," << -wobble << ","
      << 9.81 + wobble << ",25\n";
  }
}

class InputRanges : public ::testing::Test {
 protected:
  // Runs `armtrack ARGS`; expects exit `code`, one error line ("armtrack CMD: …", after any
  // progress lines) containing every one of `parts`, and no file at `output`.
  void expect_refused(const std::string& args, std::initializer_list<std::string> parts,
                      const fs::path& output, int code = 1) {
    SCOPED_TRACE(args);
    const auto r = run_armtrack(args);
    EXPECT_EQ(r.exit_code, code) << r.output;
    for (const auto& p : parts) EXPECT_NE(r.output.find(p), std::string::npos) << p << ": " << r.output;
    const std::size_t error_line = r.output.rfind("armtrack ");
    ASSERT_NE(error_line, std::string::npos) << r.output;
    EXPECT_EQ(r.output.find('\n', error_line), r.output.size() - 1) << r.output;
    EXPECT_EQ(r.output.find("armtrack "), error_line) << r.output;
    EXPECT_FALSE(fs::exists(output)) << output;
  }
  std::string at(const char* name) const { return (dir_ / name).string(); }
  void write_arm_json(const std::string& forearm_extra = "", const std::string& top_extra = "") {
    std::ofstream(dir_ / "arm.json")
        << R"({"rate_hz": 100, )" << top_extra << R"("segments": {"upper_arm": {"length_m": 0.3,
        "mounting": )" << kIdentity << R"(}, "forearm": {"length_m": 0.35, "mounting": )"
        << kIdentity << forearm_extra << "}}}";
  }
  void write_two_imu(const char* bad_cell) {
    std::ofstream f(dir_ / "two.csv");
    f << "t,upper_arm.gx,upper_arm.gy,upper_arm.gz,upper_arm.ax,upper_arm.ay,upper_arm.az,"
         "forearm.gx,forearm.gy,forearm.gz,forearm.ax,forearm.ay,forearm.az\n";
    for (int i = 0; i < 50; ++i)
      f << 0.01 * i << ",0,0,0,0,0,9.81," << (i == 20 ? bad_cell : "0") << ",0,0,0,0,9.81\n";
  }
  TempDir dir_;
};

TEST_F(InputRanges, HugeGyroCellIsRefusedByEveryImuCommand) {
  write_still(dir_ / "in.csv", 50, 10, "1e10");  // file line 12
  const std::string out = at("out.csv");
  const std::initializer_list<std::string> why = {"in.csv:12", "column 'gx' = 1e+10",
                                                  "accepted range [-100, 100] rad/s"};
  expect_refused("orient --input " + at("in.csv") + " --output " + out, why, out);
  expect_refused("allan --imu --input " + at("in.csv") + " --output " + out, why, out);
  expect_refused("calibrate gyro-bias --input " + at("in.csv") + " --output " + out, why, out);
}

TEST_F(InputRanges, ArmRefusesA1e308GyroCell) {
  write_arm_json();
  write_two_imu("1e308");
  const std::string out = at("out.csv");
  expect_refused("arm --input " + at("two.csv") + " --config " + at("arm.json") + " --output " + out,
                 {"two.csv:22", "column 'forearm.gx' = 1e+308", "accepted range"}, out);
}

TEST_F(InputRanges, TemperatureAccelAndTimeCellsAreChecked) {
  const std::string out = at("out.csv");
  std::ofstream(dir_ / "temp.csv") << "t,gx,gy,gz,ax,ay,az,temp\n0,0,0,0,0,0,9.81,25\n"
                                      "0.01,0,0,0,0,0,9.81,400\n";
  expect_refused("orient --input " + at("temp.csv") + " --output " + out,
                 {"temp.csv:3", "column 'temp' = 400", "[-60, 150] °C"}, out);
  std::ofstream(dir_ / "acc.csv") << "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.81\n0.01,0,0,0,0,-3e5,9.81\n";
  expect_refused("orient --input " + at("acc.csv") + " --output " + out,
                 {"acc.csv:3", "column 'ay'", "[-2000, 2000] m/s²"}, out);
  std::ofstream(dir_ / "time.csv") << "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.81\n0,0,0,0,0,0,9.81\n";
  expect_refused("orient --input " + at("time.csv") + " --output " + out,
                 {"time.csv:3", "does not increase"}, out);
}

TEST_F(InputRanges, ArmJsonSensorPositionAndCalibrationFile) {
  write_two_imu("0");
  const std::string out = at("out.csv");
  const std::string args =
      "arm --input " + at("two.csv") + " --config " + at("arm.json") + " --output " + out;
  write_arm_json(R"(, "sensor_position_m": [0.04, 0, 1e308])");
  expect_refused(args, {"arm.json", "segments.forearm.sensor_position_m[2] = 1e+308",
                        "[-2, 2] m"}, out);
  // A calibration file with a 3.9e303 temperature coefficient is refused when it is loaded.
  write_arm_json();
  std::ofstream(dir_ / "cal.json") << R"({"gyro_temp_coeff": [3.9e303, 0, 0]})";
  std::ofstream(dir_ / "arm.json") << R"({"segments": {"upper_arm": {"length_m": 0.3, "mounting": )"
                                   << kIdentity << R"(}, "forearm": {"length_m": 0.35, "mounting": )"
                                   << kIdentity
                                   << R"(}}, "sensors": {"forearm": {"calibration": "cal.json"}}})";
  expect_refused(args, {"cal.json", "gyro_temp_coeff[0] = 3.9e+303", "rad/s/°C"}, out);
}

TEST_F(InputRanges, CalibrateRefusesDegenerateInputAndWritesNothing) {
  write_still(dir_ / "still.csv", 400);
  const std::string out = at("cal.json");
  const std::string s = " --input " + at("still.csv");
  expect_refused("calibrate six-position" + s + s + s + s + s + s + " --output " + out,
                 {"cal.json: not written", "accepted range", "degenerate input"}, out);
  expect_refused("calibrate flip" + s + s + " --output " + out,
                 {"cal.json: not written", "acc_offset[2] = 9.81", "accepted range"}, out);
  // A temperature calibration on a recording whose temperature never changed (25 °C throughout).
  expect_refused("calibrate temperature" + s + " --output " + out,
                 {"still.csv", "the temperature changed by only 0.00 °C", "at least 2 °C"}, out);
  std::ofstream(dir_ / "cable.csv") << "zero_lsb,open_lsb,measured_mm\n100,455,10\n101,456,10\n";
  expect_refused("calibrate cable --input " + at("cable.csv") + " --r-cable 0 --output " + out,
                 {"--r-cable"}, out, 2);
}

}  // namespace
}  // namespace armtrack
