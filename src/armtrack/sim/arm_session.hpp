// Rehabilitation sessions on a two-segment arm with exact, analytic ground truth (issue 3, item 3);
// SI units, body frame. See docs/arm.md, 'The simulator'.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "armtrack/core/rotation.hpp"
#include "armtrack/core/sample.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_description.hpp"
#include "armtrack/sim/board_source.hpp"
#include "armtrack/sim/scenario.hpp"

namespace armtrack::sim {

/// Joint coordinates of the arm model, rad (and the hook opening, mm). Segment → body:
/// upper arm = Rz(plane)·Rx(elevation)·Rz(axial); forearm = upper arm·Rx(flexion)·Rz(pronation).
struct ArmJoints {
  enum Index { kPlane, kElevation, kAxial, kFlexion, kPronation, kHookMm, kCount };
  std::array<double, kCount> q{};
};

/// The start protocol a session begins with (docs/arm.md).
enum class ArmStart : std::uint8_t {
  kNposeElbowShoulder,  ///< N-pose, elbow cycles, shoulder cycles, rest (two IMUs)
  kTableTop,            ///< forearm on the table pointing forward, forearm lifts, rest (one IMU)
  kFreeMotion,          ///< no protocol: everyday movement from the first second (two IMUs)
};

/// The table-top posture: the upper arm flexed this much forward from hanging (plane 0, no
/// axial rotation at the start), the elbow on its pivot; the forearm horizontal at flexion
/// 90° − this. The same posture as arm::ArmConfig::default_elbow_pivot.
inline constexpr double kTableTopElevationRad = units::deg_to_rad(20.0);
/// Joints of the table-top start pose (forearm on the table, pointing straight forward).
ArmJoints table_top_home();

struct ArmSessionParams {
  std::uint64_t seed = 1;
  ArmStart start = ArmStart::kNposeElbowShoulder;
  double rate_hz = kDefaultRateHz;   ///< sample rate, Hz
  int blocks = 4;                    ///< 60 s exercise blocks after the start protocol
  double block_s = 60.0;             ///< length of one exercise block, s
  double mounting_error_deg = 15.0;  ///< largest mounting error, deg (drawn in [⅓, 1]·this)
  double torso_sway_m = 0.0;     ///< amplitude of the shoulder's sway with the torso, m (0 = off)
  double max_rate_dps = 280.0;   ///< movements are slowed so no segment turns faster, °/s
  double hook_per_cable = 2.22;  ///< hook-tip travel per cable travel (r_hook/r_cable, §4.1)
  /// The trunk moves in the world after the start protocol (walking with turns, leaning,
  /// rotation about the vertical; docs/arm.md, 'Moving trunk'); the arm's script is the same as
  /// without it (the trunk has its own random stream). The truth stays relative to the trunk.
  bool trunk_motion = false;
  /// A third IMU on the sternum (segment `torso`), written to the CSV and arm.json.
  bool torso_imu = false;
};

/// The trunk in the world at one instant (world: z up, x/y the trunk's axes at t = 0): trunk
/// frame = the arm's body frame (origin the shoulder centre, x right, y forward, z up).
struct TrunkState {
  Quat q = Quat::Identity();   ///< trunk → world
  Vec3 omega = Vec3::Zero();   ///< world frame, rad/s
  Vec3 alpha = Vec3::Zero();   ///< world frame, rad/s²
  Vec3 shoulder = Vec3::Zero();  ///< shoulder centre, world, m
  Vec3 vel = Vec3::Zero();       ///< its velocity, m/s
  Vec3 acc = Vec3::Zero();       ///< its acceleration, m/s²
  double speed = 0.0;            ///< walking speed, m/s
};

/// One exercise block or protocol phase, [t0, t1).
struct ArmBlock {
  std::string name;  ///< "npose", "elbow-cycles", "shoulder-cycles", "rest", "reach-cup", …
  double t0 = 0.0;
  double t1 = 0.0;
  bool exercise = false;  ///< true for the 60 s exercise blocks the benchmark scores
};

/// Exact state of the arm at one instant, body frame (origin shoulder centre, x right, y forward,
/// z up), SI units.
struct ArmTruth {
  double t = 0.0;
  ArmJoints joints;
  Quat upper_arm = Quat::Identity();  ///< segment → body
  Quat forearm = Quat::Identity();
  Vec3 elbow = Vec3::Zero();
  Vec3 hook = Vec3::Zero();
  double hook_open_mm = 0.0;
  double cable_mm = 0.0;                ///< true cable pull, mm (hook_open_mm / hook_per_cable)
  Vec3 omega_upper_arm = Vec3::Zero();  ///< body frame, rad/s
  Vec3 omega_forearm = Vec3::Zero();
  Vec3 alpha_upper_arm = Vec3::Zero();  ///< body frame, rad/s²
  Vec3 alpha_forearm = Vec3::Zero();
  Vec3 acc_upper_arm_sensor = Vec3::Zero();  ///< acceleration of the mounting point, m/s², body
  Vec3 acc_forearm_sensor = Vec3::Zero();
  Vec3 pos_sensor[2] = {Vec3::Zero(), Vec3::Zero()};  ///< mounting points, body frame (+ sway), m
  Vec3 vel_sensor[2] = {Vec3::Zero(), Vec3::Zero()};  ///< their velocities, m/s
  bool moving = false;                                ///< some joint is moving
  TrunkState trunk;  ///< the trunk in the world (identity with trunk_motion off)
};

class ArmSession {
 public:
  explicit ArmSession(const ArmSessionParams& params);

