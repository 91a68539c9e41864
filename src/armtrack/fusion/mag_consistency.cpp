#include "armtrack/fusion/mag_consistency.hpp"

#include <algorithm>

#include "armtrack/fusion/lowpass.hpp"

namespace armtrack::fusion {

bool mag_inconsistent(const MagConsistencyParams& p, double ts, const Vec3& mag,
                      MagConsistencyState& s) {
  // Smallest anchor norm divided by (the field is never this weak; guards a zero anchor).
  constexpr double kMinAnchorNorm = 1e-9;
  if (s.anchor_age < 0 || s.anchor_age >= p.window) {
    s.anchor_mag = mag;
    s.anchor_age = 0;
    s.rel_rot = Quat::Identity();
  } else {
    s.anchor_age += ts;
    const Vec3 predicted = s.rel_rot.conjugate() * s.anchor_mag;
    const double r = (mag - predicted).norm() / std::max(s.anchor_mag.norm(), kMinAnchorNorm);
    s.mismatch_lp += gain_from_tau(p.tau, ts) * (r - s.mismatch_lp);
  }
  return s.mismatch_lp > p.th;
}

}  // namespace armtrack::fusion
