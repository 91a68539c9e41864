// Virtual Box and Blocks: carry blocks over the partition until the time limit.
// See docs/training.md, 'Exercises'.
#include <cmath>

#include "armtrack/train/exercises.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::train {
namespace {

class BlocksTrial final : public Trial {
 public:
  explicit BlocksTrial(TrialStart start)
      : Trial(std::move(start)),
        grip_(params().width_mm, params().tolerance_mm, params().grasp_radius_m),
        half_(geometry().blocks->partition_thickness_m / 2.0) {
    for (const ObjectState& o : objects_) supply_.push_back(o.id);
    next_id_ = static_cast<int>(objects_.size());
  }

  int score() const override { return moved_; }

 private:
  void step(const arm::ArmPose& pose) override {
    const double opening = pose.hook_open_mm;
    if (held_ < 0) {
      grip_.approach(opening);
      const int nearest = nearest_free_block(pose.hook);
      if (nearest < 0) {
        grip_.outside();
        set_phase(Phase::kReach);
        return;
      }
      set_phase(Phase::kGrasp);
      if (grip_.closes_on(opening)) grasp(static_cast<std::size_t>(nearest), pose.hook);
      return;
    }
    ObjectState& block = objects_[static_cast<std::size_t>(held_)];
    block.position = grip_.carried(pose.hook);
    const double s = workspace().lateral(block.position);
    // In the partition's band now, or jumped from one side to the other since the last sample.
    const int now_side = side_of(s);
    const int last_side = side_of(last_s_);
    const bool crossing = now_side == 0 || (last_side != 0 && now_side != last_side);
    if (crossing && workspace().height(block.position) <= params().partition_height_m) {
      // Hit the partition: it falls back on the side it came from.
      const double side = last_s_ >= 0.0 ? 1.0 : -1.0;
      block.position = workspace().table_point(side * (half_ + params().width_mm * 0.5e-3));
      release(block, false, "partition");
      return;
    }
    last_s_ = s;
    if (grip_.lets_go(opening)) {
      block.position.z() = workspace().table_z();  // it falls onto the table
      release(block, now_side < 0, "opened");
      return;
    }
    set_phase(now_side < 0 ? Phase::kRelease : Phase::kTransport);
  }

  /// +1 on the start side of the partition, −1 on the other, 0 within its thickness.
  int side_of(double s) const { return s > half_ ? 1 : (s < -half_ ? -1 : 0); }

  int nearest_free_block(const Vec3& hook) const {
    int best = -1;
    double best_d = grip_.grasp_radius_m();
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      if (objects_[i].placed) continue;
      const double d = (objects_[i].position - hook).norm();
      if (d <= best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  }

  void grasp(std::size_t index, const Vec3& hook) {
    ObjectState& block = objects_[index];
    block.held = true;
    held_ = static_cast<int>(index);
    grip_.take(block.position, hook);
    last_s_ = workspace().lateral(block.position);
    emit(EventType::kGrasp, block);
    set_phase(side_of(last_s_) < 0 ? Phase::kRelease : Phase::kTransport);
    // Refill the supply spot it came from (objects_ may reallocate: copy first).
    const auto spot = std::find(supply_.begin(), supply_.end(), block.id);
    if (spot == supply_.end()) return;
    ObjectState fresh = block;
    fresh.id = next_id_++;
    fresh.held = false;
    fresh.position = geometry().blocks->supply[static_cast<std::size_t>(spot - supply_.begin())];
    *spot = fresh.id;
    objects_.push_back(fresh);
    emit(EventType::kObjectAdded, fresh);
  }

  void release(ObjectState& block, bool counted, const char* reason) {
    block.held = false;
    held_ = -1;
    if (counted) {
      block.placed = true;
      ++moved_;
      emit(EventType::kRelease, block);
    } else {
      ++drops_;
      emit(EventType::kDrop, block, reason);
    }
    set_phase(Phase::kReach);
  }

  void fill_metrics(TrialResult& r) const override {
    r.blocks_moved = moved_;
    r.drops = drops_;
    grip_.fill(r);
    r.peak_speed_mps = hook_path().peak_speed();
  }

  Outcome on_time_limit() const override {
    return moved_ >= params().goal_blocks ? Outcome::kSuccess : Outcome::kTimeout;
  }

  Grip grip_;
  double half_;              ///< half the partition thickness, m (lateral)
  std::vector<int> supply_;  ///< id of the block on each supply spot
  int next_id_ = 0;
  int held_ = -1;        ///< index into objects_, −1 = none
  double last_s_ = 0.0;  ///< lateral coordinate of the held block at the previous sample
  int moved_ = 0;
  int drops_ = 0;
};

}  // namespace

std::unique_ptr<Trial> make_blocks_trial(TrialStart start) {
  return std::make_unique<BlocksTrial>(std::move(start));
}

}  // namespace armtrack::train
