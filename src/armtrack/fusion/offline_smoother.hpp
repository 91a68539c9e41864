// Offline (forward–backward) orientation smoothing for recorded sessions. Needs the whole
// recording; costs a few passes over it, O(N) time and memory.
//
// 1. Gyro bias: the online filter runs forward and backward in time (gyro negated); the two bias
//    estimates are fused with their covariances (a two-filter smoother).
// 2. Strapdown integration with that bias gives a quasi-inertial frame that drifts only slowly.
// 3. Inclination: the accelerometer, rotated into that frame, is low-pass filtered without phase
// lag
//    (forward and backward). The shortest rotation taking the result to +z corrects each sample.
// 4. Heading (with magnetometer): the heading offset of the forward and backward online passes
//    (with their magnetic-disturbance rejection) relative to the smoothed 6-D estimate, weighted by
//    each pass's inverse heading variance (heading.enabled) or convergence time, and averaged with
//    a two-sided exponential window.
#pragma once

#include <string>
#include <vector>

#include "armtrack/fusion/armtrack_filter.hpp"
#include "armtrack/fusion/batch.hpp"

namespace armtrack::fusion {

/// The online filter of the two passes: armtrack_params() with a slower heading correction
/// (heading.rw_dps 0.006 °/√s, ≈ τ 30 s) — the two-sided average removes the lag that the faster
/// gain is there to reduce online, and keeps more of the averaging.
VqfParams smoother_online_params();

struct SmootherParams {
  VqfParams online = smoother_online_params();  ///< the filter of the forward and backward passes
  double tau_acc = 3.0;  ///< s, time constant of the zero-phase inclination low-pass
  double tau_mag = 9.0;  ///< s, time constant of the two-sided heading average
};

/// Names of the offline estimators ("armtrack-offline").
std::vector<std::string> offline_names();

/// Runs the offline estimator `name` (one of offline_names()).
BatchResult smooth(const std::string& name, const ImuSeries& series, bool use_mag,
                   const Progress& progress = {});
/// The smoother with explicit parameters.
BatchResult smooth(const SmootherParams& params, const ImuSeries& series, bool use_mag,
                   const Progress& progress = {});

}  // namespace armtrack::fusion
