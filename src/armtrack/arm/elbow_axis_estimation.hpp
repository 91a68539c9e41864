// Axes of an anatomical elbow (flexion fixed in the upper arm, pronation fixed in the forearm)
// and the relative heading of two 6-D orientation filters, fitted from ordinary movement; and the
// parameters of the free-motion start that uses them (free_motion_elbow.hpp). SI units, rad.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "armtrack/core/rotation.hpp"

namespace armtrack::arm {

/// The elbow's two axes and the filters' relative heading, fitted over one window.
struct ElbowAxesEstimate {
  bool valid = false;
  Vec3 j1 = Vec3::UnitX();  ///< flexion axis, upper arm sensor frame (unit)
  Vec3 j2 = Vec3::UnitZ();  ///< pronation (long) axis, forearm sensor frame (unit)
  /// Heading of the forearm filter's earth relative to the upper arm's at the window's middle,
  /// rad, and its drift (the difference of the vertical gyro-bias errors), rad/s.
  double heading = 0.0, heading_rate = 0.0;
  double t_ref = 0.0;                  ///< the window's middle, s since the session began
  double cost = 0.0;                   ///< χ² per residual
  double axis_sigma = 1e9;             ///< 1σ of the worse axis, rad
  double heading_sigma = 1e9;          ///< 1σ of the heading at t_ref, rad
};

/// One paired sample of the fit: the 6-D orientations (sensor → own earth) and bias-corrected
/// rates (sensor frames) of the upper arm (1) and the forearm (2), and its time, s.
struct ElbowFitSample {
  Quat q1, q2;
  Vec3 w1, w2;
  double t = 0.0;
};

/// Weights of the fit (the expected size of each residual).
struct ElbowFitSigmas {
  double orthogonality = 0.03;  ///< j1·j2 in the earth (⊥ for this elbow): inclination errors, −
  double rate = 0.05;           ///< relative rate along j1 × j2 (none for this elbow), rad/s
  double rate_rel = 0.05;       ///< plus this per rad/s of relative rate (orientation errors)
};

/// Gauss–Newton fit of j1, j2, heading, heading rate minimising, over the samples,
/// (j1ᴱ·j2ᴱ)² / σ_o² + ((ω2ᴱ − ω1ᴱ)·(j1ᴱ × j2ᴱ))² / σ_ω² (j1ᴱ = q1·j1, j2ᴱ = Rz(heading)·q2·j2):
/// the flexion axis (fixed in the upper arm) and the pronation axis (fixed in the forearm) stay
/// perpendicular, and the forearm turns relative to the upper arm about these two axes only.
/// Starts from `guess` (if valid) and from `j1_0`, `j2_0` at 8 headings; keeps the lowest cost.
/// `correlated` consecutive samples count as one in the σ's. Fewer than 50 samples: invalid.
/// The minima of all starts, lowest cost first (distinct ones: local minima exist, e.g. where
/// the motion leaves the fit ambiguous; the caller can test each against more physics).
/// The same fit in slices of bounded work, for a caller that must not stall: `start()` takes the
/// samples, each `step(budget)` runs Levenberg–Marquardt passes until about `budget` sample
/// evaluations are spent (at least one pass: ≤ 2 evaluations per sample), `done()` then
/// `minima()` is what estimate_elbow_axes returns. The work depends on the data only, never on
/// time, so the slices give the same result whatever `budget` is.
class ElbowAxesFit {
 public:
  ElbowAxesFit();
  ~ElbowAxesFit();
  ElbowAxesFit(ElbowAxesFit&&) noexcept;
  ElbowAxesFit& operator=(ElbowAxesFit&&) noexcept;

