// The BROAD benchmark's error metrics (Laidig et al., Data 6(7), 2021): total, heading and
// inclination RMSE of e = q_est ⊗ q_ref* (earth frame). See docs/orientation.md, 'Command line'.
#pragma once

#include <vector>

#include "armtrack/core/rotation.hpp"

namespace armtrack::fusion {

struct ErrorRmse {
  double total = 0;         ///< rad
  double heading = 0;       ///< rad
  double inclination = 0;   ///< rad
  std::size_t samples = 0;  ///< scored samples (movement and a valid reference)
};

/// Circular mean of the signed heading error over the scored samples, rad.
double mean_heading_offset(const std::vector<Quat>& est, const std::vector<Quat>& ref,
                           const std::vector<bool>& scored);

/// RMSE of the errors over the samples with `scored` true and a finite reference. With
/// `remove_heading_offset` the estimate is first rotated about earth z by −mean_heading_offset.
ErrorRmse broad_rmse(const std::vector<Quat>& est, const std::vector<Quat>& ref,
                     const std::vector<bool>& scored, bool remove_heading_offset);

}  // namespace armtrack::fusion
