// Calibration files and estimates pass the input-range layer: a loaded file with an impossible
// value is refused naming the key, and save() writes no file for an estimate from degenerate input.
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/calib/calibration_file.hpp"
#include "armtrack/core/error.hpp"
#include "testing.hpp"

namespace armtrack::calib {
namespace {

std::string load_error(const std::string& text) {
  try {
    from_json(text, "cal.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrationRanges, ADefaultAndATypicalFileLoad) {
  EXPECT_NO_THROW(from_json("{}", "cal.json"));
  Calibration c;
  c.gyro_bias = {0.02, -0.03, 0.05};
  c.acc_offset = {0.3, -0.2, 0.4};
  c.acc_matrix(0, 1) = 0.01;
  c.gyro_temp_coeff = {1e-4, -2e-4, 3e-5};
  EXPECT_NO_THROW(from_json(to_json(c), "cal.json"));
}

TEST(CalibrationRanges, ImpossibleValuesAreRefusedWhenLoaded) {
  EXPECT_EQ(load_error(R"({"gyro_temp_coeff": [3.9e303, 0, 0]})"),
            "cal.json: gyro_temp_coeff[0] = 3.9e+303 is outside the accepted range [-0.01, 0.01] "
            "rad/s/°C");
  EXPECT_NE(load_error(R"({"gyro_bias": [0, 5, 0]})").find("gyro_bias[1]"), std::string::npos);
  EXPECT_NE(load_error(R"({"acc_matrix": [[1,0,0],[0,0,0],[0,0,1]]})").find("acc_matrix[1][1]"),
            std::string::npos);
  EXPECT_NE(load_error(R"({"hook": {"hook_per_cable": 1e300}})").find("hook.hook_per_cable"),
            std::string::npos);
  EXPECT_NE(load_error(R"({"cable": {"lsb_per_mm": 0}})").find("lsb_per_mm"), std::string::npos);
  EXPECT_NE(load_error(R"({"reference_temp_c": 1e9})").find("reference_temp_c"),
            std::string::npos);
}

TEST(CalibrationRanges, SaveWritesNoFileForANonPhysicalEstimate) {
  testing::TempDir dir;
  Calibration c;
  c.acc_matrix(2, 2) = std::nan("");  // six-position on six copies of one file
  try {
    save(dir / "cal.json", c);
    FAIL() << "written";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not written: estimate: acc_matrix[2][2] = nan"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "cal.json"));
  c.acc_matrix(2, 2) = 1.0;
  c.hook_per_cable = INFINITY;  // --r-cable 0
  EXPECT_THROW(save(dir / "cal.json", c), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "cal.json"));
}

}  // namespace
}  // namespace armtrack::calib
