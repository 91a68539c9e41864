// Motions with analytic ground truth (minimum-jerk rotation chains and positions; SI, ENU).
// See docs/simulation.md, 'Motions with analytic truth'.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "armtrack/core/rotation.hpp"

namespace armtrack::sim {

/// Gravity in the earth frame (ENU), m/s².
inline const Vec3 kGravityEnu(0.0, 0.0, -9.80665);

/// A scalar and its first two time derivatives.
struct ScalarState {
  double p = 0.0;  ///< value
  double v = 0.0;  ///< first derivative
  double a = 0.0;  ///< second derivative
};

/// Piecewise minimum-jerk trajectory (zero rate and acceleration at every knot), built move by
/// move from a start value: `MinJerkTrajectory th(0); th.hold(2).move_to(1.57, 1.5).hold(3);`
class MinJerkTrajectory {
 public:
  explicit MinJerkTrajectory(double start_value = 0.0)
      : start_(start_value), end_value_(start_value) {}
  /// Moves to `target` in `duration` s, starting when the previous piece ends.
  MinJerkTrajectory& move_to(double target, double duration);
  /// Stays where it is for `duration` s.
  MinJerkTrajectory& hold(double duration);
  ScalarState at(double t) const;
  double end_time() const { return end_time_; }
  double end_value() const { return end_value_; }

 private:
  struct Piece {
    double t0, duration, from, to;
  };
  double start_;
  double end_value_;
  double end_time_ = 0.0;
  std::vector<Piece> pieces_;
};

/// Kinematic state of a rigid body (the sensor, or a segment) at one instant.
struct RigidState {
  Quat q = Quat::Identity();  ///< body → earth
  Vec3 omega = Vec3::Zero();  ///< angular rate, body frame, rad/s
  Vec3 alpha = Vec3::Zero();  ///< angular acceleration, body frame, rad/s²
  Vec3 pos = Vec3::Zero();    ///< position, earth frame, m
  Vec3 vel = Vec3::Zero();    ///< velocity, earth frame, m/s
  Vec3 acc = Vec3::Zero();    ///< acceleration, earth frame, m/s²
};

/// Specific force an accelerometer at this state measures, body frame: Rᵀ(a − g).
Vec3 specific_force(const RigidState& s);

/// State of a point rigidly attached to a body: at `lever_arm` (body frame, m) from the body's
/// origin, with its own frame rotated by `q_body_point` (point → body). Adds the centripetal and
/// tangential accelerations exactly.
RigidState attached_state(const RigidState& body, const Vec3& lever_arm, const Quat& q_body_point);

class RigidMotion {
 public:
  virtual ~RigidMotion() = default;
  virtual RigidState at(double t) const = 0;
  virtual double duration() const = 0;
};

/// q(t) = q0 ⊗ R(u₁, θ₁(t)) ⊗ R(u₂, θ₂(t)) ⊗ …: each axis u_i is fixed in the frame produced by
/// the rotations before it (intrinsic rotations), so "about x, then about the new y" is
/// `add_rotation(UnitX, θ1).add_rotation(UnitY, θ2)`. Position: one MinJerkTrajectory per ENU
/// axis (default: at rest at `pos0`).
class RotationChainMotion : public RigidMotion {
 public:
  explicit RotationChainMotion(Quat q0 = Quat::Identity(), Vec3 pos0 = Vec3::Zero());
  RotationChainMotion& add_rotation(const Vec3& axis, MinJerkTrajectory angle);
  RotationChainMotion& set_position(std::array<MinJerkTrajectory, 3> xyz);
  RigidState at(double t) const override;
  double duration() const override;

 private:
  Quat q0_;
  Vec3 pos0_;
  std::vector<std::pair<Vec3, MinJerkTrajectory>> chain_;
  std::array<MinJerkTrajectory, 3> pos_;
  bool has_pos_ = false;
};

/// A body motion seen at a point attached to it (e.g. a sensor held 6 cm from the wrist).
class AttachedMotion : public RigidMotion {
 public:
  AttachedMotion(std::shared_ptr<const RigidMotion> body, Vec3 lever_arm,
                 Quat q_body_point = Quat::Identity());
  RigidState at(double t) const override;
  double duration() const override { return body_->duration(); }

 private:
  std::shared_ptr<const RigidMotion> body_;
  Vec3 lever_arm_;
  Quat q_body_point_;
};

}  // namespace armtrack::sim
