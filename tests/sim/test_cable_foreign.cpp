// The foreign hook-cable model (sim/cable_foreign): its ADC, play, rest-point walk and the family.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "armtrack/sim/cable_foreign.hpp"

namespace {

using armtrack::sim::ForeignCableModel;
using armtrack::sim::ForeignCableParams;

/// A foreign sensor with every error off but its ADC.
ForeignCableParams clean() {
  ForeignCableParams p;
  p.noise_lsb = 0;
  p.rest_step_mm = 0;
  p.rest_shift_probability = 0;
  return p;
}

TEST(ForeignCable, ReadsOnItsOwnAdcStepsInItsOwnDirection) {
  ForeignCableParams p = clean();
  p.adc_bits = 10;
  p.stroke_mm = 128.0;
  p.direction = -1;
  p.rest_mm = 100.0;
  ForeignCableModel m(p, 1);
  const double step = 128.0 / 1024.0;
  for (double pull : {0.0, 3.3, 17.77, 30.0}) {
    const double r = m.reading_mm(0.0, pull);
    EXPECT_NEAR(std::remainder(r, step), 0.0, 1e-9);
    EXPECT_NEAR(r, 100.0 - pull, step / 2 + 1e-9);
  }
  // Clipped to the ADC's range.
  EXPECT_NEAR(m.reading_mm(0.0, 200.0), 0.0, 1e-9);
}

TEST(ForeignCable, ThePlayOfTheMagnetDelaysTheReadingOnReversal) {
  ForeignCableParams p = clean();
  p.adc_bits = 20;  // fine steps: the play is what is seen
  p.backlash_mm = 0.2;
  ForeignCableModel m(p, 1);
  const double r0 = m.reading_mm(0.0, 0.0);
  const double up = m.reading_mm(0.01, 10.0);
  EXPECT_NEAR(up - r0, 10.0 - 0.2, 1e-3);  // it rested on the closing side of the play
  EXPECT_NEAR(m.reading_mm(0.02, 9.85), up, 1e-3);  // reversed within the play: no change
  EXPECT_NEAR(m.reading_mm(0.03, 9.0), up - 0.8, 1e-3);
}

TEST(ForeignCable, TheRestPointWalksOnlyWhenTheHookClosesAndStaysInItsSpan) {
  ForeignCableParams p = clean();
  p.rest_step_mm = 1.5;
  p.rest_span_mm = 3.0;
  p.rest_shift_probability = 1.0;
  ForeignCableModel m(p, 9);
  double lo = p.rest_mm, hi = p.rest_mm;
  std::set<double> rests;
  double t = 0;
  for (int i = 0; i < 200; ++i) {
    const double before = m.rest_now_mm();
    for (double pull : {2.0, 10.0, 20.0, 5.0}) m.reading_mm(t += 0.1, pull);
    EXPECT_EQ(m.rest_now_mm(), before);  // no slips configured: unchanged while open
    m.reading_mm(t += 0.1, 0.0);
    rests.insert(m.rest_now_mm());
    lo = std::min(lo, m.rest_now_mm());
    hi = std::max(hi, m.rest_now_mm());
  }
  EXPECT_GT(rests.size(), 150u);
  EXPECT_GE(lo, p.rest_mm - 1.5);
  EXPECT_LE(hi, p.rest_mm + 1.5);
  EXPECT_GT(hi - lo, 2.5);
}

TEST(ForeignCable, TheFamilyDrawsEachSeedItsOwnSensorDeterministically) {
  std::set<int> bits, dirs;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const ForeignCableParams a = ForeignCableParams::draw(seed);
    const ForeignCableParams b = ForeignCableParams::draw(seed);
    EXPECT_EQ(a.summary(), b.summary());
    bits.insert(a.adc_bits);
    dirs.insert(a.direction);
    EXPECT_LE(a.rest_span_mm, 3.0);
    EXPECT_LE(a.backlash_mm, 0.2);
    EXPECT_GE(a.rest_mm, 0.0);
    EXPECT_LE(a.rest_mm, a.stroke_mm);
    // Room for a full pull on the stroke.
    EXPECT_GT(a.direction > 0 ? a.stroke_mm - a.rest_mm : a.rest_mm, 40.0);
  }
  EXPECT_EQ(bits.size(), 3u);
  EXPECT_EQ(dirs.size(), 2u);
  EXPECT_NE(ForeignCableParams::draw(1).summary(), ForeignCableParams::draw(2).summary());
  // Same seed, same readings.
  ForeignCableModel m1(ForeignCableParams::draw(5), 5), m2(ForeignCableParams::draw(5), 5);
  for (int k = 0; k < 1000; ++k) {
    const double pull = 10.0 + 10.0 * std::sin(k * 0.01);
    EXPECT_EQ(m1.reading_mm(k * 0.01, pull), m2.reading_mm(k * 0.01, pull));
  }
}

TEST(ForeignCable, ACutStrokeKeepsTheRestPointsDistanceFromTheFarEnd) {
  ForeignCableParams p;
  p.stroke_mm = 140.0;
  p.direction = -1;
  p.rest_mm = 110.0;  // pulling moves towards 0: 110 mm of travel
  const ForeignCableParams q = p.with_stroke_at_most(112.0);
  EXPECT_DOUBLE_EQ(q.stroke_mm, 112.0);
  EXPECT_DOUBLE_EQ(q.rest_mm, 82.0);  // still 30 mm from the end the pull moves away from
  p.direction = 1;
  p.rest_mm = 30.0;
  EXPECT_DOUBLE_EQ(p.with_stroke_at_most(112.0).rest_mm, 30.0);
  EXPECT_DOUBLE_EQ(p.with_stroke_at_most(200.0).stroke_mm, 140.0);
}

TEST(ForeignCable, OpeningPatternsStartClosedAndHoldSmallOpenings) {
  const double rate = 96.34;
  const std::vector<double> h = armtrack::sim::foreign_hook_pattern(2, 300.0, rate);
  ASSERT_EQ(h.size(), static_cast<std::size_t>(300.0 * rate));
  for (std::size_t k = 0; k < static_cast<std::size_t>(2.0 * rate); ++k) EXPECT_EQ(h[k], 0.0);
  EXPECT_GE(*std::min_element(h.begin(), h.end()), 0.0);
  EXPECT_LE(*std::max_element(h.begin(), h.end()), 75.0);
  // Some held 1 s or more at a small opening (5-15 mm), some closed.
  int small_held = 0, closed = 0, run = 0;
  for (std::size_t k = 1; k < h.size(); ++k) {
    const bool small_still = h[k] >= 5 && h[k] <= 15 && h[k] == h[k - 1];
    run = small_still ? run + 1 : 0;
    small_held += run == static_cast<int>(rate);
    closed += h[k] == 0.0;
  }
  EXPECT_GT(small_held, 0);
  EXPECT_GT(closed, static_cast<int>(10 * rate));
}

}  // namespace
