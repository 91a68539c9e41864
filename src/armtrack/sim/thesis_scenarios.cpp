// The thesis' experiments as scenarios (chapter 4): the stationary Allan capture, the heat-gun /
// cold-spray temperature sweep, the flip test, the six hand-held rotation tests of §4.3 and the
// cable-sensor steps of §4.1, plus a random tumbling motion for algorithm tests.
#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "armtrack/core/units.hpp"
#include "armtrack/sim/scenario.hpp"

namespace armtrack::sim {

namespace {

using units::deg_to_rad;

double length(const ScenarioOptions& o, double default_s) {
  return o.seconds > 0 ? o.seconds : default_s;
}

/// Table-top temperature: powered up at room temperature, self-heating to ~28 °C.
std::shared_ptr<const TemperatureModel> table_temperature() {
  return std::make_shared<WornTemperature>(WornTemperatureParams{});
}

/// Already warmed up (the flip test and the rotation tests ran on a device that had been on).
std::shared_ptr<const TemperatureModel> warm_temperature() {
  WornTemperatureParams p;
  return std::make_shared<ConstantTemperature>(p.ambient_c + p.self_heating_c);
}

std::unique_ptr<Scenario> single_imu(std::shared_ptr<const RigidMotion> motion,
                                     std::shared_ptr<const TemperatureModel> temp, double duration,
                                     const ScenarioOptions& o, MotionScenarioSetup extra = {}) {
  extra.segments = {""};
  extra.motion = {std::move(motion)};
  extra.temperature = {std::move(temp)};
  extra.duration = duration;
  return std::make_unique<MotionScenario>(std::move(extra), o);
}

std::shared_ptr<const RigidMotion> at_rest(Quat q = Quat::Identity()) {
  return std::make_shared<RotationChainMotion>(q);
}

// ---- §4.3 rotation tests -------------------------------------------------------------------

/// Still until 15 s (the first 1000 samples give the gyro offsets), rotate, hold, rotate back
/// at 20 s, rest. The sensor is held in the hand 5 cm from the wrist's pivot, so it also moves a
/// few centimetres, as the thesis' did ("at least three centimeters").
struct RotationStep {
  Vec3 axis;
  double angle_deg;
};

std::shared_ptr<const RigidMotion> hand_rotation(const std::vector<RotationStep>& steps,
                                                 double move_s) {
  auto pivot = std::make_shared<RotationChainMotion>();
  const double n = static_cast<double>(steps.size());
  // Forward: each step in turn from 15 s; back: in reverse order from 20 s + the extra steps.
  const double back_start = 20.0 + (n - 1.0) * (move_s + 1.0);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const double a = deg_to_rad(steps[i].angle_deg);
    const double fwd = 15.0 + static_cast<double>(i) * (move_s + 1.0);
    const double bwd = back_start + (n - 1.0 - static_cast<double>(i)) * (move_s + 1.0);
    MinJerkTrajectory th(0.0);
    th.hold(fwd).move_to(a, move_s).hold(bwd - fwd - move_s).move_to(0.0, move_s);
    pivot->add_rotation(steps[i].axis, th);
  }
  return std::make_shared<AttachedMotion>(pivot, Vec3(0.02, 0.03, 0.04));
}

void register_rotation(const std::string& name, const std::string& what,
                       std::vector<RotationStep> steps, double move_s) {
  const double n = static_cast<double>(steps.size());
  const double default_s = 20.0 + (2.0 * n - 1.0) * (move_s + 1.0) + 8.0;
  register_scenario({name, "§4.3 hand-held: " + what, default_s,
                     [steps, move_s, default_s](const ScenarioOptions& o) {
                       return single_imu(hand_rotation(steps, move_s), warm_temperature(),
                                         length(o, default_s), o);
                     }});
}

// ---- tumbling --------------------------------------------------------------------------------

std::shared_ptr<const RigidMotion> tumble_motion(double seconds, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x7B3B1Eull);
  std::uniform_real_distribution<double> angle(-deg_to_rad(120.0), deg_to_rad(120.0));
  std::uniform_real_distribution<double> dur(0.6, 2.0);
  std::uniform_real_distribution<double> pos(-0.15, 0.15);
  auto m = std::make_shared<RotationChainMotion>();
  for (const Vec3& axis : std::array<Vec3, 3>{Vec3::UnitZ(), Vec3::UnitY(), Vec3::UnitX()}) {
    MinJerkTrajectory th(0.0);
    th.hold(2.0);
    // Minimum jerk peaks at 1.875 × the mean rate: ≤ 150 °/s per axis keeps |ω| under the
    // ADIS16350's 300 °/s.
    while (th.end_time() < seconds) {
      const double target = angle(rng);
      const double min_s = 1.875 * std::abs(target - th.end_value()) / deg_to_rad(150.0);
      th.move_to(target, std::max(dur(rng), min_s));
    }
    m->add_rotation(axis, th);
  }
  std::array<MinJerkTrajectory, 3> xyz;
  for (auto& x : xyz) {
    x.hold(2.0);
    while (x.end_time() < seconds) {
      // The draws sequenced (duration first, as the gcc builds that made the figures drew them):
      // as two arguments their order is the compiler's, and so would the session be.
      const double d = dur(rng);
      x.move_to(pos(rng), d);
    }
  }
  m->set_position(xyz);
  return m;
}

