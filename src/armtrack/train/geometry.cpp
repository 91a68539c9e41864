#include "armtrack/train/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/train/prng.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::train {
namespace {

using nlohmann::json;

/// Share of the table span objects and targets may use (keeps them off the reachable edge).
constexpr double kTableMargin = 0.9;

json target_json(const Target& t) {
  return {{"position", vec_json(t.position)}, {"radius_m", t.radius_m}};
}

void place_cup(const Workspace& ws, const LevelParams& p, Prng& prng, TrialGeometry& g) {
  const double span = kTableMargin * ws.table_span();
  const double d = std::min(p.distance_fraction * ws.reach(), 2.0 * span);
  const double centre_range = std::max(0.0, span - d / 2.0);
  const double c = prng.uniform(-centre_range, centre_range);
  const double dir = prng.sign();
  ObjectState cup;
  cup.id = 0;
  cup.kind = ObjectKind::kCup;
  cup.position = ws.table_point(c + dir * d / 2.0);
  cup.width_mm = p.width_mm;
  g.objects.push_back(cup);
  g.targets.push_back({ws.table_point(c - dir * d / 2.0), p.target_radius_m});
}

void place_blocks(const Workspace& ws, const LevelParams& p, TrialGeometry& g) {
  BlocksLayout b;
  const double half = b.partition_thickness_m / 2.0;
  const double w = p.width_mm * 1e-3;
  b.partition_position = ws.table_point(0.0);
  Vec3 along = b.partition_position - ws.centre();
  along.z() = 0.0;
  b.partition_direction =
      ws.mode() == WorkspaceMode::kFreeSpace ? Vec3::UnitY() : along.normalized();
  b.origin_centre = ws.table_point(half + b.compartment_length_m / 2.0);
  b.destination_centre = ws.table_point(-half - b.compartment_length_m / 2.0);
  for (int k = 0; k < 3; ++k) {
    const double s = half + 0.005 + w / 2.0 + 1.4 * w * k;
    b.supply.push_back(ws.table_point(s));
    ObjectState block;
    block.id = k;
    block.kind = ObjectKind::kBlock;
    block.position = b.supply.back();
    block.width_mm = p.width_mm;
    g.objects.push_back(block);
  }
  g.start = Target{b.supply[1], ws.home_radius()};
  g.blocks = std::move(b);
}

}  // namespace

json vec_json(const Vec3& v) {
  return json::array({v.x(), v.y(), v.z()});
}

std::string_view object_kind_name(ObjectKind kind) {
  return kind == ObjectKind::kCup ? "cup" : "block";
}

json ObjectState::to_json() const {
  return {{"id", id},
          {"kind", object_kind_name(kind)},
          {"position", vec_json(position)},
          {"width_mm", width_mm},
          {"held", held},
          {"placed", placed}};
}

TrialGeometry make_geometry(const Workspace& ws, ExerciseKind exercise, int level,
                            const LevelParams& params, std::optional<RomMovement> movement,
                            std::uint64_t seed, int trial) {
  TrialGeometry g;
  g.trial = trial;
  g.exercise = exercise;
  g.level = level;
  g.params = params;
  Prng prng = Prng::for_trial(seed, trial);
  const Target home{ws.home(), ws.home_radius()};
  switch (exercise) {
    case ExerciseKind::kReach:
      g.start = home;
      g.targets.push_back(
          {ws.reach_target(params.distance_fraction, prng), params.target_radius_m});
      break;
    case ExerciseKind::kOpenToWidth:
      g.aperture_mm = params.apertures_mm.empty()
                          ? 25.0
                          : params.apertures_mm[static_cast<std::size_t>(
                                prng.below(static_cast<int>(params.apertures_mm.size())))];
      break;
    case ExerciseKind::kGraspAndPlace:
      g.start = home;
      place_cup(ws, params, prng, g);
      break;
    case ExerciseKind::kBlocks:
      place_blocks(ws, params, g);
      break;
    case ExerciseKind::kRangeOfMotion:
      g.movement = movement.value_or(RomMovement::kElbowFlexion);
      g.target_deg = rom_target_deg(params, *g.movement);
      break;
  }
  return g;
}

json TrialGeometry::to_json() const {
  json j;
  j["trial"] = trial;
  j["exercise"] = exercise_name(exercise);
  j["level"] = level;
  j["time_limit_s"] = params.time_limit_s;
  j["start"] = start ? target_json(*start) : json(nullptr);
  json t = json::array();
  for (const Target& x : targets) t.push_back(target_json(x));
  j["targets"] = std::move(t);
  json o = json::array();
  for (const ObjectState& x : objects) o.push_back(x.to_json());
  j["objects"] = std::move(o);
  switch (exercise) {
    case ExerciseKind::kReach:
      j["hold_s"] = params.hold_s;
      break;
    case ExerciseKind::kOpenToWidth:
      j["hold_s"] = params.hold_s;
      j["aperture_mm"] = aperture_mm;
      j["tolerance_mm"] = params.tolerance_mm;
      break;
    case ExerciseKind::kGraspAndPlace:
      j["width_mm"] = params.width_mm;
      j["tolerance_mm"] = params.tolerance_mm;
      j["grasp_radius_m"] = params.grasp_radius_m;
      break;
    case ExerciseKind::kBlocks:
      j["width_mm"] = params.width_mm;
      j["tolerance_mm"] = params.tolerance_mm;
      j["grasp_radius_m"] = params.grasp_radius_m;
      j["goal_blocks"] = params.goal_blocks;
      if (blocks) {
        json s = json::array();
        for (const Vec3& p : blocks->supply) s.push_back(vec_json(p));
        j["partition"] = {{"position", vec_json(blocks->partition_position)},
                          {"direction", vec_json(blocks->partition_direction)},
                          {"height_m", params.partition_height_m},
                          {"length_m", blocks->partition_length_m},
                          {"thickness_m", blocks->partition_thickness_m}};
        j["compartments"] = {{"length_m", blocks->compartment_length_m},
                             {"origin", vec_json(blocks->origin_centre)},
                             {"destination", vec_json(blocks->destination_centre)}};
        j["supply"] = std::move(s);
      }
      break;
    case ExerciseKind::kRangeOfMotion:
      j["movement"] = movement ? movement_name(*movement) : "elbow_flexion";
      j["target_deg"] = target_deg;
      break;
  }
  return j;
}

}  // namespace armtrack::train
