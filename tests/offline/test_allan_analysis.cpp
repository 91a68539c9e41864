#include "armtrack/offline/allan_analysis.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "testing.hpp"

namespace armtrack::offline {
namespace {

TEST(AllanAnalysis, DataColumnSkipsCommentsAndNamesABadLine) {
  testing::TempDir dir;
  std::ofstream(dir / "ok.txt") << "# phase\n1\n\n 2\n3.5\n";
  EXPECT_EQ(read_data_column((dir / "ok.txt").string()), (std::vector<double>{1, 2, 3.5}));
  std::ofstream(dir / "bad.txt") << "1\n2\n3 4\n";
  try {
    read_data_column((dir / "bad.txt").string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:3: expected one number, got '3 4'"),
              std::string::npos);
  }
  std::ofstream(dir / "short.txt") << "1\n2\n";
  EXPECT_THROW(read_data_column((dir / "short.txt").string()), InputError);
}

TEST(AllanAnalysis, ColumnUsesTheChosenFactorsAndWritesOneRowEach) {
  testing::TempDir dir;
  ColumnAllanRun run;
  run.input = (testing::test_data() / "allan" / "PHASE.DAT").string();
  run.output = (dir / "out.csv").string();
  run.options.dev = noise::DevType::adev;
  run.options.data = noise::DataType::phase;
  run.options.rate_hz = 1.0;
  std::size_t offered = 0;
  run.factors = [&](std::size_t max_af) {
    offered = max_af;
    return std::vector<std::size_t>{1, 2, 4};
  };
  const auto pts = allan_of_column(run);
  EXPECT_GT(offered, 4u);
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[2].m, 4u);
  const io::CsvTable t = io::read_csv(run.output);
  EXPECT_EQ(t.rows(), 3u);
  EXPECT_DOUBLE_EQ(t.at(1, *t.find("dev")), pts[1].dev);
}

TEST(AllanAnalysis, ImuAxesTakeTheFilesRateUnlessGiven) {
  testing::TempDir dir;
  {
    std::ofstream f(dir / "imu.csv");
    f << "t,gx,gy,gz,ax,ay,az\n";
    for (int i = 0; i < 20; ++i) f << i * 0.02 << ",0,0," << i << ",0,0,9.81\n";
  }
  double rate = 0;
  const auto axes = imu_axes((dir / "imu.csv").string(), rate);
  EXPECT_NEAR(rate, 50.0, 1e-9);
  ASSERT_EQ(axes.size(), 6u);
  EXPECT_EQ(axes[2].name, "gz");
  EXPECT_DOUBLE_EQ(axes[2].samples[19], 19.0);
  EXPECT_EQ(axes[5].unit, "m/s^2");
  rate = 10;
  imu_axes((dir / "imu.csv").string(), rate);
  EXPECT_DOUBLE_EQ(rate, 10.0);
}

}  // namespace
}  // namespace armtrack::offline
