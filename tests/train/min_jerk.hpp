// Minimum-jerk profiles (Flash & Hogan 1985) for the exercise-engine tests.
#pragma once

#include <algorithm>

namespace armtrack::train::testing {

/// Position fraction at normalised time tau ∈ [0, 1]: 10τ³ − 15τ⁴ + 6τ⁵.
inline double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
}
/// Its speed profile in units of distance / duration: 30τ² − 60τ³ + 30τ⁴ (peak 1.875 at τ = ½).
inline double min_jerk_speed(double tau) {
  return 30.0 * tau * tau - 60.0 * tau * tau * tau + 30.0 * tau * tau * tau * tau;
}

}  // namespace armtrack::train::testing
