#include "armtrack/sim/arm_session.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "armtrack/core/units.hpp"

namespace armtrack::sim {
namespace {

using units::deg_to_rad;
constexpr double kG = units::kStandardGravity;

/// Minimum-jerk profile s(τ) on [0, 1] and its first two derivatives with respect to τ.
void min_jerk(double tau, double& s, double& ds, double& dds) {
  const double t2 = tau * tau, t3 = t2 * tau;
  s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
  ds = t2 * (30.0 - 60.0 * tau + 30.0 * t2);
  dds = tau * (60.0 - 180.0 * tau + 120.0 * t2);
}

Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
}

/// The right shoulder centre relative to the hip pivot the trunk leans about, trunk frame, m.
const Vec3 kShoulderFromHip(0.18, 0.0, 0.45);
/// Grid of the integrated hip travel, s.
constexpr double kHipStep = 0.01;

}  // namespace

/// Writes the keyframe script of a session: the start protocol, then the exercise blocks.
class ArmScriptBuilder {
 public:
  ArmScriptBuilder(ArmSession& s, std::mt19937_64& rng) : s_(s), rng_(rng) {
    s_.keys_.push_back({0.0, ArmJoints{}});
  }

  double now() const { return s_.keys_.back().t; }
  const ArmJoints& last() const { return s_.keys_.back().j; }
  /// One uniform draw. Draws are sequenced one statement each: where several were the arguments
  /// of one call their order was the compiler's (gcc right to left, clang left to right) and a
  /// clang build simulated other sessions; they are now drawn in gcc's order, so every figure
  /// measured before stays.
  double uni(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double deg(double lo, double hi) { return deg_to_rad(uni(lo, hi)); }

  void hold(double seconds) { s_.keys_.push_back({now() + seconds, last()}); }

  /// Minimum-jerk move to `target` taking at least `seconds`, slowed so that the peak rate of
  /// the forearm (sum of all joint rates, an upper bound) stays below max_rate_dps.
  void move(const ArmJoints& target, double seconds) {
    double sum = 0.0;
    for (int i = 0; i < ArmJoints::kHookMm; ++i) sum += std::abs(target.q[i] - last().q[i]);
    const double limit = deg_to_rad(s_.params_.max_rate_dps);
    seconds = std::max(seconds, 1.875 * sum / limit);  // peak of the min-jerk rate = 1.875·Δ/T
    s_.keys_.push_back({now() + seconds, target});
  }

  /// A move back to a fresh rest pose taking at least uni(lo, hi) s (drawn before the pose: the
  /// order gcc evaluated `move(rest_pose(), uni(lo, hi))`'s arguments in).
  void move_to_rest(double lo, double hi) {
    const double seconds = uni(lo, hi);
    move(rest_pose(), seconds);
  }

  ArmJoints rest_pose() {
    ArmJoints r;
    r.q[ArmJoints::kPlane] = deg(-10, 10);
    r.q[ArmJoints::kElevation] = deg(0, 6);
    r.q[ArmJoints::kAxial] = deg(-8, 8);
    r.q[ArmJoints::kFlexion] = deg(2, 18);
    r.q[ArmJoints::kPronation] = deg(-10, 10);
    return r;
  }

  void block_begin(const std::string& name, bool exercise) {
    s_.blocks_.push_back({name, now(), 0.0, exercise});
  }
  void block_end() { s_.blocks_.back().t1 = now(); }

  void start_protocol() {
    block_begin("npose", false);
    hold(5.0);
    block_end();
    block_begin("elbow-cycles", false);
    for (int i = 0; i < 3; ++i) {
      ArmJoints f;
      f.q[ArmJoints::kFlexion] = deg(100, 130);
      const double T = uni(1.0, 1.4);
      move(f, T);
      hold(0.2);
      move(ArmJoints{}, T);
      hold(0.3);
    }
    block_end();
    block_begin("shoulder-cycles", false);
    for (int i = 0; i < 2; ++i) {
      ArmJoints f;
      f.q[ArmJoints::kElevation] = deg(80, 100);
      const double T = uni(1.4, 1.8);
      move(f, T);
      hold(0.3);
      move(ArmJoints{}, T);
      hold(0.3);
    }
    block_end();
    block_begin("rest", false);
    hold(2.5);
    block_end();
  }

  /// Forearm resting on the table pointing forward (5 s), three forearm lifts (the hand 30–40°
  /// up and back down onto the table, the elbow on its pivot), then the forearm swung 25° out to
  /// the arm's side on the table and a rest there (away from the exercises' start zone, so the
  /// first trial starts when the patient comes back to it, not while the tracker calibrates).
  void table_top_protocol() {
    s_.keys_.front().j = table_top_home();
    block_begin("table-still", false);
    hold(5.0);
    block_end();
    block_begin("forearm-lifts", false);
    for (int i = 0; i < 3; ++i) {
      ArmJoints f = table_top_home();
      f.q[ArmJoints::kFlexion] += deg(30, 40);
      const double T = uni(0.8, 1.2);
      move(f, T);
      hold(0.2);
      move(table_top_home(), T);
      hold(0.3);
    }
    block_end();
    block_begin("rest", false);
    ArmJoints aside = table_top_home();
    const double a = deg_to_rad(-25.0);
    aside.q[ArmJoints::kAxial] = a;
    // Still flat on the table: sin 20°·cos a·sin f = cos 20°·cos f.
    aside.q[ArmJoints::kFlexion] =
        std::atan2(std::cos(kTableTopElevationRad), std::sin(kTableTopElevationRad) * std::cos(a));
    move(aside, 1.0);
    hold(2.5);
    block_end();
  }

  void hook_to(double mm, double seconds) {
    ArmJoints j = last();
    j.q[ArmJoints::kHookMm] = mm;
    move(j, seconds);
  }

  void reach_cup() {
    ArmJoints reach;
    reach.q[ArmJoints::kPlane] = deg(-40, 10);
    reach.q[ArmJoints::kElevation] = deg(45, 75);
    reach.q[ArmJoints::kAxial] = deg(-10, 20);
    reach.q[ArmJoints::kFlexion] = deg(15, 45);
    reach.q[ArmJoints::kPronation] = deg(-20, 20);
    reach.q[ArmJoints::kHookMm] = uni(45, 75);
    move(reach, uni(1.0, 1.6));
    const double grip_s = uni(0.4, 0.7);  // drawn before the opening (see ArmScriptBuilder)
    hook_to(uni(25, 38), grip_s);         // grip the cup
    ArmJoints lift = last();
    lift.q[ArmJoints::kElevation] += deg(5, 15);
    lift.q[ArmJoints::kFlexion] += deg(10, 30);
    lift.q[ArmJoints::kPlane] += deg(-15, 15);
    move(lift, uni(0.8, 1.2));
    hold(uni(0.3, 0.8));
    move(reach, uni(0.8, 1.2));
    const double release_s = uni(0.3, 0.6);
    hook_to(uni(45, 70), release_s);  // release
    ArmJoints back = rest_pose();
    move(back, uni(1.0, 1.5));  // closes the hook on the way back
  }

  void hand_to_mouth() {
    ArmJoints m;
    m.q[ArmJoints::kPlane] = deg(-20, 10);
    m.q[ArmJoints::kElevation] = deg(20, 45);
    m.q[ArmJoints::kAxial] = deg(10, 40);
    m.q[ArmJoints::kFlexion] = deg(115, 135);
    m.q[ArmJoints::kPronation] = deg(20, 60);
    // Holding a spoon or a cup: the hook is closed on it or open around it.
    m.q[ArmJoints::kHookMm] = uni(0, 1) < 0.4 ? 0.0 : uni(10, 30);
    move(m, uni(1.1, 1.6));
    hold(uni(0.6, 1.2));
    move_to_rest(1.1, 1.6);
  }

  void lateral_reach() {
    ArmJoints l;
    l.q[ArmJoints::kPlane] = deg(-100, -75);
    l.q[ArmJoints::kElevation] = deg(55, 85);
    l.q[ArmJoints::kAxial] = deg(-20, 20);
    l.q[ArmJoints::kFlexion] = deg(5, 30);
    l.q[ArmJoints::kPronation] = deg(-15, 15);
    move(l, uni(1.3, 1.8));
    const double open_s = uni(0.4, 0.7);
    hook_to(uni(30, 60), open_s);
    hold(uni(0.2, 0.6));
    hook_to(0.0, uni(0.4, 0.7));
    move_to_rest(1.3, 1.8);
  }

  void pronation_supination() {
    ArmJoints p;
    p.q[ArmJoints::kPlane] = deg(-15, 15);
    p.q[ArmJoints::kElevation] = deg(5, 20);
    p.q[ArmJoints::kAxial] = deg(-10, 10);
    p.q[ArmJoints::kFlexion] = deg(80, 100);
    move(p, uni(0.9, 1.3));
    const double amp = deg(50, 80);
    for (int i = 0; i < 3; ++i) {
      ArmJoints a = last();
      a.q[ArmJoints::kPronation] = amp;
      a.q[ArmJoints::kHookMm] = i == 1 ? uni(20, 40) : 0.0;
      move(a, uni(0.6, 1.0));
      a.q[ArmJoints::kPronation] = -amp;
      move(a, uni(0.8, 1.2));
    }
    move_to_rest(0.9, 1.3);
  }

  /// Elbow flexion to 60–140° and back, the forearm turning a little on the way.
  void elbow_flexion() {
    ArmJoints f = last();
    f.q[ArmJoints::kFlexion] = deg(60, 140);
    f.q[ArmJoints::kPronation] = deg(-30, 30);
    move(f, uni(0.8, 1.4));
    hold(uni(0.1, 0.8));
    move_to_rest(0.8, 1.4);
  }

  /// The forearm turned once to one side and back (a door handle, a key), elbow bent.
  void forearm_rotation() {
    ArmJoints r = last();
    r.q[ArmJoints::kFlexion] = deg(60, 100);
    r.q[ArmJoints::kElevation] = deg(5, 35);
    move(r, uni(0.8, 1.2));
    const double sign = uni(0, 1) < 0.5 ? -1 : 1;
    r.q[ArmJoints::kPronation] = sign * deg(40, 80);
    move(r, uni(0.6, 1.0));
    hold(uni(0.1, 0.5));
    move_to_rest(0.9, 1.3);
  }

  /// One movement: 0 cup reach, 1 hand to mouth, 2 lateral reach, 3 pronation/supination,
  /// 4 elbow flexion, 5 forearm rotation.
  void movement(int type) {
    switch (type) {
      case 0:
        reach_cup();
        break;
      case 1:
        hand_to_mouth();
        break;
      case 2:
        lateral_reach();
        break;
      case 3:
        pronation_supination();
        break;
      case 4:
        elbow_flexion();
        break;
      default:
        forearm_rotation();
        break;
    }
  }

  /// Ordinary movement in random order (reaches, hand to mouth, elbow flexion, forearm rotation)
  /// with rests of 1–3.5 s: the free-motion session's blocks.
  void everyday_block() {
    const double t_end = now() + s_.params_.block_s;
    block_begin("everyday", true);
    while (now() < t_end - 9.0) {
      hold(uni(1.0, 3.5));
      // Elbow flexion twice as often as the others.
      static const int kinds[] = {0, 1, 2, 4, 4, 5};
      movement(kinds[std::uniform_int_distribution<int>(0, 5)(rng_)]);
    }
    hold(std::max(0.5, t_end - now()));
    block_end();
  }

  void exercise_block(int type) {
    static const char* names[] = {"reach-cup", "hand-to-mouth", "lateral-reach",
                                  "pronation-supination"};
    const double t_end = now() + s_.params_.block_s;
    block_begin(names[type], true);
    move(rest_pose(), 1.0);
    while (now() < t_end - 12.0) {
      hold(uni(2.0, 3.5));  // rest between movements
      movement(type);
    }
    hold(std::max(0.5, t_end - now()));
    block_end();
  }

 private:
  ArmSession& s_;
  std::mt19937_64& rng_;
};

ArmSession::ArmSession(const ArmSessionParams& params) : params_(params) {
  std::mt19937_64 rng(params.seed * 0x9E3779B97F4A7C15ull + 17);
  ArmScriptBuilder b(*this, rng);
  length_[kUpperArm] = b.uni(0.27, 0.33);
  length_[kForearm] = b.uni(0.30, 0.37);  // elbow → hook tip on the prosthesis
  const double max_err = deg_to_rad(params.mounting_error_deg);
  for (int s = 0; s < 2; ++s) {
    Vec3 axis;
    axis.z() = b.uni(-1, 1);
    axis.y() = b.uni(-1, 1);
    axis.x() = b.uni(-1, 1);
    axis.normalize();
    const double angle = max_err * b.uni(1.0 / 3.0, 1.0);
    mounting_[s] = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * nominal_mounting();
  }
  // Lateral surface of the arm, 3.5–5.5 cm off the bone axis, 40–65 % down the segment.
  sensor_pos_[kUpperArm].z() = -length_[kUpperArm] * b.uni(0.4, 0.65);
  sensor_pos_[kUpperArm].y() = b.uni(-0.015, 0.015);
  sensor_pos_[kUpperArm].x() = b.uni(0.035, 0.055);
  sensor_pos_[kForearm].z() = -length_[kForearm] * b.uni(0.3, 0.55);
  sensor_pos_[kForearm].y() = b.uni(-0.015, 0.015);
  sensor_pos_[kForearm].x() = b.uni(0.03, 0.05);
  for (double& p : sway_phase_) p = b.uni(0, 2 * units::kPi);
  if (params.start == ArmStart::kFreeMotion) {
    // Sitting relaxed, then moving about from the first seconds.
    keys_.front().j = b.rest_pose();
    b.hold(b.uni(0.5, 2.0));
    for (int i = 0; i < params.blocks; ++i) b.everyday_block();
    b.hold(1.0);
    duration_ = keys_.back().t;
    return;
  }
  if (params.start == ArmStart::kTableTop) {
    b.table_top_protocol();
  } else {
    b.start_protocol();
  }
  std::vector<int> order = {0, 1, 2, 3};
  std::shuffle(order.begin(), order.end(), rng);
  for (int i = 0; i < params.blocks; ++i) b.exercise_block(order[i % 4]);
  b.hold(1.0);
  duration_ = keys_.back().t;
  if (params.trunk_motion || params.torso_imu) {
    // The trunk starts to move once the start protocol is done (the protocol needs it still).
    double t_start = 0.0;
    for (const ArmBlock& blk : blocks_)
      if (blk.name == "rest" && !blk.exercise) t_start = blk.t1;
    build_trunk_script(t_start);
  }
}

void ArmSession::build_trunk_script(double t_start) {
  // Its own stream: the arm's script (and its draws) are the same as without a moving trunk.
  std::mt19937_64 rng(params_.seed * 0xD1B54A32D192ED03ull + 91);
  const auto uni = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  walk_hz_ = uni(1.8, 2.0);
  bounce_m_ = uni(0.015, 0.025);  // 3–5 cm peak to peak
  walk_speed_ = uni(0.9, 1.2);
  for (double& p : gait_phase_) p = uni(0, 2 * units::kPi);
  // Sternum IMU: 18 cm medial of the shoulder centre, in front of it, a little below; strapped
  // square to the trunk within a few degrees.
  {
    const double z = -0.12 + uni(-0.03, 0.03);  // drawn z, y, x (see ArmScriptBuilder)
    const double y = 0.10 + uni(0.0, 0.03);
    const double x = -0.18 + uni(-0.02, 0.02);
    torso_pos_ = Vec3(x, y, z);
  }
  Vec3 axis;
  axis.z() = uni(-1, 1);
  axis.y() = uni(-1, 1);
  axis.x() = uni(-1, 1);
  axis.normalize();
  torso_mounting_ = Eigen::AngleAxisd(deg_to_rad(uni(2.0, 8.0)), axis).toRotationMatrix();
  trunk_keys_ = {{0.0, {0, 0, 0, 0}}, {t_start, {0, 0, 0, 0}}};
  if (!params_.trunk_motion) return;
  const auto now = [&] { return trunk_keys_.back().t; };
  const auto key = [&](double dt, std::array<double, 4> v) { trunk_keys_.push_back({now() + dt, v}); };
  const auto last = [&] { return trunk_keys_.back().v; };
  enum { kYaw, kFwd, kSide, kSpeed };
  const double end = duration_ - 2.0;
  int type = 0;  // walking first, then a random sequence
  while (now() < end - 20.0) {
    std::array<double, 4> v = last();
    if (type == 0) {  // walk, with one or two turns, and stop
      v[kSpeed] = walk_speed_;
      key(uni(1.0, 1.5), v);
      const int turns = uni(0, 1) < 0.5 ? 1 : 2;
      for (int i = 0; i < turns; ++i) {
        key(uni(3.0, 6.0), v);
        const double sign = uni(0, 1) < 0.5 ? -1 : 1;
        v[kYaw] += sign * deg_to_rad(uni(60, 180));
        key(uni(1.5, 3.0), v);
      }
      key(uni(2.0, 5.0), v);
      v[kSpeed] = 0.0;
      key(uni(1.0, 1.5), v);
    } else if (type == 1) {  // lean forward and/or sideways, hold, back
      const std::array<double, 4> up = v;
      const double a = deg_to_rad(uni(15, 30));
      const double dir = uni(0, 1);
      if (dir < 0.4) {
        v[kFwd] = a;
      } else if (dir < 0.8) {
        v[kSide] = (uni(0, 1) < 0.5 ? -1 : 1) * a;
      } else {
        v[kFwd] = a * 0.8;
        v[kSide] = (uni(0, 1) < 0.5 ? -1 : 1) * a * 0.6;
      }
      key(uni(2.0, 4.0), v);
      key(uni(3.0, 8.0), v);
      key(uni(2.0, 4.0), up);
    } else if (type == 2) {  // turn the trunk about the vertical, hold, back (or stay)
      const std::array<double, 4> before = v;
      const double sign = uni(0, 1) < 0.5 ? -1 : 1;
      v[kYaw] += sign * deg_to_rad(uni(20, 45));
      key(uni(1.5, 3.0), v);
      key(uni(1.0, 4.0), v);
      if (uni(0, 1) < 0.6) key(uni(1.5, 3.0), before);
    } else {  // stand still
      key(uni(2.0, 6.0), v);
    }
    type = static_cast<int>(uni(0, 4));
  }
  trunk_keys_.push_back({std::max(now(), duration_), last()});
  // The hip's horizontal travel (truth positions only; the IMUs use the analytic acceleration).
  hip_path_.assign(static_cast<std::size_t>(std::ceil(duration_ / kHipStep)) + 2, Vec3::Zero());
  for (std::size_t i = 1; i < hip_path_.size(); ++i) {
    const double t = static_cast<double>(i) * kHipStep;
    hip_path_[i] = hip_path_[i - 1] + 0.5 * kHipStep * (hip_velocity(t - kHipStep) +
                                                        hip_velocity(t));
  }
}

void ArmSession::trunk_keys_at(double t, std::array<double, 4>& v, std::array<double, 4>& dv,
                               std::array<double, 4>& ddv) const {
  t = std::clamp(t, 0.0, trunk_keys_.back().t);
  auto it = std::upper_bound(trunk_keys_.begin(), trunk_keys_.end(), t,
                             [](double x, const TrunkKey& k) { return x < k.t; });
  dv.fill(0.0);
  ddv.fill(0.0);
  if (it == trunk_keys_.end()) {
    v = trunk_keys_.back().v;
    return;
  }
  const TrunkKey& k1 = *it;
  const TrunkKey& k0 = *(it - 1);
  const double T = k1.t - k0.t;
  double sj, dsj, ddsj;
  min_jerk((t - k0.t) / T, sj, dsj, ddsj);
  for (std::size_t i = 0; i < 4; ++i) {
    const double d = k1.v[i] - k0.v[i];
    v[i] = k0.v[i] + d * sj;
    dv[i] = d * dsj / T;
    ddv[i] = d * ddsj / (T * T);
  }
}

Vec3 ArmSession::hip_velocity(double t) const {
  std::array<double, 4> v, dv, ddv;
  trunk_keys_at(t, v, dv, ddv);
  return v[3] * Vec3(-std::sin(v[0]), std::cos(v[0]), 0.0);
}

TrunkState ArmSession::trunk(double t) const {
  TrunkState out;
  if (trunk_keys_.empty()) return out;
  std::array<double, 4> v, dv, ddv;
  trunk_keys_at(t, v, dv, ddv);
  // The gait's oscillations scale with the walking speed: e·A·sin(w t + φ) and its derivatives.
  const double e = v[3] / walk_speed_, de = dv[3] / walk_speed_, dde = ddv[3] / walk_speed_;
  const double w = 2 * units::kPi * walk_hz_;
  const auto osc = [&](double A, double wf, double phase, double out3[3]) {
    const double s = std::sin(wf * t + phase), c = std::cos(wf * t + phase);
    out3[0] = e * A * s;
    out3[1] = A * (de * s + e * wf * c);
    out3[2] = A * (dde * s + 2 * de * wf * c - e * wf * wf * s);
  };
  double yaw_o[3], side_o[3], fwd_o[3], bounce[3];
  osc(deg_to_rad(3.0), 0.5 * w, gait_phase_[0], yaw_o);   // shoulder girdle rotation per stride
  osc(deg_to_rad(2.0), 0.5 * w, gait_phase_[1], side_o);  // lateral sway per stride
  osc(deg_to_rad(1.5), w, gait_phase_[2], fwd_o);         // fore-aft pitch per step
  osc(bounce_m_, w, gait_phase_[3], bounce);              // vertical bounce per step
  const double r[3] = {v[0] + yaw_o[0], -(v[1] + fwd_o[0]), v[2] + side_o[0]};
  const double dr[3] = {dv[0] + yaw_o[1], -(dv[1] + fwd_o[1]), dv[2] + side_o[1]};
  const double ddr[3] = {ddv[0] + yaw_o[2], -(ddv[1] + fwd_o[2]), ddv[2] + side_o[2]};
  // trunk → world = Rz(heading)·Rx(−forward lean)·Ry(lean to the right).
  const Eigen::Matrix3d F1 = rot_z(r[0]);
  const Eigen::Matrix3d F2 = F1 * rot_x(r[1]);
  const Eigen::Matrix3d R = F2 * Eigen::AngleAxisd(r[2], Vec3::UnitY()).toRotationMatrix();
  const Vec3 k[3] = {Vec3::UnitZ(), F1 * Vec3::UnitX(), F2 * Vec3::UnitY()};
  Vec3 omega = Vec3::Zero(), alpha = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    alpha += ddr[i] * k[i] + dr[i] * omega.cross(k[i]);
    omega += dr[i] * k[i];
  }
  out.q = Quat(R);
  out.omega = omega;
  out.alpha = alpha;
  out.speed = v[3];
  // The hip pivot: its horizontal travel along the (keyed) heading and the step bounce; the
  // shoulder sits at kShoulderFromHip from it in the trunk frame (the world origin at t = 0).
  const Vec3 vh = hip_velocity(t);
  const Vec3 dir(-std::sin(v[0]), std::cos(v[0]), 0.0), perp(-std::cos(v[0]), -std::sin(v[0]), 0.0);
  Vec3 hip = -kShoulderFromHip;
  if (!hip_path_.empty()) {
    // Cubic Hermite between the integrated travel at the grid points (their velocities exact).
    const double x = std::clamp(t, 0.0, duration_) / kHipStep;
    const auto i = std::min(static_cast<std::size_t>(x), hip_path_.size() - 2);
    const double u = x - static_cast<double>(i);
    const double t0 = static_cast<double>(i) * kHipStep;
    const Vec3 v0 = hip_velocity(t0), v1 = hip_velocity(t0 + kHipStep);
    const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u);
    const double h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
    hip += h00 * hip_path_[i] + h10 * kHipStep * v0 + h01 * hip_path_[i + 1] + h11 * kHipStep * v1;
  }
  hip.z() += bounce[0];
  const Vec3 hip_vel = vh + Vec3(0, 0, bounce[1]);
  const Vec3 hip_acc = dv[3] * dir + v[3] * dv[0] * perp + Vec3(0, 0, bounce[2]);
  const Vec3 rs = R * kShoulderFromHip;
  out.shoulder = hip + rs;
  out.vel = hip_vel + omega.cross(rs);
  out.acc = hip_acc + alpha.cross(rs) + omega.cross(omega.cross(rs));
  return out;
}

