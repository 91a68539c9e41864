// The flexion-pronation free-motion start's pieces: the elbow axes fit in slices of bounded work
// (the same minima as at once, the true axes on a synthetic elbow), and the tracker on a
// simulated `rehab-free-motion` session: deterministic, the spread replay gives the same filter
// as the replay at once, and known accelerometer scale errors are estimated.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/elbow_axis_estimation.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/sim/imu_error_profile.hpp"
#include "armtrack/simulate/simulated_arm.hpp"

namespace armtrack::arm {
namespace {

/// A synthetic elbow: the upper arm turning about all three axes, the forearm flexing about the
/// upper arm's x and pronating about its own z; sensors mounted off the segment axes; the
/// forearm's "6-D filter" earth turned by `heading` about the vertical.
struct SyntheticElbow {
  Quat m1 = quat_from_rotvec(Vec3(0.3, -0.2, 0.5));  // sensor → segment
  Quat m2 = quat_from_rotvec(Vec3(-0.4, 0.25, 0.1));
  double heading = 1.1;
  Vec3 j1() const { return m1.conjugate() * Vec3::UnitX(); }  // flexion, sensor 1
  Vec3 j2() const { return m2.conjugate() * Vec3::UnitZ(); }  // pronation, sensor 2

  std::array<Quat, 2> sensors(double t) const {
    const Quat ua = quat_about_z(0.6 * std::sin(0.7 * t)) *
                    quat_from_rotvec(Vec3(0, 0.5 * std::sin(0.9 * t + 0.3), 0)) *
                    quat_from_rotvec(Vec3(0.3 * std::sin(1.3 * t), 0, 0));
    const Quat fa = ua * quat_from_rotvec(Vec3(0.8 + 0.6 * std::sin(1.7 * t), 0, 0)) *
                    quat_from_rotvec(Vec3(0, 0, 0.7 * std::sin(1.1 * t + 1.0)));
    return {(ua * m1).normalized(), (fa * m2).normalized()};
  }

