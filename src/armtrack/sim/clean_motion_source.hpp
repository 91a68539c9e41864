// A deterministic BoardSource with clean physics and no sensor errors, for tests and the demo.
// See docs/simulation.md, 'Device models'.
#pragma once

#include "armtrack/core/rotation.hpp"
#include "armtrack/sim/board_source.hpp"

namespace armtrack::sim {

struct CleanMotionParams {
  int imu_count = 1;
  Vec3 axis = Vec3(0.3, 0.5, 0.8).normalized();  ///< rotation axis, sensor frame
  double amplitude_dps = 60.0;                   ///< peak rate, °/s
  double period_s = 4.0;                         ///< of the rate's sinusoid
  double temp_c = 31.5;                          ///< die temperature, °C
  double cable_mean_mm = 60.0;                   ///< magnet position, mm
  double cable_swing_mm = 25.0;                  ///< ± swing, mm, period 3 s
  double duration_s = 1e300;                     ///< endless by default
};

class CleanMotionSource final : public BoardSource {
 public:
  explicit CleanMotionSource(CleanMotionParams p = {}) : p_(p) {}
  int imu_count() const override { return p_.imu_count; }
  BoardReading sample(double t) override;
  double duration() const override { return p_.duration_s; }
  /// Orientation sensor → earth at t (starts level: sensor z up).
  Quat orientation(double t) const;

 private:
  CleanMotionParams p_;
};

}  // namespace armtrack::sim
