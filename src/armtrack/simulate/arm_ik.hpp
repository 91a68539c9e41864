// Kinematics of the simulated two-segment arm (sim::ArmJoints, sim/arm_session.hpp) for scripted
// patients: where the elbow and the hook tip are for given joint coordinates, and the inverse —
// the joints that put the hook tip at a point. Body frame (origin shoulder centre, x right,
// y forward, z up), m and rad.
#pragma once

#include <optional>

#include "armtrack/core/rotation.hpp"
#include "armtrack/sim/arm_session.hpp"

namespace armtrack::simulate {

struct ArmLengths {
  double upper_arm_m = 0.3;  ///< shoulder → elbow centre
  double forearm_m = 0.33;   ///< elbow centre → hook tip
};

/// Elbow centre and hook tip of `joints` (the chain of ArmSession::truth).
Vec3 elbow_position(const sim::ArmJoints& joints, const ArmLengths& arm);
Vec3 hook_position(const sim::ArmJoints& joints, const ArmLengths& arm);

/// Joint ranges a solution must stay in, rad, for a right arm (a left arm mirrors them). The
/// humerus' rotation about its own axis is bounded as plane + axial: in the ISB Y–X–Y sequence the
/// axial angle alone is measured from the plane of elevation, so near the hanging arm the plane
/// and the axial angle can be large and cancel.
struct JointLimits {
  double plane_min = -3.05;    ///< plane of elevation (−175°: elbow out and behind the body)
  double plane_max = 2.35;     ///< (135°: across the body)
  double elevation_max = 2.6;  ///< 150°
  double rotation_max = 1.75;  ///< |plane + axial| ≤ 100°
  double flexion_min = 0.087;  ///< 5°: a fully straight elbow leaves the axial rotation undefined
  double flexion_max = 2.5;    ///< 145°
};

/// The joints that put the hook tip at `tip`. The elbow flexion follows from |tip| (law of
/// cosines); the elbow lies on a circle about the shoulder–tip line, and the natural choice is
/// the point of that circle nearest to `elbow_direction` (body frame; default: down and 20° out to
/// the arm's side — the upper arm hangs, slightly abducted, as gravity lets it); plane, elevation
/// and axial rotation follow from the elbow and tip positions, the plane and axial angle taken
/// within ±180° of `keep`'s (a move does not swing round the long way). Pronation and the hook
/// opening are copied from `keep`. nullopt if the tip is out of reach or a joint would leave `limits`.
/// `side` is +1 for a right arm, −1 for a left arm.
std::optional<sim::ArmJoints> reach_joints(const Vec3& tip, const ArmLengths& arm,
                                           const sim::ArmJoints& keep = {}, double side = 1.0,
                                           std::optional<Vec3> elbow_direction = std::nullopt,
                                           const JointLimits& limits = {});

/// Table-top mode: the upper arm held in sim's table-top posture (elbow on its pivot), the
/// forearm pointing from the pivot towards `tip` (the tip itself lands on that ray, forearm length
/// from the pivot: a point above the table arc is reached by lifting the hand). Pronation and
/// the hook opening are copied from `keep`; nullopt if the elbow or the humeral rotation would
/// leave `limits`. Right arm.
std::optional<sim::ArmJoints> table_top_joints(const Vec3& tip, const ArmLengths& arm,
                                               const sim::ArmJoints& keep = {},
                                               const JointLimits& limits = {});

}  // namespace armtrack::simulate
