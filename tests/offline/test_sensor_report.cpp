#include "armtrack/offline/sensor_report.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "armtrack/core/error.hpp"
#include "testing.hpp"

namespace armtrack::offline {
namespace {

void write_still_csv(const std::filesystem::path& path, int n, bool temp) {
  std::ofstream f(path);
  f << "t,gx,gy,gz,ax,ay,az" << (temp ? ",temp" : "") << "\n";
  for (int i = 0; i < n; ++i) {
    const double e = ((i * 7919) % 13 - 6) * 1e-4;
    f << i * 0.01 << "," << e << "," << -e << "," << 2 * e << "," << e << ",0," << 9.81 + e;
    if (temp) f << "," << 20 + i * 0.01;
    f << "\n";
  }
}

TEST(SensorReport, TemperatureSectionsOnlyWithATempColumn) {
  testing::TempDir dir;
  write_still_csv(dir / "with.csv", 400, true);
  write_still_csv(dir / "without.csv", 400, false);
  auto page = [](const std::filesystem::path& p) {
    std::ostringstream s;
    s << std::ifstream(p).rdbuf();
    return s.str();
  };
  std::size_t last_done = 0, last_total = 1;
  write_sensor_report({(dir / "with.csv").string(), (dir / "with.html").string(), 0.0},
                      [&](std::size_t d, std::size_t t) { last_done = d, last_total = t; });
  EXPECT_EQ(last_done, last_total);
  EXPECT_NE(page(dir / "with.html").find("Temperature drift"), std::string::npos);
  write_sensor_report({(dir / "without.csv").string(), (dir / "without.html").string(), 0.0});
  const std::string without = page(dir / "without.html");
  EXPECT_EQ(without.find("Temperature drift"), std::string::npos);
  EXPECT_NE(without.find("Allan deviation"), std::string::npos);
}

TEST(SensorReport, NeedsAHundredSamples) {
  testing::TempDir dir;
  write_still_csv(dir / "short.csv", 50, true);
  EXPECT_THROW(
      write_sensor_report({(dir / "short.csv").string(), (dir / "r.html").string(), 0.0}),
      InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "r.html"));
}

}  // namespace
}  // namespace armtrack::offline