// ---- §4.1 cable sensor -----------------------------------------------------------------------

/// Figure 4.2: the magnet moved 1 mm at a time by hand along a ruler, from below the stroke
/// (dead zone) to above the linear range, one step every 2 s (steps of 1 mm ± 0.1 mm).
std::function<double(double)> one_mm_steps(std::uint64_t seed, double& duration) {
  std::mt19937_64 rng(seed ^ 0x1AAull);
  std::normal_distribution<double> step(1.0, 0.1);
  auto traj = std::make_shared<MinJerkTrajectory>(-3.0);
  traj->hold(2.0);
  double x = -3.0;
  while (x < 106.0) {
    x += step(rng);
    traj->move_to(x, 0.4).hold(1.6);
  }
  duration = traj->end_time() + 2.0;
  return [traj](double t) { return traj->at(t).p; };
}

/// Figures 4.6/4.7: hook closed, the cable pulled 0.5 inch at a time in four steps (hook open
/// ~4 inches), then released in four steps; twice.
std::function<double(double)> half_inch_steps(double& duration) {
  const double step = 12.7;
  auto traj = std::make_shared<MinJerkTrajectory>(0.0);
  traj->hold(3.0);
  for (int cycle = 0; cycle < 2; ++cycle) {
    for (int i = 1; i <= 4; ++i) traj->move_to(step * i, 0.5).hold(4.0);
    for (int i = 3; i >= 0; --i) traj->move_to(step * i, 0.5).hold(4.0);
  }
  duration = traj->end_time() + 2.0;
  return [traj](double t) { return traj->at(t).p; };
}

}  // namespace

