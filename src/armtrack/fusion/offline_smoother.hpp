// Offline forward–backward orientation smoothing of a whole recording, O(N) time and memory.
// See docs/orientation.md, '`armtrack-offline`'.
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