RigidState ArmSession::sensor_state(int imu, double t) const {
  const ArmTruth tr = truth(t);
  RigidState rel;  // relative to the trunk (trunk frame)
  Vec3 w = Vec3::Zero(), a = Vec3::Zero();
  if (imu == kTorso) {
    rel.q = Quat(torso_mounting_);
    rel.pos = torso_pos_;
  } else {
    const Quat seg = imu == kUpperArm ? tr.upper_arm : tr.forearm;
    rel.q = (seg * Quat(mounting_[imu])).normalized();
    w = imu == kUpperArm ? tr.omega_upper_arm : tr.omega_forearm;
    a = imu == kUpperArm ? tr.alpha_upper_arm : tr.alpha_forearm;
    rel.pos = tr.pos_sensor[imu];
    rel.vel = tr.vel_sensor[imu];
    rel.acc = imu == kUpperArm ? tr.acc_upper_arm_sensor : tr.acc_forearm_sensor;
  }
  RigidState r;
  if (trunk_keys_.empty()) {  // the trunk is the world
    r = rel;
    r.omega = rel.q.conjugate() * w;
    r.alpha = rel.q.conjugate() * a;
    return r;
  }
  const TrunkState& T = tr.trunk;
  const Eigen::Matrix3d RT = T.q.toRotationMatrix();
  const Vec3 w_w = T.omega + RT * w;
  const Vec3 a_w = T.alpha + RT * a + T.omega.cross(RT * w);
  const Vec3 p = RT * rel.pos, v = RT * rel.vel;
  r.q = (T.q * rel.q).normalized();
  r.omega = r.q.conjugate() * w_w;
  r.alpha = r.q.conjugate() * a_w;
  r.pos = T.shoulder + p;
  r.vel = T.vel + T.omega.cross(p) + v;
  r.acc = T.acc + RT * rel.acc + T.alpha.cross(p) + T.omega.cross(T.omega.cross(p)) +
          2.0 * T.omega.cross(v);
  return r;
}