  std::vector<ElbowFitSample> samples(int n, double dt) const {
    std::vector<ElbowFitSample> out;
    constexpr double kEps = 1e-5;
    for (int i = 0; i < n; ++i) {
      const double t = i * dt;
      const auto q = sensors(t), qn = sensors(t + kEps);
      ElbowFitSample s;
      s.q1 = q[0];
      s.q2 = quat_about_z(-heading) * q[1];  // the forearm filter's own earth
      s.w1 = rotvec_from_quat(q[0].conjugate() * qn[0]) / kEps;
      s.w2 = rotvec_from_quat(q[1].conjugate() * qn[1]) / kEps;
      s.t = t;
      out.push_back(s);
    }
    return out;
  }
};

TEST(ElbowAxes, SlicedFitFindsTheAxesAndEqualsTheFitAtOnce) {
  const SyntheticElbow e;
  const auto v = e.samples(300, 0.05);
  const Vec3 j1_0 = Vec3::UnitX(), j2_0 = Vec3::UnitZ();
  const auto at_once = estimate_elbow_axes(v, j1_0, j2_0, ElbowAxesEstimate{}, 1.0);
  ASSERT_FALSE(at_once.empty());

  ElbowAxesFit fit;
  fit.start(v, j1_0, j2_0, ElbowAxesEstimate{}, 1.0);
  ASSERT_TRUE(fit.running());
  const std::size_t budget = 500;
  int slices = 0;
  std::size_t spent = 0;
  while (!fit.step(budget)) {
    ++slices;
    // Each slice is bounded: the budget, or one sweep (2 evaluations per sample) if larger.
    EXPECT_LE(fit.evaluations() - spent, std::max(budget, 2 * v.size()));
    spent = fit.evaluations();
    ASSERT_LT(slices, 100000);
  }
  EXPECT_LE(fit.evaluations() - spent, std::max(budget, 2 * v.size()));  // the last slice too
  EXPECT_GT(slices, 10);  // it was spread
  ASSERT_EQ(fit.minima().size(), at_once.size());
  const ElbowAxesEstimate& best = fit.minima().front();
  EXPECT_EQ(best.j1, at_once.front().j1);  // the same work, the same numbers
  EXPECT_EQ(best.heading, at_once.front().heading);

  // The true axes (up to sign) and heading, exactly modelled data.
  EXPECT_GT(std::abs(best.j1.dot(e.j1())), std::cos(units::deg_to_rad(0.5)));
  EXPECT_GT(std::abs(best.j2.dot(e.j2())), std::cos(units::deg_to_rad(0.5)));
  EXPECT_LT(best.cost, 1e-4);
}

TEST(ElbowAxes, RefiningFromTheLastEstimateIsCheaperThanAllStarts) {
  const SyntheticElbow e;
  const auto v = e.samples(300, 0.05);
  ElbowAxesFit all;
  all.start(v, Vec3::UnitX(), Vec3::UnitZ(), ElbowAxesEstimate{}, 1.0);
  all.step(static_cast<std::size_t>(-1));
  ASSERT_TRUE(all.done());
  ElbowAxesFit warm;
  warm.start(v, Vec3::UnitX(), Vec3::UnitZ(), all.minima().front(), 1.0, {}, false);
  warm.step(static_cast<std::size_t>(-1));
  ASSERT_TRUE(warm.done());
  EXPECT_EQ(warm.minima().size(), 1u);
  EXPECT_LT(warm.evaluations() * 4, all.evaluations());
  EXPECT_GT(warm.minima().front().j1.dot(all.minima().front().j1), 0.9999);
}

TEST(ElbowAxes, TooFewSamplesGiveNoFit) {
  const SyntheticElbow e;
  ElbowAxesFit fit;
  fit.start(e.samples(20, 0.05), Vec3::UnitX(), Vec3::UnitZ(), ElbowAxesEstimate{}, 1.0);
  EXPECT_FALSE(fit.running());
  EXPECT_FALSE(fit.done());
  EXPECT_TRUE(estimate_elbow_axes(e.samples(20, 0.05), Vec3::UnitX(), Vec3::UnitZ(),
                                  ElbowAxesEstimate{}, 1.0)
                  .empty());
}

/// A 70-s `rehab-free-motion` session (seed 3 calibrates in about 18 s).
struct Session {
  ArmConfig config;
  std::vector<ImuSample> ua, fa;
  std::vector<double> cable;
  std::array<Eigen::Matrix3d, 2> true_mounting;
};

Session free_motion_session(double seconds = 70.0, const sim::ImuErrorProfile* profile = nullptr) {
  sim::ScenarioOptions o;
  o.seed = 3;
  o.seconds = seconds;
  if (profile != nullptr) o.profile = *profile;
  auto sc = sim::make_arm_session_scenario(sim::free_motion_session_params(), o);
  Session s;
  s.config = simulate::arm_config_of(*sc.scenario->arm_description());
  s.true_mounting = {sc.session->true_mounting(0), sc.session->true_mounting(1)};
  const std::size_t n =
      std::min<std::size_t>(sc.session->sample_count(),
                            static_cast<std::size_t>(o.seconds * s.config.rate_hz));
  for (std::size_t k = 0; k < n; ++k) {
    const double t = sc.session->sample_time(k);
    const sim::BoardReading r = sc.scenario->source().sample(t);
    s.ua.push_back(sim::imu_sample(r.imu[0], t));
    s.fa.push_back(sim::imu_sample(r.imu[1], t));
    s.cable.push_back(r.cable_mm);
  }
  return s;
}

TEST(ElbowFreeMotion, DeterministicAndTheSpreadReplayIsTheReplayAtOnce) {
  const Session s = free_motion_session();
  ASSERT_EQ(s.config.elbow, "flexion-pronation");
  ArmTrackerParams spread, at_once;
  spread.free_motion_elbow.replay_per_sample = 48;
  at_once.free_motion_elbow.replay_per_sample = 0;
  ArmTracker a(s.config, spread), b(s.config, spread), c(s.config, at_once);
  std::size_t first_a = 0, first_c = 0;
  for (std::size_t k = 0; k < s.ua.size(); ++k) {
    const ArmPose& pa = a.update(s.ua[k], s.fa[k], s.cable[k]);
    const ArmPose& pb = b.update(s.ua[k], s.fa[k], s.cable[k]);
    const ArmPose& pc = c.update(s.ua[k], s.fa[k], s.cable[k]);
    ASSERT_EQ(pa.calibration, pb.calibration) << k;
    ASSERT_EQ(pa.hook, pb.hook) << k;  // run to run: the same numbers
    const bool ta = pa.calibration == CalibrationState::kTracking;
    const bool tc = pc.calibration == CalibrationState::kTracking;
    if (ta && first_a == 0) first_a = k;
    if (tc && first_c == 0) first_c = k;
    if (!ta) {
      EXPECT_LT(pa.calibration_progress, 1.0);
    }
    // Once both track, the filter has seen the same samples in the same order.
    if (ta && tc) {
      ASSERT_EQ(pa.hook, pc.hook) << k;
    }
  }
  ASSERT_GT(first_c, 0u) << "never calibrated";
  ASSERT_GT(first_a, first_c);
  // 30 s of replay at 47 net samples per sample pair: under a second later.
  EXPECT_LT(static_cast<double>(first_a - first_c) / s.config.rate_hz, 1.0);
}

double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return units::rad_to_deg(rotation_angle(Quat(a) * Quat(b).conjugate()));
}

TEST(ElbowFreeMotion, EstimatesAccelerometerScaleFactorsAndKeepsTheMountings) {
  // The thesis' sensors with their own scale factors replaced by known ones: 1.5 % on the
  // forearm's z, −1 % on the upper arm's x (a MEMS part's sensitivity tolerance, 2–3σ of the
  // simulator's draw). Left out, such errors turn the upper arm's mounting estimate (here by
  // about 0.2° at the end; by 1.7° for a minute in bench_arm's free-motion seed 20).
  sim::ImuErrorProfile profile = sim::ImuErrorProfile::adis16350();
  profile.acc.scale_factor_sigma.setZero();
  const Vec3 scale[2] = {Vec3(-0.01, 0.0, 0.0), Vec3(0.0, 0.0, 0.015)};
  Session s = free_motion_session(200.0, &profile);
  for (auto* v : {&s.ua, &s.fa}) {
    const Vec3& k = scale[v == &s.ua ? 0 : 1];
    for (ImuSample& x : *v) x.acc = (Vec3::Ones() + k).cwiseProduct(x.acc);
  }
  ArmTrackerParams on, off;
  off.acc_scale_init = 0.0;
  ArmTracker a(s.config, on), b(s.config, off);
  for (std::size_t k = 0; k < s.ua.size(); ++k) {
    a.update(s.ua[k], s.fa[k], s.cable[k]);
    b.update(s.ua[k], s.fa[k], s.cable[k]);
  }
  ASSERT_EQ(a.pose().calibration, CalibrationState::kTracking);
  ASSERT_EQ(b.pose().calibration, CalibrationState::kTracking);
  // The forearm turns every axis through gravity: its scale factors are observable, within
  // 0.3 % of the truth. (The upper arm's hinge axis rarely points up or down: its estimate is
  // weak; only its bound is checked, below.)
  EXPECT_LT((a.acc_scale(1) - scale[1]).cwiseAbs().maxCoeff(), 0.003)
      << 100 * a.acc_scale(1).transpose() << " %";
  for (int seg = 0; seg < 2; ++seg) EXPECT_EQ(b.acc_scale(seg), Vec3::Zero()) << seg;
  // The upper arm's mounting, which the scale error turns: closer to the truth with the
  // estimate than without it.
  const double with = angle_deg(a.mounting(0), s.true_mounting[0]);
  const double without = angle_deg(b.mounting(0), s.true_mounting[0]);
  EXPECT_LT(with, 0.3) << with << "° vs " << without << "°";  // measured 0.11° vs 0.23°
  EXPECT_LT(with, 0.7 * without) << with << "° vs " << without << "°";
  // The forearm's pronation axis (its mounting's z; the rotation about it is the unobservable
  // zero of pronation) closer to the truth too (measured 0.13° vs 0.24°).
  const auto z_deg = [&](const ArmTracker& t) {
    const double c = std::abs(t.mounting(1).row(2).dot(s.true_mounting[1].row(2)));
    return units::rad_to_deg(std::acos(std::min(1.0, c)));
  };
  EXPECT_LT(z_deg(a), 0.3) << z_deg(a) << "° vs " << z_deg(b) << "°";
  EXPECT_LT(z_deg(a), z_deg(b)) << z_deg(a) << "° vs " << z_deg(b) << "°";
  // The upper arm's weakly observed scales stay bounded (no divergence).
  EXPECT_LT(a.acc_scale(0).cwiseAbs().maxCoeff(), 0.02) << 100 * a.acc_scale(0).transpose() << " %";
}

}  // namespace
}  // namespace armtrack::arm