void register_thesis_scenarios() {
  register_scenario(
      {"stationary-45h",
       "§4.2 Allan capture: still on a table, z up, self-heating, 49.65 Hz (45 h, 8.1 M samples)",
       45.0 * 3600.0, [](const ScenarioOptions& o) {
         MotionScenarioSetup s;
         s.rate_hz = kThesisAllanRateHz;
         return single_imu(at_rest(), table_temperature(), length(o, 45.0 * 3600.0), o,
                           std::move(s));
       }});

  register_scenario(
      {"temperature-sweep",
       "§4.2.1 still on a table, heat gun / cold spray, 4 cycles 5–55 °C (46 min 22 s)", 2782.0,
       [](const ScenarioOptions& o) {
         // --seconds stretches the sweep (4 heat/cool cycles and the return to ambient).
         SweepTemperatureParams p;
         p.leg_s = length(o, 2782.0) / 9.0;
         auto temp = std::make_shared<SweepTemperature>(p);
         return single_imu(at_rest(), temp, length(o, 2782.0), o);
       }});

  register_scenario(
      {"flip-test", "§4.2.1 offset test: each axis up then down, 20 s still in each of the 6 poses",
       6 * 20.0 + 5 * 4.0 + 4.0, [](const ScenarioOptions& o) {
         // Pose k is held during [k·24, k·24 + 20) s, the 4-s turns in between:
         // +z up, −z up (about x), +x up, −x up (about y), +y up, −y up (about x).
         const double hold = 20.0, turn = 4.0;
         const double pi = units::kPi;
         MinJerkTrajectory ax(0.0), ay(0.0), ax2(0.0);
         ax.hold(hold).move_to(pi, turn).hold(hold).move_to(0.0, turn);
         ay.hold(2 * (hold + turn) - turn)
             .move_to(-pi / 2, turn)
             .hold(hold)
             .move_to(pi / 2, turn)
             .hold(hold)
             .move_to(0.0, turn);
         ax2.hold(4 * (hold + turn) - turn).move_to(pi / 2, turn).hold(hold).move_to(-pi / 2, turn);
         auto m = std::make_shared<RotationChainMotion>();
         m->add_rotation(Vec3::UnitX(), ax)
             .add_rotation(Vec3::UnitY(), ay)
             .add_rotation(Vec3::UnitX(), ax2);
         return single_imu(m, warm_temperature(), length(o, 6 * 20.0 + 5 * 4.0 + 4.0), o);
       }});

  register_rotation("rotate-x-90", "90° about x and back", {{Vec3::UnitX(), 90}}, 2.0);
  register_rotation("rotate-y-90", "90° about y and back (the case of Figures 4.27–4.32)",
                    {{Vec3::UnitY(), 90}}, 2.0);
  register_rotation("rotate-z-90", "90° about z and back", {{Vec3::UnitZ(), 90}}, 2.0);
  register_rotation("rotate-xy-90", "90° about the x–y bisector and back",
                    {{Vec3(1, 1, 0).normalized(), 90}}, 2.0);
  register_rotation("rotate-x90-y90", "90° about x, then 90° about the new y, and back in reverse",
                    {{Vec3::UnitX(), 90}, {Vec3::UnitY(), 90}}, 2.0);
  register_rotation("rotate-y-180", "180° about y and back", {{Vec3::UnitY(), 180}}, 3.0);

  register_scenario(
      {"tumble",
       "random smooth 3-D tumbling (±120° per axis, under 300 °/s) with ±15 cm translation", 60.0,
       [](const ScenarioOptions& o) {
         const double s = length(o, 60.0);
         return single_imu(tumble_motion(s, o.seed), warm_temperature(), s, o);
       }});

  register_scenario(
      {"cable-1mm-steps",
       "§4.1 Fig. 4.2: cable magnet moved 1 mm at a time from the dead zone to past 3588",
       [] {
         double d = 0.0;
         one_mm_steps(1, d);  // ≈ the length for any seed (step sizes vary by ±0.1 mm)
         return d;
       }(),
       [](const ScenarioOptions& o) {
         MotionScenarioSetup s;
         double d = 0.0;
         s.cable_magnet_mm = one_mm_steps(o.seed, d);
         return single_imu(at_rest(), warm_temperature(), length(o, d), o, std::move(s));
       }});

  register_scenario(
      {"cable-half-inch-steps",
       "§4.1 Fig. 4.6: hook cable pulled 0.5 in at a time (4 steps) and released, twice",
       [] {
         double d = 0.0;
         half_inch_steps(d);
         return d;
       }(),
       [](const ScenarioOptions& o) {
         MotionScenarioSetup s;
         double d = 0.0;
         s.cable_pull_mm = half_inch_steps(d);
         return single_imu(at_rest(), warm_temperature(), length(o, d), o, std::move(s));
       }});
}

}  // namespace armtrack::sim
