// The IMU CSV reader applies the input-range layer to every cell: gyro, accelerometer,
// magnetometer, temperature and cable values outside the physical limits are refused naming the
// file line and column; empty optional cells stay missing values.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "armtrack/core/error.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "testing.hpp"

namespace armtrack::io {
namespace {

std::string read_error(const std::string& text) {
  testing::TempDir dir;
  std::ofstream(dir / "in.csv") << text;
  try {
    read_imu_csv(dir / "in.csv");
  } catch (const InputError& e) {
    const std::string m = e.what();
    return m.substr(m.find("in.csv"));
  }
  return "";
}

constexpr const char* kHeader = "t,gx,gy,gz,ax,ay,az,mx,my,mz,temp,cable_mm\n";
constexpr const char* kRow0 = "0,0,0,0,0,0,9.81,20,0,-40,25,3\n";

TEST(ImuCsvRanges, PhysicalValuesAndEmptyOptionalCellsAreRead) {
  testing::TempDir dir;
  std::ofstream(dir / "in.csv") << kHeader << kRow0 << "0.01,99,-99,0,1999,0,9.81,,,,,\n";
  const ImuRecording rec = read_imu_csv(dir / "in.csv");
  ASSERT_EQ(rec.samples.size(), 2u);
  EXPECT_TRUE(std::isnan(rec.samples[1].temp_c));
  EXPECT_TRUE(std::isnan(rec.samples[1].mag.x()));
}

TEST(ImuCsvRanges, EachColumnHasItsLimit) {
  const std::string h = std::string(kHeader) + kRow0;
  EXPECT_EQ(read_error(h + "0.01,1e10,0,0,0,0,9.81,20,0,-40,25,3\n"),
            "in.csv:3: column 'gx' = 1e+10 is outside the accepted range [-100, 100] rad/s");
  EXPECT_EQ(read_error(h + "0.01,0,0,1e308,0,0,9.81,20,0,-40,25,3\n").substr(0, 27),
            "in.csv:3: column 'gz' = 1e+");
  EXPECT_NE(read_error(h + "0.01,0,0,0,0,0,2001,20,0,-40,25,3\n").find("column 'az'"),
            std::string::npos);
  EXPECT_NE(read_error(h + "0.01,0,0,0,0,0,9.81,1e20,0,-40,25,3\n").find("column 'mx'"),
            std::string::npos);
  EXPECT_NE(read_error(h + "0.01,0,0,0,0,0,9.81,20,0,-40,-61,3\n").find("[-60, 150] °C"),
            std::string::npos);
  EXPECT_NE(read_error(h + "0.01,0,0,0,0,0,9.81,20,0,-40,25,inf\n").find("column 'cable_mm'"),
            std::string::npos);
  EXPECT_NE(read_error(h + "nan,0,0,0,0,0,9.81,20,0,-40,25,3\n").find("not a finite"),
            std::string::npos);
}

}  // namespace
}  // namespace armtrack::io