ArmJoints table_top_home() {
  ArmJoints j;
  j.q[ArmJoints::kElevation] = kTableTopElevationRad;
  j.q[ArmJoints::kFlexion] = units::kPi / 2.0 - kTableTopElevationRad;
  return j;
}

void ArmSession::append_key(double t, const ArmJoints& joints) {
  bool finite = std::isfinite(t);
  for (double v : joints.q) finite = finite && std::isfinite(v);
  if (!finite || t < keys_.back().t)
    throw std::invalid_argument("ArmSession::append_key: time before the last key or not finite");
  keys_.push_back({t, joints});
  duration_ = t;
}

Eigen::Matrix3d ArmSession::nominal_mounting() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  return r;
}

std::size_t ArmSession::sample_count() const {
  return static_cast<std::size_t>(std::floor(duration_ * params_.rate_hz)) + 1;
}

ArmJoints ArmSession::joints_at(double t, ArmJoints* dq, ArmJoints* ddq) const {
  t = std::clamp(t, 0.0, duration_);
  auto it = std::upper_bound(keys_.begin(), keys_.end(), t,
                             [](double v, const Key& k) { return v < k.t; });
  ArmJoints q, v, a;
  if (it == keys_.end()) {
    q = keys_.back().j;
  } else {
    const Key& k1 = *it;
    const Key& k0 = *(it - 1);
    const double T = k1.t - k0.t;
    double s, ds, dds;
    min_jerk((t - k0.t) / T, s, ds, dds);
    for (int i = 0; i < ArmJoints::kCount; ++i) {
      const double d = k1.j.q[i] - k0.j.q[i];
      q.q[i] = k0.j.q[i] + d * s;
      v.q[i] = d * ds / T;
      a.q[i] = d * dds / (T * T);
    }
  }
  if (dq) *dq = v;
  if (ddq) *ddq = a;
  return q;
}

