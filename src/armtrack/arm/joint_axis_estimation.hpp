// Hinge-axis estimation from the gyros of two segments joined by a hinge (Seel, Schauer, Raisch
// 2012): the unit axes j1, j2, each in its own sensor frame, that minimise
// Σ (|ω1 × j1| − |ω2 × j2|)² — the rate of each segment about the directions other than the hinge
// is the same rotation seen from both sides. Rates in rad/s, angles in rad.
#pragma once

#include <limits>
#include <vector>

#include "armtrack/core/rotation.hpp"

namespace armtrack::arm {

struct JointAxisEstimate {
  bool valid = false;
  Vec3 j1 = Vec3::UnitX();  ///< hinge axis in sensor 1's frame (unit; sign not determined)
  Vec3 j2 = Vec3::UnitX();  ///< hinge axis in sensor 2's frame (unit; sign not determined)
  double residual_rms = 0;  ///< RMS of |ω1 × j1| − |ω2 × j2| over the samples, rad/s
  double signal_rms = 0;    ///< RMS of (|ω1 × j1| + |ω2 × j2|) / 2: the non-hinge motion, rad/s
  /// 1σ direction uncertainty of the worse axis from the Gauss–Newton information, rad,
  /// counting `correlated_samples` consecutive samples as one independent one.
  double sigma = std::numeric_limits<double>::infinity();
};

/// Optional second term from the segments' inclinations: the hinge is one line in the earth, so
/// its vertical component seen from both sides agrees, up1·j1 = up2·j2 (up = earth z in each
/// sensor frame, from a 6-D filter; this term also fixes the relative sign of j1 and j2).
struct JointAxisGravity {
  const std::vector<Vec3>* up1 = nullptr;
  const std::vector<Vec3>* up2 = nullptr;
  double gyro_sigma = 0.3;      ///< expected RMS of the gyro term's residual, rad/s
  double gravity_sigma = 0.05;  ///< expected RMS of up1·j1 − up2·j2 (inclination errors), −
};

/// Estimates the axes from paired, bias-corrected gyro samples (same instants). Starts from every
/// pair of sensor axes (both signs) and from `guess` when it is valid, and keeps the lowest cost.
/// Fewer than 20 samples give an invalid estimate.
JointAxisEstimate estimate_joint_axes(const std::vector<Vec3>& w1, const std::vector<Vec3>& w2,
                                      const JointAxisEstimate& guess = {},
                                      double correlated_samples = 1.0,
                                      const JointAxisGravity& gravity = {});

/// The same fit from `guess` only (its signs kept): the local minimum nearest a known estimate,
/// at the cost of one start. Invalid when `guess` is, or with fewer than 20 samples.
JointAxisEstimate refine_joint_axes(const std::vector<Vec3>& w1, const std::vector<Vec3>& w2,
                                    const JointAxisEstimate& guess, double correlated_samples = 1.0,
                                    const JointAxisGravity& gravity = {});

}  // namespace armtrack::arm
