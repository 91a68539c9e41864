// The thesis' six hand-held rotation experiments (§4.3), simulated with the thesis' ADIS16350
// error model (sim/ scenarios), must stay under 1° after 60 s (Table 6.1 row "orientation").
//
// The thesis states that requirement as a standard deviation (§6: "after sixty seconds, the
// standard deviation [...] would be 0.889°", the white-noise heading walk of its worst gyro), so it
// is tested as one: the RMS over independent noise realisations of the worst error in the last
// second. A single realisation cannot decide it — without a magnetometer the heading walks with the
// gyro's white noise, ≈ 0.0952 °/√s · √48 s ≈ 0.66° (1σ) for the z gyro from the heading reference
// at 12 s, and one seed in twenty lands beyond 1.5° for any causal filter.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "armtrack/core/units.hpp"
#include "armtrack/fusion/armtrack_filter.hpp"
#include "armtrack/fusion/offline_smoother.hpp"
#include "armtrack/sim/scenario.hpp"
#include "orientation_error.hpp"

namespace armtrack::fusion {
namespace {

constexpr int kSeeds = 16;
constexpr double kSeconds = 60.0;

struct SimulatedRun {
  std::vector<Quat> truth;
  ImuSeries series;
};

SimulatedRun simulate(const std::string& scenario, std::uint64_t seed) {
  sim::ScenarioOptions opt;
  opt.seconds = kSeconds;
  opt.seed = seed;
  auto sc = sim::make_scenario(scenario, opt);
  SimulatedRun run;
  run.series.rate_hz = sc->rate_hz();
  const auto n = static_cast<std::size_t>(kSeconds * sc->rate_hz());
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) / sc->rate_hz();
    const auto r = sc->source().sample(t);
    const auto tr = sc->imu_truth(0, t);
    run.series.gyr.push_back(r.imu[0].gyr);
    // The thesis compensated the accelerometer offset (flip test, §4.2.1) before tracking; a
    // perfect calibration of it is emulated with the model's own offset. Scale, cross-axis, noise,
    // the gyro's offset and all drifts stay.
    run.series.acc.push_back(r.imu[0].acc - sc->error_model(0).acc_bias_at(tr.temp_c));
    run.truth.push_back(tr.q);
  }
  return run;
}

using testing::final_error_deg;

class ThesisRotation : public ::testing::TestWithParam<const char*> {};

TEST_P(ThesisRotation, UnderOneDegreeAfterSixtySeconds) {
  double sum_sq[2] = {0, 0};
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const SimulatedRun run = simulate(GetParam(), std::uint64_t(seed));
    const ImuSeries& s = run.series;
    // Rest detection adapted to the ADIS16350's noise (Table 4.9 ARW, accelerometer noise).
    const SensorNoise noise{units::deg_to_rad(0.115), 0.5 / std::sqrt(s.rate_hz)};
    SmootherParams sp;
    sp.online = with_sensor_noise(armtrack_params(), noise, s.rate_hz);
    Vqf online(sp.online, s.rate_hz);
    std::vector<Quat> est;
    for (std::size_t i = 0; i < s.size(); ++i) {
      online.update(s.gyr[i], s.acc[i], nullptr);
      est.push_back(online.quat());
    }
    const double e_online = final_error_deg(est, run.truth, s.rate_hz);
    const double e_offline = final_error_deg(smooth(sp, s, false).quat, run.truth, s.rate_hz);
    sum_sq[0] += e_online * e_online;
    sum_sq[1] += e_offline * e_offline;
  }
  const double rms_online = std::sqrt(sum_sq[0] / kSeeds);
  const double rms_offline = std::sqrt(sum_sq[1] / kSeeds);
  // Measured (16 seeds): 0.50–0.87° online, 0.38–0.57° offline over the six experiments.
  EXPECT_LT(rms_online, 1.0) << GetParam() << " armtrack";
  EXPECT_LT(rms_offline, 1.0) << GetParam() << " armtrack-offline";
  // The smoother sees the rest after the motion too: it must not be worse than the online filter.
  EXPECT_LE(rms_offline, rms_online + 0.05) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Thesis, ThesisRotation,
                         ::testing::Values("rotate-x-90", "rotate-y-90", "rotate-z-90",
                                           "rotate-xy-90", "rotate-x90-y90", "rotate-y-180"));

}  // namespace
}  // namespace armtrack::fusion