ArmTruth ArmSession::truth(double t) const {
  ArmJoints dq, ddq;
  const ArmJoints j = joints_at(t, &dq, &ddq);
  ArmTruth out;
  out.t = t;
  out.joints = j;
  const auto& q = j.q;
  // Frames of the joint chain and the body-frame axis of each joint.
  const Eigen::Matrix3d F1 = rot_z(q[ArmJoints::kPlane]);
  const Eigen::Matrix3d F2 = F1 * rot_x(q[ArmJoints::kElevation]);
  const Eigen::Matrix3d F3 = F2 * rot_z(q[ArmJoints::kAxial]);
  const Eigen::Matrix3d F4 = F3 * rot_x(q[ArmJoints::kFlexion]);
  const Eigen::Matrix3d F5 = F4 * rot_z(q[ArmJoints::kPronation]);
  const Vec3 k[5] = {Vec3::UnitZ(), F1 * Vec3::UnitX(), F2 * Vec3::UnitZ(), F3 * Vec3::UnitX(),
                     F4 * Vec3::UnitZ()};
  // ω of frame i = Σ q̇_j k_j (j ≤ i); d/dt(q̇ k) = q̈ k + q̇ (Ω_parent × k).
  Vec3 omega = Vec3::Zero(), alpha = Vec3::Zero();
  for (int i = 0; i < 5; ++i) {
    alpha += ddq.q[i] * k[i] + dq.q[i] * omega.cross(k[i]);
    omega += dq.q[i] * k[i];
    if (i == 2) {
      out.omega_upper_arm = omega;
      out.alpha_upper_arm = alpha;
    }
  }
  out.omega_forearm = omega;
  out.alpha_forearm = alpha;
  out.upper_arm = Quat(F3);
  out.forearm = Quat(F5);
  out.elbow = F3 * Vec3(0, 0, -length_[kUpperArm]);
  out.hook = out.elbow + F5 * Vec3(0, 0, -length_[kForearm]);
  out.hook_open_mm = std::max(0.0, q[ArmJoints::kHookMm]);
  out.cable_mm = out.hook_open_mm / params_.hook_per_cable;
  for (int i = 0; i < ArmJoints::kCount; ++i) out.moving = out.moving || dq.q[i] != 0.0;

  // Accelerations of the mounting points relative to the shoulder, plus the torso's sway.
  const auto rigid = [](const Vec3& w, const Vec3& a, const Vec3& r) {
    return Vec3(a.cross(r) + w.cross(w.cross(r)));
  };
  const Vec3 r_ua = F3 * sensor_pos_[kUpperArm];
  const Vec3 r_el = out.elbow;
  const Vec3 r_fa = F5 * sensor_pos_[kForearm];
  Vec3 sway = Vec3::Zero();
  if (params_.torso_sway_m > 0) {
    const double f[3] = {0.13, 0.21, 0.09};  // Hz: slow postural sway
    for (int i = 0; i < 3; ++i) {
      const double w = 2 * units::kPi * f[i];
      sway[i] = -params_.torso_sway_m * w * w * std::sin(w * t + sway_phase_[i]);
    }
  }
  Vec3 sway_pos = Vec3::Zero(), sway_vel = Vec3::Zero();
  if (params_.torso_sway_m > 0) {
    const double f[3] = {0.13, 0.21, 0.09};
    for (int i = 0; i < 3; ++i) {
      const double w = 2 * units::kPi * f[i];
      sway_pos[i] = params_.torso_sway_m * std::sin(w * t + sway_phase_[i]);
      sway_vel[i] = params_.torso_sway_m * w * std::cos(w * t + sway_phase_[i]);
    }
  }
  out.pos_sensor[kUpperArm] = r_ua + sway_pos;
  out.pos_sensor[kForearm] = r_el + r_fa + sway_pos;
  out.vel_sensor[kUpperArm] = out.omega_upper_arm.cross(r_ua) + sway_vel;
  out.vel_sensor[kForearm] =
      out.omega_upper_arm.cross(r_el) + out.omega_forearm.cross(r_fa) + sway_vel;
  out.acc_upper_arm_sensor = rigid(out.omega_upper_arm, out.alpha_upper_arm, r_ua) + sway;
  out.acc_forearm_sensor = rigid(out.omega_upper_arm, out.alpha_upper_arm, r_el) +
                           rigid(out.omega_forearm, out.alpha_forearm, r_fa) + sway;
  out.trunk = trunk(t);
  return out;
}