  const ArmSessionParams& params() const { return params_; }
  double duration() const { return duration_; }
  std::size_t sample_count() const;
  double sample_time(std::size_t k) const { return static_cast<double>(k) / params_.rate_hz; }
  const std::vector<ArmBlock>& blocks() const { return blocks_; }

  /// Exact state at time t (any t; clamped to the session).
  ArmTruth truth(double t) const;
  /// Error-free instantaneous readings of sample k: [0] upper arm, [1] forearm (sensor frames),
  /// cable pull (mm, 0 = closed).
  BoardReading ideal_reading(std::size_t k) const;

  double upper_arm_length() const { return length_[0]; }
  double forearm_length() const { return length_[1]; }
  /// True mounting (v_segment = R · v_sensor) and the nominal one written to arm.json.
  const Eigen::Matrix3d& true_mounting(int segment) const { return mounting_[segment]; }
  static Eigen::Matrix3d nominal_mounting();
  /// True sensor position in its segment frame (relative to the proximal joint), m.
  const Vec3& sensor_position(int segment) const { return sensor_pos_[segment]; }
  /// Sensor → body orientation of IMU `segment` (0 upper arm, 1 forearm) at time t.
  Quat sensor_orientation(int segment, double t) const;
  /// State of IMU `imu` (0 upper arm, 1 forearm, 2 torso) in the world (= the body frame when
  /// the trunk does not move): orientation sensor → world, rates in the sensor frame.
  RigidState sensor_state(int imu, double t) const;
  /// The trunk at time t (identity at the origin with trunk_motion off).
  TrunkState trunk(double t) const;
  /// The torso IMU's true mounting (v_trunk = R · v_sensor).
  const Eigen::Matrix3d& torso_mounting() const { return torso_mounting_; }
  /// What arm.json records of this session: lengths, nominal mountings, sensor positions rounded
  /// to the centimetre (as a clinician would measure them), zero temperature coefficients (the
  /// scenario fills in its error profile's), hook transfer.
  ArmDescription description() const;

  static constexpr int kUpperArm = 0;
  static constexpr int kForearm = 1;
  static constexpr int kTorso = 2;

  // Extending a session from outside, e.g. a closed-loop simulated patient that plans its next
  // movement when it sees what happened (simulate/training_patient.hpp): keys are appended in time
  // order, so the truth up to the last key before an append never changes.
  /// Time and joints of the last keyframe (the arm holds them from there on).
  double last_key_time() const { return keys_.back().t; }
  const ArmJoints& last_key() const { return keys_.back().j; }
  /// Appends a keyframe (minimum-jerk from the last one); the duration becomes `t`. Throws
  /// std::invalid_argument if t is before the last key or a joint value is not finite.
  void append_key(double t, const ArmJoints& joints);
  /// Appends a block (its [t0, t1) for reports; blocks do not move the arm).
  void append_block(ArmBlock block) { blocks_.push_back(std::move(block)); }

