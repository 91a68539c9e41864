// The rules of each exercise (docs/training.md, "Exercises"): make_trial picks the one of the
// geometry's exercise.
#pragma once

#include <algorithm>
#include <memory>

#include "armtrack/train/trial.hpp"

namespace armtrack::train {

std::unique_ptr<Trial> make_trial(TrialStart start);

// One per exercise (reach_trial.cpp, open_to_width_trial.cpp, grasp_place_trial.cpp,
// blocks_trial.cpp, rom_trial.cpp).
std::unique_ptr<Trial> make_reach_trial(TrialStart start);
std::unique_ptr<Trial> make_open_to_width_trial(TrialStart start);
std::unique_ptr<Trial> make_grasp_place_trial(TrialStart start);
std::unique_ptr<Trial> make_blocks_trial(TrialStart start);
std::unique_ptr<Trial> make_rom_trial(TrialStart start);

/// Grasping a virtual object of width_mm with the hook (grasp-and-place, blocks): inside the
/// object's grasp zone the hook must open wider than width + tolerance, then close into
/// width ± tolerance to take it (closing further first = missed, open again); while held the
/// object follows the tip and opening wider than width + tolerance lets go. Also collects the
/// opening metrics: mean (opening − width) while held, and the approach's peak opening above
/// width + tolerance.
class Grip {
 public:
  Grip(double width_mm, double tolerance_mm, double grasp_radius_m)
      : width_mm_(width_mm), tolerance_mm_(tolerance_mm), grasp_radius_m_(grasp_radius_m) {}

  double grasp_radius_m() const { return grasp_radius_m_; }
  /// Not holding: the opening on the way (for the overshoot).
  void approach(double opening_mm) { peak_mm_ = std::max(peak_mm_, opening_mm); }
  /// Not holding, the tip outside every grasp zone.
  void outside() { armed_ = false; }
  /// Not holding, the tip in a grasp zone: true when this opening takes the object.
  bool closes_on(double opening_mm) {
    if (opening_mm > width_mm_ + tolerance_mm_) {
      armed_ = true;
    } else if (armed_ && opening_mm >= width_mm_ - tolerance_mm_) {
      armed_ = false;
      return true;
    } else if (armed_) {
      armed_ = false;  // closed past the object
    }
    return false;
  }
  /// The object is taken at `object` with the tip at `hook`.
  void take(const Vec3& object, const Vec3& hook) { offset_ = object - hook; }
  /// Where the held object is with the tip at `hook`.
  Vec3 carried(const Vec3& hook) const { return hook + offset_; }
  /// Holding: true if this opening lets go; else counts it for the held-opening error.
  bool lets_go(double opening_mm) {
    if (opening_mm > width_mm_ + tolerance_mm_) return true;
    held_error_sum_ += opening_mm - width_mm_;
    ++held_samples_;
    return false;
  }
  void fill(TrialResult& r) const {
    r.aperture_error_mm = held_samples_ > 0 ? held_error_sum_ / held_samples_ : kNaN;
    r.aperture_overshoot_mm = std::max(0.0, peak_mm_ - (width_mm_ + tolerance_mm_));
  }

 private:
  double width_mm_;
  double tolerance_mm_;
  double grasp_radius_m_;
  bool armed_ = false;
  Vec3 offset_ = Vec3::Zero();
  double peak_mm_ = 0.0;
  double held_error_sum_ = 0.0;
  int held_samples_ = 0;
};

}  // namespace armtrack::train
