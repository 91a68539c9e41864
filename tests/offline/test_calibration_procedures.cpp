#include "armtrack/offline/calibration_procedures.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "armtrack/core/error.hpp"
#include "testing.hpp"

namespace armtrack::offline {
namespace {

TEST(CalibrationProcedures, PowerUpGyroBiasKeepsTheUpdatedFilesDeviceAndNamesTheSource) {
  testing::TempDir dir;
  {
    std::ofstream f(dir / "still.csv");
    f << "t,gx,gy,gz,ax,ay,az\n";
    for (int i = 0; i < 400; ++i) f << i * 0.01 << ",0.01,-0.02,0.03,0,0,9.81\n";
  }
  calib::Calibration old;
  old.device_id = "ua-7";
  old.acc_offset = Eigen::Vector3d(0.1, 0, 0);
  calib::save(dir / "old.json", old);
  std::vector<std::string> lines;
  const calib::Calibration c = gyro_bias_calibration(
      {{(dir / "still.csv").string()}, (dir / "old.json").string(), "unknown"}, 200,
      [&](const std::string& l) { lines.push_back(l); });
  EXPECT_NEAR(c.gyro_bias.x(), 0.01, 1e-12);
  EXPECT_NEAR(c.gyro_bias.z(), 0.03, 1e-12);
  EXPECT_EQ(c.acc_offset, old.acc_offset);
  EXPECT_EQ(c.device_id, "ua-7");
  EXPECT_EQ(c.sources, (std::vector<std::string>{"still.csv"}));
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "gyro bias (rad/s): 0.01 -0.02 0.03 from 200 still samples");
}

TEST(CalibrationProcedures, CableScaleFromTheStepsAndOneLinePerReading) {
  testing::TempDir dir;
  std::ofstream(dir / "cable.csv") << "step_lsb,zero_lsb,open_lsb,measured_mm\n"
                                      "35,100,500,11.2\n36,102,620,14.6\n";
  std::vector<std::string> lines;
  const calib::Calibration c =
      cable_calibration({{(dir / "cable.csv").string()}, "", "cab-1"}, {},
                        [&](const std::string& l) { lines.push_back(l); });
  EXPECT_DOUBLE_EQ(c.cable_lsb_per_mm, 35.5);
  EXPECT_DOUBLE_EQ(c.cable_zero_lsb, 101.0);
  EXPECT_EQ(c.device_id, "cab-1");
  ASSERT_EQ(lines.size(), 4u);  // median step, header, two readings
  EXPECT_EQ(lines[0].rfind("median step: 35.5 LSB/mm", 0), 0u);
}

TEST(CalibrationProcedures, CableWithoutAScaleIsAUsageError) {
  testing::TempDir dir;
  std::ofstream(dir / "cable.csv") << "zero_lsb,open_lsb,measured_mm\n100,500,11.2\n";
  EXPECT_THROW(cable_calibration({{(dir / "cable.csv").string()}, "", "unknown"}, {}),
               UsageError);
}

}  // namespace
}  // namespace armtrack::offline