Quat ArmSession::sensor_orientation(int segment, double t) const {
  const ArmTruth tr = truth(t);
  const Quat seg = segment == kUpperArm ? tr.upper_arm : tr.forearm;
  return (seg * Quat(mounting_[segment])).normalized();
}

BoardReading ArmSession::ideal_reading(std::size_t k) const {
  const double t = sample_time(k);
  const ArmTruth tr = truth(t);
  BoardReading out;
  const int imus = params_.torso_imu ? 3 : 2;
  for (int s = 0; s < imus; ++s) {
    ImuReading& r = out.imu[static_cast<std::size_t>(s)];
    if (trunk_keys_.empty()) {
      const Quat seg = s == kUpperArm ? tr.upper_arm : tr.forearm;
      const Quat c = (seg * Quat(mounting_[s])).normalized();
      const Vec3 a = s == kUpperArm ? tr.acc_upper_arm_sensor : tr.acc_forearm_sensor;
      r.acc = c.conjugate() * (a + Vec3(0, 0, kG));
      const Vec3 w = s == kUpperArm ? tr.omega_upper_arm : tr.omega_forearm;
      r.gyr = c.conjugate() * w;
    } else {
      const RigidState st = sensor_state(s, t);
      r.acc = specific_force(st);
      r.gyr = st.omega;
    }
    // Skin contact warms the strapped sensor over minutes (the error model may override this).
    r.temp_c = 24.0 + 7.0 * (1.0 - std::exp(-t / 400.0)) + (s == kForearm ? 0.5 : 0.0);
  }
  out.cable_mm = tr.cable_mm;
  return out;
}

