// The input-range layer's check: finite values inside the limits pass, anything else is one
// InputError naming where, what, the value and the accepted range.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "armtrack/core/error.hpp"
#include "armtrack/core/physical_ranges.hpp"

namespace armtrack::ranges {
namespace {

std::string message(double v, const Range& r) {
  try {
    check(v, r, "f.csv:7", "column 'gx'");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PhysicalRanges, InsideAndOnTheLimitsPass) {
  EXPECT_NO_THROW(check(0.0, kGyroRadS, "x", "gx"));
  EXPECT_NO_THROW(check(100.0, kGyroRadS, "x", "gx"));
  EXPECT_NO_THROW(check(-2000.0, kAccelMS2, "x", "ax"));
  EXPECT_NO_THROW(check(Eigen::Vector3d(0.04, 0, -0.2), kSensorPositionM, "x", "p"));
  EXPECT_TRUE(in_range(25.0, kTemperatureC));
}

TEST(PhysicalRanges, HugeAndNonFiniteValuesAreRefusedWithOneLine) {
  EXPECT_EQ(message(1e10, kGyroRadS),
            "f.csv:7: column 'gx' = 1e+10 is outside the accepted range [-100, 100] rad/s");
  EXPECT_NE(message(1e308, kGyroRadS).find("1e+308"), std::string::npos);
  EXPECT_NE(message(std::nan(""), kGyroRadS).find("nan"), std::string::npos);
  EXPECT_NE(message(-INFINITY, kAccelMS2).find("-inf"), std::string::npos);
  EXPECT_NE(message(151.0, kTemperatureC).find("[-60, 150] °C"), std::string::npos);
  EXPECT_FALSE(in_range(std::numeric_limits<double>::max(), kMagUT));
}

TEST(PhysicalRanges, VectorsNameTheComponent) {
  try {
    check(Eigen::Vector3d(0.04, 0, 1e308), kSensorPositionM, "arm.json", "sensor_position_m");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "arm.json: sensor_position_m[2] = 1e+308 is outside the accepted range [-2, 2] m");
  }
}

TEST(PhysicalRanges, LimitsAreOrderedAndUnitless) {
  for (const Range& r : {kGyroRadS, kAccelMS2, kMagUT, kTemperatureC, kCableMm, kSensorPositionM,
                         kGyroBiasRadS, kAccOffsetMS2, kAccMatrixDiagonal, kAccMatrixOffDiagonal,
                         kGyroTempCoeff, kAccTempCoeff, kCableLsbPerMm, kCableZeroLsb,
                         kHookPerCable})
    EXPECT_LT(r.lo, r.hi);
  EXPECT_EQ(range_text(kAccMatrixDiagonal), "[0.5, 2]");
}

}  // namespace
}  // namespace armtrack::ranges