  /// `all_starts` false: from `guess` alone (when valid; else from all starts), the cheap
  /// refinement of a known minimum.
  void start(const std::vector<ElbowFitSample>& samples, const Vec3& j1_0, const Vec3& j2_0,
             const ElbowAxesEstimate& guess, double correlated, const ElbowFitSigmas& sigmas = {},
             bool all_starts = true);
  /// Returns done().
  bool step(std::size_t budget);
  bool running() const;
  bool done() const;
  /// Sample evaluations spent since start() (the work the fit cost).
  std::size_t evaluations() const;
  const std::vector<ElbowAxesEstimate>& minima() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

std::vector<ElbowAxesEstimate> estimate_elbow_axes(const std::vector<ElbowFitSample>& samples,
                                                   const Vec3& j1_0, const Vec3& j2_0,
                                                   const ElbowAxesEstimate& guess,
                                                   double correlated,
                                                   const ElbowFitSigmas& sigmas = {});

struct ElbowFreeMotionParams {
  double motion_rate = 0.3;          ///< a sample is informative when either segment turns faster, rad/s
  double min_motion_s = 3.0;         ///< informative motion needed before the first fit, s
  double estimate_interval_s = 0.5;  ///< re-fit period while calibrating, s
  /// The fit from all starts (8 headings and the last estimate) at most this often, s; between,
  /// from the last estimate alone (a known minimum refined on the new window).
  double all_starts_interval_s = 8.0;
  /// Work of the fits per sample pair, sample evaluations (ElbowAxesFit::step): a fit runs in
  /// slices over the samples that follow its snapshot, the tracker's cost per sample stays bounded.
  std::size_t fit_budget = 800;
  /// Fit window, s: the filters' relative heading is modelled as drifting linearly within it.
  double window_s = 40.0;
  std::size_t samples_max = 400;     ///< informative samples fitted (thinned evenly beyond)
  double correlation_s = 0.1;        ///< samples closer than this count as one in the σ's, s
  ElbowFitSigmas sigmas;
  /// σ of the lever-arm equation's residual, m/s²: the filters' inclination error × g, the noise
  /// of the differentiated gyro and the trunk's own acceleration.
  double lever_acc_sigma = 0.3;
  /// Its angular accelerations: the least-squares slope of the gyro over ± this many samples.
  int lever_alpha_half_width = 3;
  /// Confident: the worse axis' 1σ and the relative heading's 1σ below these (the two-segment
  /// filter's mounting prior, ArmTrackerParams::mounting_heading_init), rad.
  double axis_sigma_max = 0.05;
  double heading_sigma_max = 0.05;
  /// Plausible: the elbow centre's distance from the flexion axis through the shoulder, fitted
  /// from the accelerations, within this fraction of arm.json's upper-arm length (a length
  /// measured to ±2 cm, the fit's few-% shortening by noise; a wrong local minimum of the axes
  /// fit gives a far-off elbow).
  double length_tolerance = 0.15;
  /// Confident: the upper arm's long axis' 1σ about the flexion axis below this, rad (the filter
  /// starts with that σ on it and refines it from the lever arm; ≈ 9°, where its linearisation
  /// still holds).
  double long_axis_sigma_max = 0.15;
  /// σ of the nominal mounting about the forearm's long axis (the zero of pronation, not
  /// observable from motion; a strap put on by hand, ±15°), rad.
  double pronation_zero_sigma = 0.26;
  /// The two-segment filter starts this far back and replays to the present, s (its mounting,
  /// bias and lever-arm states converge on motion already seen): the fit's window.
  double replay_s = 30.0;
  /// The replay's samples fed per sample pair (0: all at once): the replay is spread over the
  /// next 30/(this − 1) s or so and tracking starts when it has reached the present, the
  /// tracker's cost per sample pair staying below about this many filter updates.
  std::size_t replay_per_sample = 48;
  /// The replay corrects with the accelerometers at every this-many-th sample (the gyros and
  /// the hinge at every one): their σ is dominated by the lever-arm model's error, correlated
  /// over many samples, so half of them carry nearly all the information at half the cost
  /// (bench/README.md, 'Tracker cost').
  std::size_t replay_acc_every = 2;
  /// On this path the two-segment filter's angular accelerations are the least-squares slope of
  /// the gyro over ± this many samples (the scripted path's ±3 leave the white noise in them,
  /// which biases the filter's lever-arm model, and with it the upper arm's mounting about its
  /// flexion axis; at most the tracker's feed delay of half a rest window, so no added latency).
  int alpha_half_width = 8;
};

}  // namespace armtrack::arm