ArmDescription ArmSession::description() const {
  const auto rounded = [](const Vec3& v) {
    return Vec3(std::round(v.x() * 100) / 100, std::round(v.y() * 100) / 100,
                std::round(v.z() * 100) / 100);
  };
  ArmDescription d;
  d.rate_hz = params_.rate_hz;
  for (int s = 0; s < 2; ++s) {
    d.segments[s].length_m = length_[s];
    d.segments[s].mounting = nominal_mounting();
    d.segments[s].sensor_position_m = rounded(sensor_pos_[s]);
  }
  d.hook_per_cable = params_.hook_per_cable;
  d.free_motion = params_.start == ArmStart::kFreeMotion;
  if (params_.torso_imu) {
    d.torso = true;
    d.torso_segment.mounting = Eigen::Matrix3d::Identity();  // nominal: square on the sternum
    d.torso_segment.sensor_position_m = rounded(torso_pos_);
  }
  if (params_.start == ArmStart::kTableTop) {
    d.table_top = true;
    d.elbow_pivot_m = truth(0.0).elbow;
  }
  return d;
}

std::vector<std::string> arm_truth_columns() {
  return {"elbow_x",
          "elbow_y",
          "elbow_z",
          "hook_x",
          "hook_y",
          "hook_z",
          "upper_arm_segment.qw",
          "upper_arm_segment.qx",
          "upper_arm_segment.qy",
          "upper_arm_segment.qz",
          "forearm_segment.qw",
          "forearm_segment.qx",
          "forearm_segment.qy",
          "forearm_segment.qz",
          "shoulder_plane",
          "shoulder_elevation",
          "shoulder_rotation",
          "elbow_flexion",
          "pronation",
          "moving"};
}

