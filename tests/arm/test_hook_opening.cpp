// HookOpening on the cases the foreign cable model (sim/cable_foreign) showed: quantised noisy
// readings, glitches, slips of the magnet while open, larger rest-point shifts, reversals, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "armtrack/arm/hook_opening.hpp"
#include "armtrack/sim/cable_foreign.hpp"

namespace {

using armtrack::arm::HookOpening;

constexpr double kRate = 96.34;
constexpr double kHook = 2.22;

/// Feeds `seconds` of readings from reading(k) and returns the largest |opening − truth|.
template <class Reading>
double feed(HookOpening& h, double seconds, double truth_mm, Reading reading) {
  double worst = 0;
  for (int k = 0; k < static_cast<int>(seconds * kRate); ++k) {
    worst = std::max(worst, std::abs(h.update(reading(k)) - truth_mm));
  }
  return worst;
}

/// A 9-bit ADC over 140 mm (0.27 mm steps) with 0.6 LSB of noise: the reading dithers across
/// two or three steps even while the cable stands still.
struct CoarseSensor {
  std::mt19937_64 rng{7};
  double step = 140.0 / 512.0;
  double read(double mm) {
    return step * std::round(mm / step + 0.6 * std::normal_distribution<double>()(rng));
  }
};

TEST(HookOpening, QuantisedNoisyReadingStaysClosedAndMeasuresTheOpening) {
  HookOpening h({}, kRate);
  CoarseSensor s;
  const double rest = 30.0;
  // Closed for 3 s: the dithering reading must not read as an opening (it did: the settling
  // test wanted the reading within 0.15 mm, one step is 0.27 mm).
  feed(h, 1.0, 0, [&](int) { return s.read(rest); });
  EXPECT_LT(feed(h, 2.0, 0, [&](int) { return s.read(rest); }), 0.01);
  EXPECT_TRUE(h.closed());
  // Pulled 20 mm (the reading increases with the pull on this sensor).
  for (int k = 0; k < 30; ++k) h.update(s.read(rest + 20.0 * k / 30.0));
  feed(h, 0.5, 0, [&](int) { return s.read(rest + 20.0); });
  double sum = 0;
  const int n = static_cast<int>(2.0 * kRate);
  for (int k = 0; k < n; ++k) sum += h.update(s.read(rest + 20.0));
  EXPECT_NEAR(sum / n, kHook * 20.0, 0.3);
  EXPECT_EQ(h.direction(), 1);
}

TEST(HookOpening, AGlitchNeitherOpensTheHookNorSetsTheDirection) {
  HookOpening h({}, kRate);
  const double rest = 86.98;
  feed(h, 1.0, 0, [&](int) { return rest; });
  // One sample 4.3 mm off (against the pull), then closed again: still closed, direction unknown.
  h.update(rest + 4.3);
  EXPECT_LT(feed(h, 0.5, 0, [&](int) { return rest; }), 1e-9);
  EXPECT_EQ(h.direction(), 0);
  // The real pull decreases the reading (thesis geometry); it must be learnt as such.
  for (int k = 0; k < 40; ++k) h.update(rest - 15.0 * k / 40.0);
  EXPECT_LT(feed(h, 0.5, kHook * 15.0, [&](int) { return rest - 15.0; }), 1e-9);
  EXPECT_EQ(h.direction(), -1);
  // Glitches of 20 mm while open are held, not shown.
  for (int k = 0; k < 50; ++k) {
    const double glitch = k % 10 == 5 ? 20.0 : k % 10 == 6 ? -25.0 : 0.0;
    EXPECT_NEAR(h.update(rest - 15.0 + glitch), kHook * 15.0, 1e-9) << k;
  }
}

TEST(HookOpening, ASlipOfTheMagnetWhileOpenMovesTheRestPoint) {
  HookOpening h({}, kRate);
  const double rest = 86.98;
  feed(h, 1.0, 0, [&](int) { return rest; });
  for (int k = 0; k < 40; ++k) h.update(rest - 20.0 * k / 40.0);
  feed(h, 0.5, 0, [&](int) { return rest - 20.0; });
  // The magnet slips 0.8 mm along the cable while the hook is held open: the opening is unchanged
  // (it read 1.8 mm less until the hook closed again).
  const double worst = feed(h, 2.0, kHook * 20.0, [&](int) { return rest - 20.0 + 0.8; });
  EXPECT_LT(feed(h, 1.0, kHook * 20.0, [&](int) { return rest - 20.0 + 0.8; }), 1e-6);
  EXPECT_LT(worst, kHook * 0.8 + 1e-6);  // only the samples before the step was confirmed
  EXPECT_EQ(h.steps(), 1);
  // Closing: the rest point is where the magnet now sits.
  for (int k = 0; k < 40; ++k) h.update(rest + 0.8 - 20.0 * (1.0 - k / 40.0));
  EXPECT_LT(feed(h, 1.0, 0, [&](int) { return rest + 0.8; }), 0.01);
}

TEST(HookOpening, ARestPointShiftLargerThanTheBandAfterClosingReadsClosed) {
  HookOpening h({}, kRate);
  const double rest = 86.98;
  feed(h, 1.0, 0, [&](int) { return rest; });
  for (int k = 0; k < 40; ++k) h.update(rest - 25.0 * std::sin(M_PI * k / 40.0));  // open, close
  // The magnet settled 2.6 mm on the pull side of its old rest point (it read 5.8 mm open
  // for as long as the hook stayed closed).
  feed(h, 1.0, 0, [&](int) { return rest - 2.6; });
  EXPECT_TRUE(h.closed());
  EXPECT_LT(feed(h, 2.0, 0, [&](int) { return rest - 2.6; }), 1e-9);
  EXPECT_NEAR(h.zero_mm(), rest - 2.6, 0.01);
}

TEST(HookOpening, ASmallOpeningHeldForSecondsIsNotTakenForClosed) {
  HookOpening h({}, kRate);
  const double rest = 86.98;
  feed(h, 1.0, 0, [&](int) { return rest; });
  for (int k = 0; k < 40; ++k) h.update(rest - 12.0 * (1 - std::cos(M_PI * k / 40.0)));
  for (int k = 0; k < 40; ++k) h.update(rest - 24.0 * (1 - k / 40.0));
  feed(h, 1.0, 0, [&](int) { return rest; });
  // 2.5 mm of cable (5.6 mm at the hook tip) opened from closed and held for 5 s.
  for (int k = 0; k < 30; ++k) h.update(rest - 2.5 * k / 30.0);
  // (within 0.05 mm: the rest point follows the reading until it passes the open threshold)
  EXPECT_LT(feed(h, 5.0, kHook * 2.5, [&](int) { return rest - 2.5; }), 0.05);
  EXPECT_FALSE(h.closed());
}

TEST(HookOpening, AnInstantOpeningBeyondTheBandIsShownNotTakenForASlip) {
  // A simulated hook may jump: 3 mm of cable at once from closed, held. Only steps within the
  // closed band are taken for the magnet slipping; this one is an opening.
  HookOpening h({}, kRate);
  const double rest = 86.98;
  feed(h, 1.0, 0, [&](int) { return rest; });
  h.update(rest - 3.0);
  EXPECT_LT(feed(h, 3.0, kHook * 3.0, [&](int) { return rest - 3.0; }), 0.05);
  EXPECT_EQ(h.steps(), 0);
  // A jump of 12 mm is held two samples as a possible glitch, then shown.
  h.update(rest - 15.0);
  h.update(rest - 15.0);
  EXPECT_NEAR(h.update(rest - 15.0), kHook * 15.0, 0.05);
}

TEST(HookOpening, ReversalsInsideAnOpeningAreNotTakenForARest) {
  // A tremor at 4 Hz around 15 mm of cable: at each reversal the reading stands still for a
  // moment (and lags by the play of the magnet on the cable); the rest point must not move.
  HookOpening h({}, kRate);
  const double rest = 40.0, play = 0.15;
  feed(h, 1.0, 0, [&](int) { return rest; });
  for (int k = 0; k < 40; ++k) h.update(rest + 15.0 * k / 40.0);
  double carrier = 15.0, worst = 0;
  for (int k = 0; k < static_cast<int>(5 * kRate); ++k) {
    const double pull = 15.0 + 1.0 * std::sin(2 * M_PI * 4.0 * k / kRate);
    carrier = std::clamp(carrier, pull - play / 2, pull + play / 2);
    worst = std::max(worst, std::abs(h.update(rest + carrier) - kHook * pull));
  }
  EXPECT_LT(worst, kHook * play / 2 + 1e-6);
  EXPECT_DOUBLE_EQ(h.zero_mm(), rest);
}

TEST(HookOpening, BadInputNeverGivesANegativeOrAbsurdOpening) {
  HookOpening h({}, kRate);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(h.update(nan), 0.0);  // no reading yet
  feed(h, 1.0, 0, [](int) { return 50.0; });
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> any(-1e6, 1e6);
  const double bad[] = {nan, inf, -inf, 1e9, -1e9, 1e300, 0.0, 50.0 + 200.0};
  for (int k = 0; k < 5000; ++k) {
    const double x = k % 3 == 0 ? bad[k % 8] : k % 3 == 1 ? any(rng) : 50.0 - (k % 40);
    const double o = h.update(x);
    ASSERT_TRUE(std::isfinite(o)) << k;
    ASSERT_GE(o, 0.0) << k;
    ASSERT_LE(o, kHook * 110.0) << k;
  }
  // After the garbage a clean closed reading ends up closed again.
  feed(h, 3.0, 0, [](int) { return 50.0; });
  EXPECT_EQ(h.update(50.0), 0.0);
  // A bad rate does not break the settling arithmetic.
  HookOpening z({}, 0.0);
  for (int k = 0; k < 200; ++k) ASSERT_GE(z.update(10.0), 0.0);
}

TEST(HookOpening, TemperatureDriftWhileClosedIsFollowed) {
  HookOpening h({}, kRate);
  // 1 mm of offset drift over 60 s with the hook closed, then a 10-mm pull.
  const int n = static_cast<int>(60 * kRate);
  EXPECT_LT(feed(h, 60.0, 0, [&](int k) { return 20.0 + 1.0 * k / n; }), 1e-9);
  for (int k = 0; k < 30; ++k) h.update(21.0 + 10.0 * k / 30.0);
  EXPECT_NEAR(feed(h, 0.5, kHook * 10.0, [](int) { return 31.0; }), 0.0, 0.05);
}

TEST(HookOpening, ForeignCableFamilyStaysAccurate) {
  // Three members of the foreign family on their own opening patterns, 2 minutes each: the
  // bench (bench_arm --cable) has the full figures; this guards against a large regression.
  for (std::uint64_t seed : {3u, 4u, 5u}) {
    const std::vector<double> hook = armtrack::sim::foreign_hook_pattern(seed, 120.0, kRate);
    armtrack::sim::ForeignCableModel cable(armtrack::sim::ForeignCableParams::draw(seed), seed);
    HookOpening h({}, kRate);
    double sum = 0;
    for (std::size_t k = 0; k < hook.size(); ++k) {
      const double x = cable.reading_mm(static_cast<double>(k) / kRate, hook[k] / kHook);
      sum += std::pow(h.update(x) - hook[k], 2);
    }
    EXPECT_LT(std::sqrt(sum / static_cast<double>(hook.size())), 0.8) << "seed " << seed;
  }
}

}  // namespace
