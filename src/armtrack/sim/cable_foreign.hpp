// A second, independent hook-cable sensor model (not the CS109AV of cable_sensor.hpp): cable pull
// (mm) → the reading the PC sees (mm along the stroke), and a generator of hook-opening patterns.
// Built to test the estimator on sessions it was not tuned to. See docs/simulation.md, 'Cable sensor'.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "armtrack/sim/board_source.hpp"

namespace armtrack::sim {

/// Every parameter of the foreign cable model. Lengths in mm of cable travel, times in s.
struct ForeignCableParams {
  // ---- the sensor (a linear position sensor read by its own ADC) ----
  double stroke_mm = 128.0;    ///< the ADC's full scale spans this much stroke
  int adc_bits = 10;           ///< ADC resolution over the stroke (step = stroke / 2^bits)
  int direction = +1;          ///< +1: pulling the cable increases the reading; −1 decreases it
  double rest_mm = 30.0;       ///< magnet position on the stroke with the hook closed (centre)
  double gain_error = 0.0;     ///< relative error of the PC's mm/LSB calibration
  double bow = 0.0;            ///< non-linearity: ±bow·stroke at mid-stroke (parabolic)
  double noise_lsb = 0.5;      ///< 1σ noise before quantisation, LSB of this ADC
  double spike_rate = 0.0;     ///< probability per sample of a one- or two-sample glitch
  double spike_mm = 15.0;      ///< glitch size scale, mm (drawn 0.2–1× this, either sign)
  double temp_drift_mm = 0.0;  ///< offset drift of the warming electronics: D·(1 − e^(−t/τ))
  double temp_tau_s = 300.0;
  // ---- the cable and the magnet on it ----
  double backlash_mm = 0.0;  ///< play of the magnet carrier: the reading lags on reversal
  /// At each return to closed the magnet settles elsewhere: a random walk of this 1σ step, held
  /// within ±rest_span_mm/2 of rest_mm (reflected), and applied only with this probability.
  double rest_step_mm = 0.8;
  double rest_span_mm = 3.0;
  double rest_shift_probability = 0.7;
  /// Slips while the hook is open: abrupt steps at this rate (per second open), 1σ size.
  double open_slip_rate = 0.0;
  double open_slip_mm = 0.5;
  /// Cable stretch and creep under the elastics' tension (the sensor end moves further than the
  /// hook end): instantaneous stretch_per_mm·pull plus a creep towards creep_mm·pull/30 with τ.
  double stretch_per_mm = 0.0;
  double creep_mm = 0.0;
  double creep_tau_s = 8.0;
  double hook_per_cable = 10.0 / 4.5;  ///< r_hook / r_cable (thesis Equation 4.1)

  /// One member of the randomised family: every parameter drawn from its range by `seed`.
  static ForeignCableParams draw(std::uint64_t seed);
  /// One line listing the parameters (bench output).
  std::string summary() const;
  /// The same sensor with its stroke cut to at most max_stroke_mm (the rest point keeps its
  /// distance from the end the pull moves away from).
  ForeignCableParams with_stroke_at_most(double max_stroke_mm) const;
};

/// The foreign model in time order: magnet play, rest-point walk, slips, stretch and creep,
/// temperature drift, non-linearity, noise, spikes, quantisation.
class ForeignCableModel {
 public:
  ForeignCableModel(const ForeignCableParams& p, std::uint64_t seed);
  /// The reading (mm along the stroke, the PC's linear calibration) at time t (s, increasing)
  /// for a true cable pull (mm at the hook, 0 = closed).
  double reading_mm(double t, double cable_pull_mm);
  /// Where the magnet sits with the hook closed now (mm along the stroke, before the sensor's
  /// errors): the truth of the rest point.
  double rest_now_mm() const { return rest_mm_; }
  const ForeignCableParams& params() const { return p_; }

 private:
  ForeignCableParams p_;
  std::mt19937_64 rng_;
  double rest_mm_;          // rest point of the magnet, mm (walks at each closing)
  double carrier_ = 0.0;    // magnet carrier position inside the play, cable mm
  double creep_ = 0.0;      // creep of the cable, mm
  double last_t_ = 0.0;
  bool was_open_ = false;
  int spike_left_ = 0;
  double spike_ = 0.0;
};

/// Replaces the CS109AV reading of a source whose cable model keeps its rest point
/// (ScenarioOptions::cable_rest_shifts = false) by the foreign model's: the pull is recovered
/// as rest_mm − cable_mm. Used by `armtrack simulate --cable-model foreign`.
class ForeignCableSource : public BoardSource {
 public:
  ForeignCableSource(BoardSource& inner, const ForeignCableParams& p, std::uint64_t seed,
                     double cs109av_rest_mm)
      : inner_(inner), model_(p, seed), rest_mm_(cs109av_rest_mm) {}
  int imu_count() const override { return inner_.imu_count(); }
  double duration() const override { return inner_.duration(); }
  BoardReading sample(double t) override {
    BoardReading r = inner_.sample(t);
    if (std::isfinite(r.cable_mm)) r.cable_mm = model_.reading_mm(t, rest_mm_ - r.cable_mm);
    return r;
  }

 private:
  BoardSource& inner_;
  ForeignCableModel model_;
  double rest_mm_;
};

/// A hook-opening pattern unlike the rehabilitation session's: small openings (5–15 mm) held for
/// seconds, fast grasps, partial closes, long holds open, a tremor while open, slow openings,
/// closed rests. Hook opening (mm) at each of n samples at rate_hz.
std::vector<double> foreign_hook_pattern(std::uint64_t seed, double seconds, double rate_hz);

}  // namespace armtrack::sim
