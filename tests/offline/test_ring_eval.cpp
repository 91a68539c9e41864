#include "armtrack/offline/ring_eval.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>

#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "testing.hpp"

namespace armtrack::offline {
namespace {

constexpr double kImuRate = 40.0, kOmcRate = 30.0;

/// Segment k's orientation (segment → world) in a synthetic chain: seg1 turns slowly, each hinge
/// k (x, y, z as in the dataset's model) swings with its own frequency.
Quat chain_quat(int k, double t) {
  Quat q = quat_about_z(0.4 * std::sin(0.3 * t)) *
           quat_from_rotvec(Vec3(0.3 * std::sin(0.5 * t), 0.2, 0));
  const Vec3 axes[5] = {Vec3::Zero(), Vec3(0.2, 0.1, 0), Vec3::UnitX(), Vec3::UnitY(),
                        Vec3::UnitZ()};
  for (int i = 1; i <= k; ++i)
    q = q *
        quat_from_rotvec(axes[i] * (0.6 * std::sin((0.7 + 0.25 * i) * t) + (i == 1 ? 0.0 : 0.3)));
  return q.normalized();
}

/// A trial folder in the dataset's format (error-free IMUs, no kinematic acceleration); optical
/// frames are the segments' frames turned by a constant per segment (the optical markers' frame).
/// `omc_offset`: optical clock − IMU clock, s (optical frame i shows the instant i / 30 − offset).
void write_trial(const std::filesystem::path& dir, double seconds, double omc_offset = 0.0) {
  std::filesystem::create_directories(dir);
  for (const char* name : {"imu_rigid.csv", "imu_nonrigid.csv"}) {
    std::ofstream f(dir / name);
    f.precision(17);
    f << "# sampling frequency: 40\n# units are seconds/meters/radians/a.u.\n";
    for (int k = 1; k <= 5; ++k) {
      for (const char* q : {"acc", "gyr", "mag"})
        for (const char* a : {"x", "y", "z"})
          f << (k == 1 && std::string(q) == "acc" && std::string(a) == "x" ? "" : ",") << "seg" << k
            << "_" << q << "_" << a;
    }
    f << "\n";
    const double h = 1e-4;
    for (int i = 0; i < static_cast<int>(seconds * kImuRate); ++i) {
      const double t = i / kImuRate;
      for (int k = 0; k < 5; ++k) {
        const Quat q = chain_quat(k, t);
        const Vec3 w =
            rotvec_from_quat(chain_quat(k, t - h).conjugate() * chain_quat(k, t + h)) / (2 * h);
        const Vec3 a = q.conjugate() * Vec3(0, 0, 9.81);
        f << (k == 0 ? "" : ",") << a.x() << "," << a.y() << "," << a.z() << "," << w.x() << ","
          << w.y() << "," << w.z() << ",0,0,0";
      }
      f << "\n";
    }
  }
  std::ofstream f(dir / "omc.csv");
  f << "# sampling frequency: 30\n# units are seconds/meters/radians/a.u.\n";
  for (int k = 1; k <= 5; ++k)
    for (const char* c : {"w", "x", "y", "z"})
      f << (k == 1 && *c == 'w' ? "" : ",") << "seg" << k << "_quat_" << c;
  f << "\n";
  for (int i = 0; i < static_cast<int>(seconds * kOmcRate); ++i) {
    for (int k = 0; k < 5; ++k) {
      const Quat q =
          chain_quat(k, i / kOmcRate - omc_offset) * quat_from_rotvec(Vec3(0.1 * k, -0.2, 0.3));
      if (k == 2 && i % 7 == 3) {
        f << (k == 0 ? "" : ",") << ",,,";  // occluded
      } else {
        f.precision(17);
        f << (k == 0 ? "" : ",") << q.w() << "," << q.x() << "," << q.y() << "," << q.z();
      }
    }
    f << "\n";
  }
}

TEST(RingEval, ReadsTheDatasetFormat) {
  testing::TempDir tmp;
  write_trial(tmp / "trial1", 5.0);
  const auto dirs = io::ring_trial_dirs(tmp.path());
  ASSERT_EQ(dirs.size(), 1u);
  const io::RingTrial t = io::read_ring_trial(dirs[0]);
  EXPECT_EQ(t.name, "trial1");
  EXPECT_DOUBLE_EQ(t.rigid.rate_hz, 40.0);
  EXPECT_DOUBLE_EQ(t.omc_rate_hz, 30.0);
  EXPECT_EQ(t.rigid.size(), 200u);
  EXPECT_EQ(t.omc_quat[2].size(), 150u);
  EXPECT_TRUE(std::isnan(t.omc_quat[2][3].w()));  // an occluded frame reads as NaN
  EXPECT_NEAR(t.rigid.acc[0][0].norm(), 9.81, 1e-9);
}

TEST(RingEval, BadFoldersGiveOneLineErrors) {
  testing::TempDir tmp;
  EXPECT_THROW(io::ring_trial_dirs(tmp / "missing"), InputError);
  EXPECT_THROW(io::ring_trial_dirs(tmp.path()), InputError);  // no trial folders
  write_trial(tmp / "t", 2.0);
  std::ofstream(tmp / "t" / "omc.csv") << "seg1_quat_w\n1\n";  // no frequency line
  try {
    io::read_ring_trial(tmp / "t");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sampling frequency"), std::string::npos) << e.what();
  }
}

TEST(RingEval, ScoreIsZeroForTheTruthInAnySegmentFrames) {
  testing::TempDir tmp;
  write_trial(tmp / "trial1", 30.0);
  const io::RingTrial trial = io::read_ring_trial(tmp / "trial1");
  for (const RingPair& pair : ring_pairs()) {
    std::vector<Quat> u, f;
    for (std::size_t i = 0; i < trial.rigid.size(); ++i) {
      const double t = static_cast<double>(i) / kImuRate;
      // Another frame on each side (a constant per segment) and another world.
      const Quat world = quat_about_z(1.0);
      u.push_back(world * chain_quat(pair.upper, t) * quat_from_rotvec(Vec3(0.5, 0, 0.2)));
      f.push_back(world * chain_quat(pair.fore, t) * quat_from_rotvec(Vec3(0, -0.7, 0.1)));
    }
    const RingScore s = score_relative(u, f, kImuRate, trial, pair, 10.0);
    EXPECT_LT(s.joint_rotation_rms, 2e-3) << pair.name();  // slerp between optical frames
    EXPECT_LT(s.hinge_rms, 2e-3) << pair.name();
  }
}

TEST(RingEval, ScoresAHingeScaleErrorAsItsShareOfTheMotion) {
  testing::TempDir tmp;
  write_trial(tmp / "trial1", 30.0);
  const io::RingTrial trial = io::read_ring_trial(tmp / "trial1");
  const RingPair pair = ring_pairs()[1];  // seg3–seg4, hinge about y
  // The tracked hinge angle 10 % larger than the truth, relative to its value at t0.
  const double t0 = 10.0;
  const auto hinge = [](double t) { return 0.6 * std::sin((0.7 + 0.25 * 3) * t) + 0.3; };
  std::vector<Quat> u, f;
  double sum_err2 = 0, sum_d = 0, sum_d2 = 0;
  int n = 0;
  for (std::size_t i = 0; i < trial.rigid.size(); ++i) {
    const double t = static_cast<double>(i) / kImuRate;
    const double d = t >= t0 ? hinge(t) - hinge(t0) : 0.0;
    u.push_back(chain_quat(2, t));
    f.push_back(chain_quat(2, t) * quat_from_rotvec(Vec3::UnitY() * (hinge(t0) + 1.1 * d)));
    if (t >= t0) {
      sum_err2 += std::pow(0.1 * d, 2);
      sum_d += d;
      sum_d2 += d * d;
      ++n;
    }
  }
  const RingScore s = score_relative(u, f, kImuRate, trial, pair, t0);
  EXPECT_NEAR(s.joint_rotation_rms, std::sqrt(sum_err2 / n), 2e-3);
  const double sd = std::sqrt(sum_d2 / n - std::pow(sum_d / n, 2));
  EXPECT_NEAR(s.hinge_rms, 0.1 * sd, 2e-3);
}

TEST(RingEval, MeasuresTheClockOffsetOfTheOpticalFrames) {
  // The gyro samples are the rates at their instants; integrated forward, each covers the
  // interval after it, so the measured offset carries up to half a sample period (12.5 ms).
  for (const double offset : {0.0, 0.06, -0.1}) {
    testing::TempDir tmp;
    write_trial(tmp / "trial1", 20.0, offset);
    const io::RingTrial trial = io::read_ring_trial(tmp / "trial1");
    EXPECT_NEAR(ring_time_offset(trial.rigid, trial), offset, 0.0135) << offset;
  }
}

/// An evaluation of a 25-s synthetic trial written under `tmp`, with one baseline filter.
RingEvaluation synthetic_evaluation(const testing::TempDir& tmp) {
  write_trial(tmp / "trial1", 25.0);
  RingEvaluation eval;
  eval.dir = tmp.path();
  eval.filters = {"armtrack"};
  return eval;
}

TEST(RingEval, RunsEveryPairAndAttachmentWithTheBaselines) {
  testing::TempDir tmp;
  RingEvaluation eval = synthetic_evaluation(tmp);
  eval.convert_dir = tmp / "csv";
  const RingEvaluationResult res = evaluate_ring(eval);
  ASSERT_TRUE(res.completed);
  ASSERT_EQ(res.scores.size(), 12u);  // 3 pairs × 2 attachments × (1 filter + tracker)
  for (const RingScore& s : res.scores) {
    if (s.method != "armtrack-6d") continue;
    // Error-free sensors, but each filter has its own heading (set while it levels itself at the
    // start), which no joint model ties to the other's: an error of a few degrees.
    EXPECT_TRUE(std::isfinite(s.joint_rotation_rms)) << s.pair << " " << s.attachment;
    EXPECT_LT(units::rad_to_deg(s.joint_rotation_rms), 15.0) << s.pair << " " << s.attachment;
  }
  EXPECT_TRUE(std::filesystem::exists(tmp / "csv" / "trial1" / "seg3-seg4_rigid" / "imu.csv"));
  EXPECT_TRUE(std::filesystem::exists(tmp / "csv" / "trial1" / "seg3-seg4_rigid" / "arm.json"));
  EXPECT_THROW(
      [&] {
        RingEvaluation bad = eval;
        bad.filters = {"nope"};
        evaluate_ring(bad);
      }(),
      UsageError);
}

TEST(RingEval, SkipStartsLaterInTheTrialAndTheTruthFollows) {
  testing::TempDir tmp;
  RingEvaluation eval = synthetic_evaluation(tmp);
  eval.warmup_s = 5.0;
  const RingEvaluationResult whole = evaluate_ring(eval);
  ASSERT_TRUE(whole.completed);
  eval.skip_s = 8.0;
  const RingEvaluationResult later = evaluate_ring(eval);
  ASSERT_TRUE(later.completed);
  ASSERT_EQ(later.scores.size(), whole.scores.size());
  std::size_t scored = 0;
  for (std::size_t i = 0; i < later.scores.size(); ++i) {
    const RingScore& s = later.scores[i];
    if (s.method != "armtrack-6d") continue;
    ++scored;
    // Error-free sensors: aligned with the shifted truth the filters score near zero (against
    // the unshifted truth the motion itself would be the error); seg4-seg5's hinge is the
    // vertical, about which each filter keeps its own heading: left out. The clock offset is
    // reported unchanged.
    EXPECT_EQ(s.time_offset, whole.scores[i].time_offset);
    if (s.pair == "seg4-seg5") continue;
    EXPECT_LT(units::rad_to_deg(s.joint_rotation_rms), 3.0) << s.pair << " " << s.attachment;
  }
  EXPECT_GT(scored, 0u);  // the loop checked something
  eval.skip_s = 30.0;
  EXPECT_THROW(evaluate_ring(eval), InputError);
  eval.skip_s = -1.0;
  EXPECT_THROW(evaluate_ring(eval), UsageError);
}

TEST(RingEval, OnTheRealTrialsTheTrackerBeatsIndependentFilters) {
  // The full dataset is not part of the repository (docs/arm.md, 'Real recordings').
  const char* env = std::getenv("ARMTRACK_RING_DIR");
  const std::filesystem::path dir =
      env ? std::filesystem::path(env) : testing::fetched_data() / "ring";
  if (!std::filesystem::is_directory(dir))
    GTEST_SKIP() << "RING dataset not found at " << dir
                 << " (set ARMTRACK_RING_DIR to the folder holding its trial folders)";
  RingEvaluation eval;
  eval.dir = dir;
  eval.filters = {"armtrack"};
  const RingEvaluationResult res = evaluate_ring(eval);
  ASSERT_TRUE(res.completed);
  double tracker = 0, baseline = 0;
  int n = 0;
  for (const RingScore& s : res.scores) {
    if (s.method == "tracker") {
      EXPECT_TRUE(s.calibrated) << s.trial << " " << s.pair << " " << s.attachment;
      // Confident within 10 s of movement (the chain moves from the first second).
      EXPECT_LT(s.calibrated_t, 11.0) << s.trial << " " << s.pair << " " << s.attachment;
      tracker += s.joint_rotation_rms;
      ++n;
    } else {
      baseline += s.joint_rotation_rms;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_LT(units::rad_to_deg(tracker / n), units::rad_to_deg(baseline / n) - 3.0);
}

}  // namespace
}  // namespace armtrack::offline
