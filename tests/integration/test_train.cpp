// `armtrack simulate --scenario training-session` and `armtrack train` end to end: the files of a
// simulated training session, its truth trials with the deliberate failures, re-scoring it from
// imu.csv (same successes as on the true poses), and the errors for bad plans and inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/offline/rescore.hpp"
#include "armtrack/train/plan.hpp"
#include "armtrack/train/trial_result.hpp"
#include "testing.hpp"

namespace armtrack {
namespace {

using testing::run_armtrack;
using testing::TempDir;
namespace fs = std::filesystem;

constexpr std::uint64_t kSeed = 11;

/// A trials CSV as rows of named text cells.
struct TrialsCsv {
  std::string header;
  std::vector<std::map<std::string, std::string>> rows;
};

TrialsCsv read_trials(const fs::path& path) {
  std::ifstream in(path);
  TrialsCsv out;
  std::getline(in, out.header);
  std::vector<std::string> names;
  std::stringstream hs(out.header);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  for (std::string line; std::getline(in, line);) {
    std::map<std::string, std::string> row;
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string c; std::getline(ls, c, ',') && i < names.size(); ++i) row[names[i]] = c;
    out.rows.push_back(std::move(row));
  }
  return out;
}

std::size_t lines(const std::string& s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

/// One simulated session for the whole suite (it takes a few seconds).
class TrainCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    const auto r = run_armtrack("simulate --scenario training-session --seed " +
                                std::to_string(kSeed) + " --output " + dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static fs::path at(const std::string& name) { return *dir_ / name; }
  static std::string train_args(const fs::path& plan, const fs::path& output) {
    return "train --input " + at("imu.csv").string() + " --config " + at("arm.json").string() +
           " --plan " + plan.string() + " --output " + output.string();
  }
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> TrainCommand::dir_;

TEST_F(TrainCommand, SimulateWritesTheSessionAndItsTruthTrials) {
  for (const char* f : {"imu.csv", "arm.json", "plan.json", "truth.csv", "truth_trials.csv",
                        "truth.json", "profile.json", "device.bin"})
    EXPECT_TRUE(fs::exists(at(f))) << f;
  const io::CsvTable imu = io::read_csv(at("imu.csv"));
  for (const char* c : {"t", "upper_arm.gx", "upper_arm.az", "forearm.gx", "forearm.temp",
                        "cable_mm"})
    EXPECT_TRUE(imu.find(c)) << c;
  const io::CsvTable truth = io::read_csv(at("truth.csv"));
  EXPECT_EQ(truth.rows(), imu.rows());
  for (const char* c : {"hook_x", "hook_open_mm", "shoulder_elevation", "elbow_flexion"})
    EXPECT_TRUE(truth.find(c)) << c;
  // The plan is the default plan; arm.json records the engine's seed for re-scoring.
  EXPECT_EQ(train::read_plan(at("plan.json")), train::default_plan());
  const offline::TrainingSection section =
      offline::parse_training_section(read_text_file(at("arm.json")));
  EXPECT_EQ(section.seed, kSeed);
  EXPECT_EQ(section.mode, train::WorkspaceMode::kFreeSpace);
  EXPECT_NO_THROW(arm::read_arm_config(at("arm.json")));

  const TrialsCsv trials = read_trials(at("truth_trials.csv"));
  EXPECT_EQ(trials.header, train::trial_csv_header());
  ASSERT_EQ(trials.rows.size(), 18u);  // default plan: 6 + 4 + 4 + 1 + 3
  std::map<std::string, int> failures;
  for (const auto& r : trials.rows) {
    if (r.at("success") == "1") continue;
    failures[r.at("exercise") + ":" + r.at("outcome")]++;
    if (r.at("exercise") == "open_to_width") {
      EXPECT_LT(std::stod(r.at("aperture_error_mm")), -10.0);  // far too narrow
    }
  }
  const std::map<std::string, int> deliberate = {
      {"reach:timeout", 1}, {"open_to_width:timeout", 1}, {"grasp_and_place:drop", 1}};
  EXPECT_EQ(failures, deliberate);
}

TEST_F(TrainCommand, RescoringTheRecordingAgreesWithTheTruthTrials) {
  TempDir out;
  const auto r = run_armtrack(train_args(at("plan.json"), out / "trials.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("seed 11; 18 trials (15 successes)"), std::string::npos) << r.output;
  const TrialsCsv truth = read_trials(at("truth_trials.csv"));
  const TrialsCsv tracked = read_trials(out / "trials.csv");
  EXPECT_EQ(tracked.header, truth.header);
  ASSERT_EQ(tracked.rows.size(), truth.rows.size());
  for (std::size_t i = 0; i < truth.rows.size(); ++i) {
    SCOPED_TRACE("trial " + std::to_string(i + 1));
    for (const char* c : {"exercise", "level", "success", "outcome", "movement", "trial"})
      EXPECT_EQ(tracked.rows[i].at(c), truth.rows[i].at(c)) << c;
    EXPECT_NEAR(std::stod(tracked.rows[i].at("start_s")), std::stod(truth.rows[i].at("start_s")),
                0.1);
  }
}

TEST_F(TrainCommand, BadPlansAreOneLineErrorsAndWriteNothing) {
  TempDir work;
  const std::map<std::string, std::pair<std::string, std::string>> plans = {
      {"unknown", {R"({"exercises": [{"exercise": "juggle", "level": 1, "repetitions": 1}]})",
                   "exercises[0].exercise: unknown exercise \"juggle\""}},
      {"negative",
       {R"({"exercises": [{"exercise": "grasp_and_place", "level": 1, "repetitions": 2,
            "width_mm": -3}]})",
        "exercises[0].width_mm: must be > 0"}},
      {"level", {R"({"exercises": [{"exercise": "reach", "level": 6, "repetitions": 1}]})",
                 "exercises[0].level: must be in 1..5 (got 6)"}},
      {"malformed", {R"({"exercises": [{"exercise": "reach", )", "not valid JSON"}},
  };
  for (const auto& [name, plan] : plans) {
    SCOPED_TRACE(name);
    const fs::path file = work / (name + ".json");
    std::ofstream(file) << plan.first;
    const auto r = run_armtrack(train_args(file, work / "trials.csv"));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(lines(r.output), 1u) << r.output;
    EXPECT_NE(r.output.find("armtrack train: " + file.string() + ": "), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find(plan.second), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(work / "trials.csv"));
  }
}

TEST_F(TrainCommand, BadConfigInputAndUsage) {
  TempDir work;
  std::ofstream(work / "arm.json") << R"({"segments": {"upper_arm": {"length_m": 0.3}}})";
  std::ofstream(work / "one_imu.csv") << "t,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,9.8\n0.01,0,0,0,0,0,9.8\n";
  const std::string plan = at("plan.json").string();
  const std::string out = (work / "trials.csv").string();
  const std::string cases[] = {
      "train --input " + at("imu.csv").string() + " --config " + (work / "arm.json").string() +
          " --plan " + plan + " --output " + out,
      "train --input " + (work / "missing.csv").string() + " --config " +
          at("arm.json").string() + " --plan " + plan + " --output " + out,
      "train --input " + (work / "one_imu.csv").string() + " --config " +
          at("arm.json").string() + " --plan " + plan + " --output " + out,
  };
  for (const std::string& args : cases) {
    const auto r = run_armtrack(args);
    EXPECT_EQ(r.exit_code, 1) << args << ": " << r.output;
    EXPECT_EQ(lines(r.output), 1u) << r.output;
  }
  const auto usage = run_armtrack("train --input " + at("imu.csv").string() + " --output " + out);
  EXPECT_EQ(usage.exit_code, 2) << usage.output;
  EXPECT_FALSE(fs::exists(out));
  // The session lasts as long as the plan: a length is refused, not silently ignored.
  const auto seconds = run_armtrack("simulate --scenario training-session --seconds 30 --output " +
                                    (work / "sim").string());
  EXPECT_EQ(seconds.exit_code, 2) << seconds.output;
  EXPECT_FALSE(fs::exists(work / "sim" / "imu.csv"));
  const auto help = run_armtrack("train --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--plan"), std::string::npos);
  EXPECT_NE(help.output.find("training.seed"), std::string::npos);
}