 private:
  struct Key {
    double t;
    ArmJoints j;
  };
  ArmJoints joints_at(double t, ArmJoints* dq, ArmJoints* ddq) const;
  /// Trunk keyframes: heading (rad), forward lean, lean to the right (rad), walking speed (m/s).
  struct TrunkKey {
    double t;
    std::array<double, 4> v;
  };
  void build_trunk_script(double t_start);
  void trunk_keys_at(double t, std::array<double, 4>& v, std::array<double, 4>& dv,
                     std::array<double, 4>& ddv) const;
  /// The hip pivot's horizontal velocity: the walking speed along the keyed heading, m/s.
  Vec3 hip_velocity(double t) const;

  std::vector<TrunkKey> trunk_keys_;
  double walk_hz_ = 1.9;        ///< step frequency, Hz
  double bounce_m_ = 0.02;      ///< amplitude of the vertical step bounce at walk_speed_, m
  double walk_speed_ = 1.0;     ///< m/s
  std::array<double, 4> gait_phase_{};
  Eigen::Matrix3d torso_mounting_ = Eigen::Matrix3d::Identity();
  Vec3 torso_pos_ = Vec3::Zero();
  std::vector<Vec3> hip_path_;  ///< hip pivot's horizontal travel at 100 Hz (truth positions)

  ArmSessionParams params_;
  std::vector<Key> keys_;
  std::vector<ArmBlock> blocks_;
  double duration_ = 0.0;
  std::array<double, 2> length_{};
  std::array<Eigen::Matrix3d, 2> mounting_{};
  std::array<Vec3, 2> sensor_pos_{};
  std::array<double, 3> sway_phase_{};
  friend class ArmScriptBuilder;
};

/// A session as a Scenario of the registry: both IMUs through the error model of `options`
/// (each its own seed-derived draws), the cable through the CS109AV model, the worn-sensor
/// temperature model; the truth CSV gets the arm columns (arm_truth_columns() without `t`).
/// `params.seed` and `params.rate_hz` are taken from `options`.
struct ArmSessionScenario {
  std::shared_ptr<const ArmSession> session;
  std::unique_ptr<Scenario> scenario;
};
ArmSessionScenario make_arm_session_scenario(ArmSessionParams params,
                                             const ScenarioOptions& options);
/// The `rehab-free-motion` scenario's session: no start protocol, everyday blocks, torso sway.
ArmSessionParams free_motion_session_params();
/// The `rehab-walking` scenario's session: rehab-session's arm on a moving trunk; `torso` adds
/// the torso IMU (`rehab-walking-torso`).
ArmSessionParams walking_session_params(bool torso);
/// Truth CSV columns of a moving trunk (trunk → world quaternion, shoulder centre in the world).
std::vector<std::string> trunk_truth_columns();
/// The MotionScenario setup of an existing session (built with params.seed = options.seed and
/// params.rate_hz = options.profile.sample_rate_hz), as make_arm_session_scenario makes it: for a
/// caller that adds to it (arm.json keys, extra files) before `MotionScenario(setup, options)`.
MotionScenarioSetup arm_session_setup(std::shared_ptr<const ArmSession> session,
                                      const ScenarioOptions& options);

/// The arm's columns of the truth CSV (after the registry's per-IMU and cable columns): elbow
/// and hook-tip positions, segment → body quaternions (`upper_arm_segment.qw`…; the registry's
/// `upper_arm.qw`… are the sensors'), joint angles (rad) and `moving`.
std::vector<std::string> arm_truth_columns();
/// Appends the values of arm_truth_columns() for one instant.
void append_arm_truth_row(const ArmTruth& truth, std::vector<double>& row);

}  // namespace armtrack::sim
