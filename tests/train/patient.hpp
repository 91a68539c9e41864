// A scripted patient for the exercise-engine tests: feeds a TrainingEngine with synthetic poses at
// 100 Hz (minimum-jerk hook moves, opening profiles, joint sweeps) and keeps every event.
#pragma once

#include <cmath>
#include <vector>

#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/train/training_engine.hpp"
#include "min_jerk.hpp"

namespace armtrack::train::testing {

class Patient {
 public:
  static constexpr double kRate = 100.0;
  explicit Patient(TrainingEngine& engine, Vec3 hook = Vec3::Zero())
      : engine_(engine), hook_(hook) {}

  arm::ArmPose pose() const {
    arm::ArmPose p;
    p.t = static_cast<double>(k_) / kRate;
    p.hook = hook_;
    p.hook_open_mm = open_;
    p.joints = joints_;
    p.calibration = calibration_;
    return p;
  }
  void step() {
    if (record_) record_->push_back(pose());
    const auto& ev = engine_.update(pose());
    events_.insert(events_.end(), ev.begin(), ev.end());
    ++k_;
  }
  void hold(double seconds) {
    for (int i = 0, n = samples(seconds); i < n; ++i) step();
  }
  /// Holds still until the engine's status is `status` (at most `limit` s); true if reached.
  bool wait_for(EngineStatus status, double limit = 30.0) {
    for (int i = 0, n = samples(limit); i < n && engine_.status() != status; ++i) step();
    return engine_.status() == status;
  }
  /// Minimum-jerk move of the hook tip to `to` and of the opening to `open_to`, over `seconds`.
  void move(const Vec3& to, double seconds, double open_to) {
    const Vec3 from = hook_;
    const double open_from = open_;
    const int n = samples(seconds);
    for (int i = 1; i <= n; ++i) {
      const double s = min_jerk(static_cast<double>(i) / n);
      hook_ = from + s * (to - from);
      open_ = open_from + s * (open_to - open_from);
      step();
    }
  }
  void move(const Vec3& to, double seconds) { move(to, seconds, open_); }
  void open(double to_mm, double seconds) { move(hook_, seconds, to_mm); }
  /// Minimum-jerk sweep of the joint angles to `to` over `seconds`.
  void sweep(const arm::JointAngles& to, double seconds) {
    const arm::JointAngles from = joints_;
    const int n = samples(seconds);
    for (int i = 1; i <= n; ++i) {
      const double s = min_jerk(static_cast<double>(i) / n);
      auto lerp = [s](double a, double b) { return a + s * (b - a); };
      joints_.shoulder_plane = lerp(from.shoulder_plane, to.shoulder_plane);
      joints_.shoulder_elevation = lerp(from.shoulder_elevation, to.shoulder_elevation);
      joints_.elbow_flexion = lerp(from.elbow_flexion, to.elbow_flexion);
      step();
    }
  }

  /// Also appends every pose sent to `out` (nullptr: stop).
  void record_to(std::vector<arm::ArmPose>* out) { record_ = out; }
  void set_calibration(arm::CalibrationState c) { calibration_ = c; }
  void set_joints(const arm::JointAngles& j) { joints_ = j; }
  const Vec3& hook() const { return hook_; }
  double opening() const { return open_; }
  double t() const { return static_cast<double>(k_) / kRate; }
  const std::vector<TrialEvent>& events() const { return events_; }
  std::vector<TrialEvent> events_of(EventType type) const {
    std::vector<TrialEvent> out;
    for (const auto& e : events_)
      if (e.type == type) out.push_back(e);
    return out;
  }

 private:
  static int samples(double seconds) { return static_cast<int>(std::lround(seconds * kRate)); }

  TrainingEngine& engine_;
  long k_ = 0;
  Vec3 hook_;
  double open_ = 0.0;
  arm::JointAngles joints_{};
  arm::CalibrationState calibration_ = arm::CalibrationState::kTracking;
  std::vector<TrialEvent> events_;
  std::vector<arm::ArmPose>* record_ = nullptr;
};

/// Moves one block from the middle supply spot over the partition, `lift_m` above the table, and
/// releases it in the other compartment.
inline void move_block(Patient& patient, const TrialGeometry& g, double lift_m) {
  const double wide = g.params.width_mm + g.params.tolerance_mm + 6.0;
  const Vec3 spot = g.blocks->supply[1];
  const Vec3 up(0, 0, lift_m);
  patient.move(spot, 0.5, wide);
  patient.open(g.params.width_mm, 0.3);
  patient.move(spot + up, 0.4);
  patient.move(g.blocks->destination_centre + up, 0.6);
  patient.move(g.blocks->destination_centre + Vec3(0, 0, 0.01), 0.3);
  patient.open(wide, 0.25);
  patient.move(spot, 0.5);
}

/// Does whatever the engine asks next (return to start, then the trial), correctly.
inline void perform_next(TrainingEngine& engine, Patient& patient) {
  if (engine.status() != EngineStatus::kWaitingStart && engine.status() != EngineStatus::kInTrial) {
    patient.hold(0.05);
    return;
  }
  const TrialGeometry g = *engine.geometry();
  if (engine.status() == EngineStatus::kWaitingStart) {
    if (g.start) patient.move(g.start->position, 0.8, 0.0);
    if (g.exercise == ExerciseKind::kOpenToWidth) patient.open(0.0, 0.3);
    patient.hold(0.05);
    return;
  }
  switch (g.exercise) {
    case ExerciseKind::kReach:
      patient.move(g.targets[0].position, 1.0);
      patient.hold(0.5);
      break;
    case ExerciseKind::kOpenToWidth:
      patient.open(g.aperture_mm, 0.6);
      patient.hold(2.3);
      patient.open(0.0, 0.5);
      break;
    case ExerciseKind::kGraspAndPlace: {
      const ObjectState& cup = g.objects[0];
      const double wide = cup.width_mm + g.params.tolerance_mm + 8.0;
      patient.move(cup.position, 1.0, wide);
      patient.open(cup.width_mm, 0.4);
      patient.move(g.targets[0].position + Vec3(0, 0, 0.03), 1.0);
      patient.move(g.targets[0].position, 0.3);
      patient.open(wide, 0.3);
      break;
    }
    case ExerciseKind::kBlocks:
      while (engine.status() == EngineStatus::kInTrial)
        move_block(patient, g, g.params.partition_height_m + 0.03);
      break;
    case ExerciseKind::kRangeOfMotion: {
      arm::JointAngles to{};
      const double range = (g.target_deg + 10.0) * 3.141592653589793 / 180.0;
      if (g.movement == RomMovement::kShoulderAbduction) to.shoulder_plane = -1.5707963267948966;
      if (g.movement == RomMovement::kElbowFlexion) {
        to.elbow_flexion = range;
      } else {
        to.shoulder_elevation = range;
      }
      arm::JointAngles rest = to;
      rest.shoulder_elevation = 0.0;
      rest.elbow_flexion = 0.0;
      patient.sweep(rest, 0.3);
      patient.sweep(to, 1.5);
      patient.sweep(rest, 1.5);
      break;
    }
  }
}

/// A plan of one entry.
inline TrainingPlan single(ExerciseKind kind, int level, int repetitions, double rest_s = 0.5) {
  TrainingPlan plan;
  plan.rest_s = rest_s;
  plan.exercises = {{kind, level, repetitions, std::nullopt, {}}};
  return plan;
}

}  // namespace armtrack::train::testing
