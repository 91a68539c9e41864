// `armtrack simulate --cable-model`: the foreign cable sensor through the emulated board, and the
// hook opening estimated from it against the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "armtrack/arm/hook_opening.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/simulate/run_scenario.hpp"
#include "testing.hpp"

namespace {

using namespace armtrack;

std::vector<double> column(const io::CsvTable& t, const std::string& name) {
  const auto c = t.find(name);
  EXPECT_TRUE(c.has_value()) << name;
  std::vector<double> out;
  for (std::size_t r = 0; c && r < t.rows(); ++r) out.push_back(t.values[r * t.columns.size() + *c]);
  return out;
}

simulate::ScenarioRun run_of(const std::filesystem::path& dir, const std::string& cable) {
  simulate::ScenarioRun run;
  run.scenario = "rehab-session";
  run.seconds = 40.0;
  run.seed = 4;
  run.cable_model = cable;
  run.output = dir;
  return run;
}

TEST(SimulateCableModel, ForeignSensorReplacesTheCs109avAndTheHookOpeningFollowsTheTruth) {
  armtrack::testing::TempDir own, foreign;
  const auto r1 = simulate::run_scenario(run_of(own.path(), "cs109av"));
  const auto r2 = simulate::run_scenario(run_of(foreign.path(), "foreign"));
  ASSERT_EQ(r1.rows, r2.rows);
  const io::CsvTable a = io::read_csv(own / "imu.csv"), b = io::read_csv(foreign / "imu.csv");
  const std::vector<double> ca = column(a, "cable_mm"), cb = column(b, "cable_mm");
  const io::CsvTable truth = io::read_csv(foreign / "truth.csv");
  const std::vector<double> hook = column(truth, "hook_open_mm");
  ASSERT_EQ(cb.size(), hook.size());
  double differ = 0, sum = 0;
  arm::HookOpening h({}, r2.rate_hz);
  for (std::size_t k = 0; k < cb.size(); ++k) {
    ASSERT_TRUE(std::isfinite(cb[k]));
    differ = std::max(differ, std::abs(ca[k] - cb[k]));
    sum += std::pow(h.update(cb[k]) - hook[k], 2);
  }
  EXPECT_GT(differ, 5.0);  // another sensor: another rest point on another stroke
  EXPECT_LT(std::sqrt(sum / static_cast<double>(cb.size())), 0.8);
  EXPECT_NE(h.direction(), 0);
}

TEST(SimulateCableModel, AnUnknownModelIsAUsageError) {
  armtrack::testing::TempDir dir;
  try {
    simulate::run_scenario(run_of(dir.path(), "lvdt"));
    ADD_FAILURE() << "accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--cable-model must be cs109av or foreign"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