/// The one-IMU board: `training-session-table` (forearm IMU alone, elbow on the pivot).
class TrainTableTop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    const auto r = run_armtrack("simulate --scenario training-session-table --seed " +
                                std::to_string(kTableSeed) + " --output " + dir_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static fs::path at(const std::string& name) { return *dir_ / name; }
  static constexpr std::uint64_t kTableSeed = 12;
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> TrainTableTop::dir_;

TEST_F(TrainTableTop, SimulateWritesAOneImuSessionWithTheDeliberateFailures) {
  for (const char* f : {"imu.csv", "arm.json", "plan.json", "truth.csv", "truth_trials.csv"})
    EXPECT_TRUE(fs::exists(at(f))) << f;
  const io::CsvTable imu = io::read_csv(at("imu.csv"));
  EXPECT_EQ(io::imu_segments(imu), std::vector<std::string>{"forearm"});
  EXPECT_TRUE(imu.find("cable_mm"));
  EXPECT_EQ(io::read_csv(at("truth.csv")).rows(), imu.rows());
  const arm::ArmConfig config = arm::read_arm_config(at("arm.json"));
  EXPECT_FALSE(config.upper_arm_imu);
  EXPECT_EQ(config.start, "table-top");
  EXPECT_TRUE(config.elbow_pivot_m);
  const offline::TrainingSection section =
      offline::parse_training_section(read_text_file(at("arm.json")));
  EXPECT_EQ(section.mode, train::WorkspaceMode::kTableTop);
  EXPECT_EQ(train::read_plan(at("plan.json")), train::default_plan());

  const TrialsCsv trials = read_trials(at("truth_trials.csv"));
  ASSERT_EQ(trials.rows.size(), 18u);
  std::map<std::string, int> failures;
  for (const auto& r : trials.rows) {
    if (r.at("exercise") == "range_of_motion") {
      EXPECT_EQ(r.at("movement"), "elbow_flexion");
    }
    if (r.at("success") == "1") continue;
    failures[r.at("exercise") + ":" + r.at("outcome")]++;
  }
  const std::map<std::string, int> deliberate = {
      {"reach:timeout", 1}, {"open_to_width:timeout", 1}, {"grasp_and_place:drop", 1}};
  EXPECT_EQ(failures, deliberate);
}

TEST_F(TrainTableTop, RescoringInTableTopModeAgreesWithTheTruthTrials) {
  TempDir out;
  const auto r = run_armtrack("train --input " + at("imu.csv").string() + " --config " +
                              at("arm.json").string() + " --plan " + at("plan.json").string() +
                              " --output " + (out / "trials.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("table_top"), std::string::npos) << r.output;
  const TrialsCsv truth = read_trials(at("truth_trials.csv"));
  const TrialsCsv tracked = read_trials(out / "trials.csv");
  ASSERT_EQ(tracked.rows.size(), truth.rows.size());
  for (std::size_t i = 0; i < truth.rows.size(); ++i) {
    SCOPED_TRACE("trial " + std::to_string(i + 1));
    for (const char* c : {"exercise", "level", "success", "outcome", "movement", "trial"})
      EXPECT_EQ(tracked.rows[i].at(c), truth.rows[i].at(c)) << c;
    EXPECT_NEAR(std::stod(tracked.rows[i].at("movement_time_s")),
                std::stod(truth.rows[i].at("movement_time_s")), 0.1);
  }
}

TEST_F(TrainTableTop, ArmCommandTracksTheForearmAloneAndTheModesDoNotMix) {
  TempDir work;
  const auto r = run_armtrack("arm --input " + at("imu.csv").string() + " --config " +
                              at("arm.json").string() + " --output " +
                              (work / "pose.csv").string() + " --joints");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("table-top mode"), std::string::npos) << r.output;
  const io::CsvTable pose = io::read_csv(work / "pose.csv");
  const io::CsvTable truth = io::read_csv(at("truth.csv"));
  const std::size_t calibrated = *pose.find("calibrated");
  double sum = 0.0, n = 0.0;
  for (std::size_t i = 0; i < pose.rows(); ++i) {
    if (pose.at(i, calibrated) != 1.0) continue;
    for (const char* c : {"elbow_x", "elbow_y", "elbow_z"})
      EXPECT_NEAR(pose.at(i, *pose.find(c)), truth.at(i, *truth.find(c)), 1e-3) << c;
    double d2 = 0.0;
    for (const char* c : {"hook_x", "hook_y", "hook_z"})
      d2 += std::pow(pose.at(i, *pose.find(c)) - truth.at(i, *truth.find(c)), 2);
    sum += d2;
    n += 1;
  }
  ASSERT_GT(n, 1000);
  EXPECT_LT(std::sqrt(sum / n), 0.01);  // hook tip RMS below 1 cm

  // A one-IMU recording with a two-IMU arm.json, and the other way round: one line each.
  TempDir two;
  ASSERT_EQ(run_armtrack("simulate --scenario rehab-session --seconds 40 --output " +
                         two.path().string())
                .exit_code,
            0);
  const std::string cases[] = {
      "arm --input " + at("imu.csv").string() + " --config " + (two / "arm.json").string() +
          " --output " + (work / "x.csv").string(),
      "arm --input " + (two / "imu.csv").string() + " --config " + at("arm.json").string() +
          " --output " + (work / "x.csv").string(),
      "train --input " + at("imu.csv").string() + " --config " + (two / "arm.json").string() +
          " --plan " + at("plan.json").string() + " --output " + (work / "x.csv").string(),
  };
  for (const std::string& args : cases) {
    const auto e = run_armtrack(args);
    EXPECT_EQ(e.exit_code, 1) << args << ": " << e.output;
    // One error line (`armtrack arm` says which file it reads first).
    const std::size_t at = e.output.find("armtrack ");
    ASSERT_NE(at, std::string::npos) << e.output;
    EXPECT_EQ(lines(e.output.substr(at)), 1u) << e.output;
    EXPECT_NE(e.output.find("arm.json"), std::string::npos) << e.output;
    EXPECT_FALSE(fs::exists(work / "x.csv"));
  }
}

}  // namespace
}  // namespace armtrack
