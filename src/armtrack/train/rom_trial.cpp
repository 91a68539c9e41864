// Range of motion: one sweep of a joint angle (ISB angles of ArmPose::joints, deg). The range is
// the largest minus the smallest angle of the trial; the trial succeeds once the range reaches the
// target and the joint has come back half-way, or if the range reached it by the time limit.
#include <algorithm>
#include <cmath>

#include "armtrack/core/units.hpp"
#include "armtrack/train/exercises.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::train {
namespace {

using units::deg_to_rad;
using units::rad_to_deg;

/// Below this elevation the plane of elevation is ill-defined and every plane counts.
constexpr double kAnyPlaneBelow = deg_to_rad(20.0);
/// A shoulder sample counts for flexion / abduction within this of the movement's plane.
constexpr double kPlaneWindow = deg_to_rad(45.0);

double wrap(double a) {
  return std::remainder(a, 2.0 * units::kPi);
}

class RomTrial final : public Trial {
 public:
  explicit RomTrial(TrialStart start)
      : Trial(std::move(start)),
        movement_(geometry().movement.value_or(RomMovement::kElbowFlexion)),
        last_t_(start_s()) {}

 private:
  /// The swept angle, deg, or NaN when the pose is outside the movement's plane.
  double angle_deg(const arm::JointAngles& j) const {
    if (movement_ == RomMovement::kElbowFlexion) return rad_to_deg(j.elbow_flexion);
    const double plane =
        movement_ == RomMovement::kShoulderFlexion ? 0.0 : -workspace().side() * units::kPi / 2.0;
    if (j.shoulder_elevation < kAnyPlaneBelow ||
        std::abs(wrap(j.shoulder_plane - plane)) <= kPlaneWindow)
      return rad_to_deg(j.shoulder_elevation);
    return kNaN;
  }

  void step(const arm::ArmPose& pose) override {
    set_phase(Phase::kSweep);
    const double a = angle_deg(pose.joints);
    if (std::isnan(a)) {
      angle_path_.add(pose.t, last_t_, 0.0);
      last_t_ = pose.t;
      return;
    }
    if (std::isnan(min_)) {
      min_ = max_ = a;
    } else {
      angle_path_.add(pose.t, last_t_, std::abs(a - last_));
    }
    last_ = a;
    last_t_ = pose.t;
    min_ = std::min(min_, a);
    max_ = std::max(max_, a);
    if (reached() && a <= max_ - 0.5 * (max_ - min_)) finish(Outcome::kSuccess);
  }

  bool reached() const { return !std::isnan(min_) && max_ - min_ >= geometry().target_deg; }

  Outcome on_time_limit() const override {
    return reached() ? Outcome::kSuccess : Outcome::kTimeout;
  }

  void fill_metrics(TrialResult& r) const override {
    r.rom_deg = std::isnan(min_) ? kNaN : max_ - min_;
    r.sparc = angle_path_.sparc();
  }

  RomMovement movement_;
  MovementRecord angle_path_;  ///< deg: speeds in deg/s, only its smoothness is reported
  double min_ = kNaN;
  double max_ = kNaN;
  double last_ = kNaN;
  double last_t_ = 0.0;
};

}  // namespace

std::unique_ptr<Trial> make_rom_trial(TrialStart start) {
  return std::make_unique<RomTrial>(std::move(start));
}

}  // namespace armtrack::train
