// armtrack extension of VQF's magnetic disturbance detection: the field must turn as the gyro says.
// Field µT (any unit), sensor frame. See docs/orientation.md, 'What armtrack adds'.
#pragma once

#include "armtrack/core/rotation.hpp"

namespace armtrack::fusion {

struct MagConsistencyParams {
  /// Relative threshold: the field measured now is compared with the field of up to `window` ago
  /// rotated by the gyro; a relative mismatch above this marks a disturbance (0 = test off).
  double th = 0.0;
  double window = 0.5;  ///< s, baseline of the test
  double tau = 0.1;     ///< s, low-pass of the relative mismatch
};

struct MagConsistencyState {
  Quat rel_rot = Quat::Identity();  ///< gyro rotation since the anchor sample
  Vec3 anchor_mag = Vec3::Zero();   ///< the field at the anchor sample
  double anchor_age = -1;           ///< s since the anchor sample; < 0: none yet
  double mismatch_lp = 0;           ///< low-passed relative mismatch
};

/// Accumulates one strapdown step (q_next = q · step) into the rotation since the anchor.
inline void mag_consistency_turn(const Quat& step, MagConsistencyState& s) {
  s.rel_rot = s.rel_rot * step;
}

/// One magnetometer sample: true when the field does not turn as the gyro says.
bool mag_inconsistent(const MagConsistencyParams& p, double ts, const Vec3& mag,
                      MagConsistencyState& s);

}  // namespace armtrack::fusion
