#include "armtrack/train/workspace.hpp"

#include <cmath>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/train/prng.hpp"

namespace armtrack::train {
namespace {

using units::deg_to_rad;

/// Share of the reach used for the free-space table line (keeps the arm short of full extension).
constexpr double kTableReachShare = 0.9;
/// Half-angle of the table-top arc the forearm may sweep, rad.
constexpr double kTableArcHalfAngle = deg_to_rad(60.0);
constexpr double kMinReachMove = 0.1;  // m, shortest home → target distance (free-space)

}  // namespace

Workspace Workspace::free_space(double upper_arm_m, double forearm_m, bool left_arm) {
  Workspace w;
  w.mode_ = WorkspaceMode::kFreeSpace;
  w.upper_arm_m_ = upper_arm_m;
  w.forearm_m_ = forearm_m;
  w.side_ = left_arm ? -1.0 : 1.0;
  w.centre_ = Vec3::Zero();
  w.reach_ = upper_arm_m + forearm_m;
  w.home_ = Vec3(0.0, forearm_m, -upper_arm_m);
  const double r = kTableReachShare * w.reach_;
  w.table_span_ = std::sqrt(std::max(0.0, r * r - w.home_.squaredNorm()));
  return w;
}

Vec3 Workspace::default_pivot(double upper_arm_m) {
  return arm::ArmConfig::default_elbow_pivot(upper_arm_m);
}

Workspace Workspace::table_top(double upper_arm_m, double forearm_m, std::optional<Vec3> pivot,
                               bool left_arm) {
  Workspace w;
  w.mode_ = WorkspaceMode::kTableTop;
  w.upper_arm_m_ = upper_arm_m;
  w.forearm_m_ = forearm_m;
  w.side_ = left_arm ? -1.0 : 1.0;
  w.centre_ = pivot.value_or(default_pivot(upper_arm_m));
  w.reach_ = forearm_m;
  w.home_ = w.centre_ + Vec3(0.0, forearm_m, 0.0);
  w.table_span_ = forearm_m * kTableArcHalfAngle;
  return w;
}

Vec3 Workspace::table_point(double s) const {
  if (mode_ == WorkspaceMode::kFreeSpace) return home_ + Vec3(side_ * s, 0.0, 0.0);
  const double a = s / forearm_m_;
  return centre_ + forearm_m_ * Vec3(side_ * std::sin(a), std::cos(a), 0.0);
}

double Workspace::lateral(const Vec3& p) const {
  if (mode_ == WorkspaceMode::kFreeSpace) return side_ * (p.x() - home_.x());
  return forearm_m_ * std::atan2(side_ * (p.x() - centre_.x()), p.y() - centre_.y());
}

Vec3 Workspace::reach_target(double fraction, Prng& prng) const {
  if (mode_ == WorkspaceMode::kTableTop) {
    // Chord fraction·forearm from home on the arc: angle 2·asin(fraction / 2).
    const double angle = 2.0 * std::asin(std::min(fraction, 1.0) / 2.0);
    return table_point(prng.sign() * angle * forearm_m_);
  }
  const double d = fraction * reach_;
  Vec3 p = home_;
  for (int attempt = 0; attempt < 32; ++attempt) {
    const double az = deg_to_rad(prng.uniform(-20.0, 45.0));
    const double el = deg_to_rad(prng.uniform(-40.0, 10.0));
    p = d * Vec3(side_ * std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el));
    if ((p - home_).norm() >= kMinReachMove) break;
  }
  return p;
}

nlohmann::json Workspace::to_json() const {
  auto v = [](const Vec3& p) { return nlohmann::json::array({p.x(), p.y(), p.z()}); };
  return {{"mode", workspace_mode_name(mode_)},
          {"upper_arm_m", upper_arm_m_},
          {"forearm_m", forearm_m_},
          {"side", side_ > 0 ? "right" : "left"},
          {"centre", v(centre_)},
          {"reach_m", reach_},
          {"home", v(home_)},
          {"home_radius_m", home_radius()},
          {"table_z_m", table_z()},
          {"table_span_m", table_span_}};
}

Workspace workspace_from_config(const arm::ArmConfig& config, WorkspaceMode mode) {
  return mode == WorkspaceMode::kTableTop
             ? Workspace::table_top(config.upper_arm.length_m, config.forearm.length_m,
                                    config.elbow_pivot())
             : Workspace::free_space(config.upper_arm.length_m, config.forearm.length_m);
}

std::string_view workspace_mode_name(WorkspaceMode mode) {
  return mode == WorkspaceMode::kTableTop ? "table_top" : "free_space";
}

std::optional<WorkspaceMode> workspace_mode_from_name(std::string_view name) {
  for (WorkspaceMode m : {WorkspaceMode::kFreeSpace, WorkspaceMode::kTableTop})
    if (name == workspace_mode_name(m)) return m;
  return std::nullopt;
}

}  // namespace armtrack::train