void append_arm_truth_row(const ArmTruth& tr, std::vector<double>& row) {
  const Quat ua = canonical(tr.upper_arm), fa = canonical(tr.forearm);
  const auto& q = tr.joints.q;
  row.insert(row.end(), {tr.elbow.x(),
                         tr.elbow.y(),
                         tr.elbow.z(),
                         tr.hook.x(),
                         tr.hook.y(),
                         tr.hook.z(),
                         ua.w(),
                         ua.x(),
                         ua.y(),
                         ua.z(),
                         fa.w(),
                         fa.x(),
                         fa.y(),
                         fa.z(),
                         q[ArmJoints::kPlane],
                         q[ArmJoints::kElevation],
                         q[ArmJoints::kAxial],
                         q[ArmJoints::kFlexion],
                         q[ArmJoints::kPronation],
                         tr.moving ? 1.0 : 0.0});
}

namespace {

/// One IMU of a session as the registry's RigidMotion (earth frame = the world; the body frame
/// when the trunk does not move).
class ArmSensorMotion : public RigidMotion {
 public:
  ArmSensorMotion(std::shared_ptr<const ArmSession> s, int segment)
      : s_(std::move(s)), seg_(segment) {}
  RigidState at(double t) const override { return s_->sensor_state(seg_, t); }
  double duration() const override { return s_->duration(); }

 private:
  std::shared_ptr<const ArmSession> s_;
  int seg_;
};

ArmDescription with_temp_coeffs(ArmDescription d, const ImuErrorProfile& profile, bool errors) {
  // The error profile's linear temperature coefficients are what a calibration (issue 5) would
  // have measured for the board; arm.json carries them for the tracker's compensation.
  const bool on = errors && profile.enabled.temperature;
  for (ArmDescription::Segment* seg : {&d.segments[0], &d.segments[1], &d.torso_segment}) {
    seg->gyro_temp_coeff = on ? profile.gyro.temp_coeff : Vec3::Zero();
    seg->acc_temp_coeff = on ? profile.acc.temp_coeff : Vec3::Zero();
    seg->reference_temp_c = profile.reference_temp_c;
  }
  return d;
}

}  // namespace

