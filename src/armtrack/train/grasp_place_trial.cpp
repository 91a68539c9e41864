// Grasp-and-place (the coffee cup): open around the cup in its grasp zone, close on it, carry it
// to the target zone, release it there by opening. Opening too wide on the way drops it.
#include "armtrack/train/exercises.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::train {
namespace {

double horizontal_distance(const Vec3& a, const Vec3& b) {
  return (a - b).head<2>().norm();
}

class GraspPlaceTrial final : public Trial {
 public:
  explicit GraspPlaceTrial(TrialStart start)
      : Trial(std::move(start)),
        grip_(params().width_mm, params().tolerance_mm, params().grasp_radius_m) {}

 private:
  void step(const arm::ArmPose& pose) override {
    ObjectState& cup = objects_.front();
    const Target& target = geometry().targets.front();
    const double opening = pose.hook_open_mm;
    if (!cup.held) {
      grip_.approach(opening);
      if ((pose.hook - cup.position).norm() > grip_.grasp_radius_m()) {
        grip_.outside();
        set_phase(Phase::kReach);
        return;
      }
      set_phase(Phase::kGrasp);
      if (!grip_.closes_on(opening)) return;
      cup.held = true;
      grip_.take(cup.position, pose.hook);
      grasp_hook_ = pose.hook;
      grasped_ = true;
      emit(EventType::kGrasp, cup);
    } else {
      cup.position = grip_.carried(pose.hook);
      if (grip_.lets_go(opening)) {
        cup.held = false;
        cup.position.z() = workspace().table_z();  // it falls onto the table
        const bool over = horizontal_distance(cup.position, target.position) <= target.radius_m;
        cup.placed = over;
        emit(over ? EventType::kRelease : EventType::kDrop, cup, over ? "" : "opened");
        drops_ = over ? 0.0 : 1.0;
        finish(over ? Outcome::kSuccess : Outcome::kDrop);
        return;
      }
    }
    set_phase(horizontal_distance(cup.position, target.position) <= target.radius_m
                  ? Phase::kRelease
                  : Phase::kTransport);
  }

  void fill_metrics(TrialResult& r) const override {
    r.endpoint_error_m =
        horizontal_distance(objects_.front().position, geometry().targets.front().position);
    r.drops = drops_;
    grip_.fill(r);
    // Ideal path: start → where the cup was grasped → where the hook let go (or is now).
    const double straight =
        grasped_ ? (grasp_hook_ - start_hook()).norm() + (hook() - grasp_hook_).norm()
                 : (hook() - start_hook()).norm();
    fill_hook_path(r, straight);
  }

  Grip grip_;
  bool grasped_ = false;
  Vec3 grasp_hook_ = Vec3::Zero();
  double drops_ = 0.0;
};

}  // namespace

std::unique_ptr<Trial> make_grasp_place_trial(TrialStart start) {
  return std::make_unique<GraspPlaceTrial>(std::move(start));
}

}  // namespace armtrack::train
