// The strapdown step of a gyro sample: the exact rotation of a constant rate over one sample, and
// (armtrack extension, VqfParams::coning_correction) its two-sample coning-corrected variant.
// Rates rad/s, sample period s, q_next = q · step.
#pragma once

#include <cmath>

#include "armtrack/core/rotation.hpp"

namespace armtrack::fusion {

/// Exact quaternion of a gyro step; series for the small angles of normal sample rates.
inline Quat gyro_step(const Vec3& w, double ts) {
  // (angle/2)² below which the series is used (its truncation error h2³/720 < 2e-15).
  constexpr double kSeriesMaxHalfAngle2 = 1e-4;
  const double n2 = w.squaredNorm();
  const double h2 = 0.25 * n2 * ts * ts;  // (angle/2)²
  double c, k;
  if (h2 < kSeriesMaxHalfAngle2) {
    c = 1.0 - h2 / 2.0 + h2 * h2 / 24.0;
    k = 0.5 * ts * (1.0 - h2 / 6.0 + h2 * h2 / 120.0);
  } else {
    const double n = std::sqrt(n2);
    c = std::cos(0.5 * n * ts);
    k = std::sin(0.5 * n * ts) / n;
  }
  return Quat(c, k * w.x(), k * w.y(), k * w.z());
}

/// The previous step's rotation vector, α = ω·Ts, rad.
struct ConingState {
  Vec3 prev_alpha = Vec3::Zero();
};

/// Two-sample coning correction (Bortz): with the rate varying linearly over the last two
/// samples, the rotation vector of this step is α + (α_prev × α)/12, which removes the drift of
/// fast multi-axis rotation.
inline Quat coning_step(const Vec3& w, double ts, ConingState& s) {
  const Vec3 alpha = w * ts;
  const Quat step = quat_from_rotvec(alpha + s.prev_alpha.cross(alpha) / 12.0);
  s.prev_alpha = alpha;
  return step;
}

}  // namespace armtrack::fusion