ArmSessionScenario make_arm_session_scenario(ArmSessionParams params,
                                             const ScenarioOptions& options) {
  params.seed = options.seed;
  params.rate_hz = options.profile.sample_rate_hz;
  if (options.seconds > 0) {
    // The start protocol takes about 30 s (none on a free-motion session); the rest is filled
    // with 60 s blocks.
    const double protocol_s = params.start == ArmStart::kFreeMotion ? 0.0 : 30.0;
    params.blocks =
        std::max(0, static_cast<int>(std::ceil((options.seconds - protocol_s) / params.block_s)));
  }
  auto session = std::make_shared<const ArmSession>(params);
  ArmSessionScenario out;
  out.session = session;
  out.scenario = std::make_unique<MotionScenario>(arm_session_setup(session, options), options);
  return out;
}

MotionScenarioSetup arm_session_setup(std::shared_ptr<const ArmSession> session,
                                      const ScenarioOptions& options) {
  const ArmSessionParams& params = session->params();
  MotionScenarioSetup setup;
  // A table-top session is the one-IMU board: the forearm sensor alone.
  const bool one_imu = params.start == ArmStart::kTableTop;
  setup.segments = one_imu ? std::vector<std::string>{"forearm"}
                           : std::vector<std::string>{"upper_arm", "forearm"};
  WornTemperatureParams worn;
  worn.skin_coupling = 0.6;
  for (int s = one_imu ? ArmSession::kForearm : 0; s < 2; ++s) {
    setup.motion.push_back(std::make_shared<ArmSensorMotion>(session, s));
    setup.temperature.push_back(std::make_shared<WornTemperature>(worn));
  }
  if (params.torso_imu && !one_imu) {
    setup.segments.push_back("torso");
    setup.motion.push_back(std::make_shared<ArmSensorMotion>(session, ArmSession::kTorso));
    setup.temperature.push_back(std::make_shared<WornTemperature>(worn));
  }
  setup.cable_pull_mm = [session](double t) { return session->truth(t).cable_mm; };
  setup.cable.hook_per_cable = params.hook_per_cable;
  setup.duration = session->duration();
  setup.arm = with_temp_coeffs(session->description(), options.profile, options.errors);
  setup.extra_truth_columns = arm_truth_columns();
  const bool trunk = params.trunk_motion || params.torso_imu;
  if (trunk) {
    const std::vector<std::string> tc = trunk_truth_columns();
    setup.extra_truth_columns.insert(setup.extra_truth_columns.end(), tc.begin(), tc.end());
  }
  setup.extra_truth = [session, trunk](double t, std::vector<double>& row) {
    const ArmTruth tr = session->truth(t);
    append_arm_truth_row(tr, row);
    if (!trunk) return;
    const Quat q = canonical(tr.trunk.q);
    const Vec3& p = tr.trunk.shoulder;
    row.insert(row.end(), {q.w(), q.x(), q.y(), q.z(), p.x(), p.y(), p.z()});
  };
  return setup;
}

ArmSessionParams free_motion_session_params() {
  ArmSessionParams p;
  p.start = ArmStart::kFreeMotion;
  p.torso_sway_m = 0.015;  // postural sway of a seated or standing person, 1–2 cm
  return p;
}

ArmSessionParams walking_session_params(bool torso) {
  ArmSessionParams p;
  p.trunk_motion = true;
  p.torso_imu = torso;
  return p;
}

std::vector<std::string> trunk_truth_columns() {
  return {"trunk.qw", "trunk.qx", "trunk.qy", "trunk.qz", "shoulder_x", "shoulder_y", "shoulder_z"};
}

void register_arm_session_scenarios() {
  register_scenario(
      {"rehab-session",
       "two-segment arm (upper_arm, forearm IMUs + hook cable): npose-elbow-shoulder start, "
       "then 60 s blocks of cup reach, hand to mouth, lateral reach, pronation/supination",
       30.0 + 4 * 60.0, [](const ScenarioOptions& o) {
         return make_arm_session_scenario(ArmSessionParams{}, o).scenario;
       }});
  register_scenario(
      {"rehab-free-motion",
       "two-segment arm as rehab-session, no start protocol (arm.json start free-motion, elbow "
       "flexion-pronation): 60 s blocks of everyday movement (reaches, hand to mouth, elbow "
       "flexion, forearm rotation, rests), torso sway 1.5 cm",
       4 * 60.0, [](const ScenarioOptions& o) {
         return make_arm_session_scenario(free_motion_session_params(), o).scenario;
       }});
  register_scenario(
      {"rehab-walking",
       "rehab-session's arm on a moving trunk: after the start protocol the patient walks "
       "(1 m/s, step bounce 3-5 cm at 1.8-2 Hz, turns), leans 15-30 deg forward/sideways and "
       "turns the trunk, exercising all along; truth relative to the trunk (no torso IMU)",
       30.0 + 4 * 60.0, [](const ScenarioOptions& o) {
         return make_arm_session_scenario(walking_session_params(false), o).scenario;
       }});
  register_scenario(
      {"rehab-walking-torso",
       "rehab-walking with a third IMU on the sternum (segment torso, arm.json "
       "segments.torso): the tracker reports the arm relative to the trunk",
       30.0 + 4 * 60.0, [](const ScenarioOptions& o) {
         return make_arm_session_scenario(walking_session_params(true), o).scenario;
       }});
}

}  // namespace armtrack::sim
