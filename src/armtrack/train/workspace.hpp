// The patient's reachable workspace in the body frame (origin shoulder centre, x right, y forward,
// z up; m), free-space or table-top. See docs/training.md, 'Body frame and workspace'.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "armtrack/core/rotation.hpp"

namespace armtrack::arm {
struct ArmConfig;
}

namespace armtrack::train {

class Prng;

enum class WorkspaceMode : std::uint8_t {
  kFreeSpace,  ///< two IMUs: upper arm and forearm; reach = upper arm + forearm length
  kTableTop,   ///< one IMU on the forearm; elbow on a fixed pivot; reach = forearm length
};

class Workspace {
 public:
  /// Two segments about the fixed shoulder. `left_arm` mirrors everything about x = 0.
  static Workspace free_space(double upper_arm_m, double forearm_m, bool left_arm = false);
  /// The forearm about the elbow pivot `pivot` (body frame, m); default: default_pivot().
  static Workspace table_top(double upper_arm_m, double forearm_m,
                             std::optional<Vec3> pivot = std::nullopt, bool left_arm = false);
  /// Elbow on the armrest with the upper arm flexed 20° forward from hanging:
  /// L_ua · (0, sin 20°, −cos 20°).
  static Vec3 default_pivot(double upper_arm_m);

  WorkspaceMode mode() const { return mode_; }
  double upper_arm_m() const { return upper_arm_m_; }
  double forearm_m() const { return forearm_m_; }
  /// +1 for a right arm, −1 for a left arm (the sign of "towards the arm's side" in x).
  double side() const { return side_; }
  /// Centre of the reachable sphere: the shoulder (origin) or the elbow pivot.
  const Vec3& centre() const { return centre_; }
  /// Radius of the reachable sphere, m: upper arm + forearm (free-space) or forearm (table-top).
  double reach() const { return reach_; }
  /// Hook-tip start position between trials: forearm horizontal, pointing forward, from the
  /// hanging upper arm (free-space) or from the pivot (table-top). It lies on the table.
  const Vec3& home() const { return home_; }
  /// Radius of the start zone around home(), m.
  double home_radius() const { return 0.06; }
  /// Height of the table plane, m: the hook-tip height at home; objects rest with their grasp
  /// point in this plane.
  double table_z() const { return home_.z(); }
  /// Longest lateral coordinate on the table that stays reachable (|s| ≤ table_span()), m.
  double table_span() const { return table_span_; }
  /// Point on the table at lateral coordinate s (m, positive towards the arm's side, 0 = home):
  /// the line through home parallel to x (free-space) or the arc of forearm radius about the
  /// pivot, s its arc length (table-top).
  Vec3 table_point(double s) const;
  /// Lateral coordinate of any point (inverse of table_point in the table plane), m.
  double lateral(const Vec3& p) const;
  /// Height above the table plane, m.
  double height(const Vec3& p) const { return p.z() - table_z(); }
  /// A reach target for `fraction` of the reach: free-space at distance fraction·reach from the
  /// shoulder in a comfortable cone in front (azimuth −20…45° towards the arm's side, elevation
  /// −40…10°) and at least 0.1 m from home; table-top on the table arc, fraction·forearm from home.
  Vec3 reach_target(double fraction, Prng& prng) const;

  nlohmann::json to_json() const;

 private:
  WorkspaceMode mode_ = WorkspaceMode::kFreeSpace;
  double upper_arm_m_ = 0.0;
  double forearm_m_ = 0.0;
  double side_ = 1.0;
  Vec3 centre_ = Vec3::Zero();
  double reach_ = 0.0;
  Vec3 home_ = Vec3::Zero();
  double table_span_ = 0.0;
};

/// The workspace of an arm.json's segment lengths in `mode` (table-top: about its elbow pivot,
/// ArmConfig::elbow_pivot()).
Workspace workspace_from_config(const arm::ArmConfig& config, WorkspaceMode mode);

std::string_view workspace_mode_name(WorkspaceMode mode);
/// The mode workspace_mode_name() names; empty for any other text.
std::optional<WorkspaceMode> workspace_mode_from_name(std::string_view name);

}  // namespace armtrack::train
