#include "armtrack/offline/rescore.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/io/atomic_file.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/train/plan.hpp"
#include "armtrack/train/training_engine.hpp"

namespace armtrack::offline {
namespace {

using nlohmann::json;

/// Both segments of a two-IMU recording (a one-IMU table-top recording has no upper_arm.*).
void require_two_imus(const io::CsvTable& table, const std::string& input) {
  const auto segments = io::imu_segments(table);
  for (const std::string segment : {"upper_arm", "forearm"}) {
    if (std::find(segments.begin(), segments.end(), segment) == segments.end())
      throw InputError(input + ":1: no " + segment +
                       ".* columns: re-scoring needs a two-IMU recording (upper_arm and forearm)");
  }
}

}  // namespace

TrainingSection parse_training_section(const std::string& arm_json, const std::string& source) {
  json j;
  try {
    j = json::parse(arm_json);
  } catch (const json::parse_error& e) {
    throw InputError(source + ": offset " + std::to_string(e.byte) + ": not valid JSON");
  }
  TrainingSection out;
  if (!j.is_object() || !j.contains("training")) return out;
  const json& t = j["training"];
  if (!t.is_object()) throw InputError(source + ": training: expected an object");
  if (t.contains("seed")) {
    if (!t["seed"].is_number_unsigned())
      throw InputError(source + ": training.seed: must be an integer >= 0");
    out.seed = t["seed"].get<std::uint64_t>();
  }
  if (t.contains("mode")) {
    const std::string m = t["mode"].is_string() ? t["mode"].get<std::string>() : "";
    if (m == workspace_mode_name(train::WorkspaceMode::kFreeSpace)) {
      out.mode = train::WorkspaceMode::kFreeSpace;
    } else if (m == workspace_mode_name(train::WorkspaceMode::kTableTop)) {
      out.mode = train::WorkspaceMode::kTableTop;
    } else {
      throw InputError(source + ": training.mode: must be \"free_space\" or \"table_top\"");
    }
  }
  return out;
}

json training_section_json(std::uint64_t seed, train::WorkspaceMode mode) {
  return {{"seed", seed}, {"mode", std::string(train::workspace_mode_name(mode))}};
}

RescoreResult rescore(const RescoreRun& run, const RescoreHooks& hooks) {
  // The small files first: a bad plan or config fails before the recording is read.
  train::TrainingPlan plan = train::read_plan(run.plan);
  const arm::ArmConfig config = arm::read_arm_config(run.config);
  const TrainingSection section =
      parse_training_section(read_text_file(run.config), run.config.string());
  RescoreResult result;
  result.seed = run.seed.value_or(section.seed.value_or(1));
  result.mode = section.mode.value_or(train::WorkspaceMode::kFreeSpace);
  if (result.mode != train::WorkspaceMode::kFreeSpace) {
    throw InputError(run.config.string() +
                     ": training.mode: table_top re-scoring needs the one-IMU tracker, which "
                     "this version does not have (free_space only)");
  }
  train::TrainingEngine engine(std::move(plan), train::workspace_from_config(config, result.mode),
                               result.seed);

  const std::string input = run.input.string();
  const io::CsvTable table = io::read_csv(run.input);
  require_two_imus(table, input);
  const io::ImuRecording ua = io::imu_from_table(table, "upper_arm");
  const io::ImuRecording fa = io::imu_from_table(table, "forearm");
  const std::size_t n = ua.samples.size();
  if (n < 2) throw InputError(input + ": needs at least two samples");
  const auto cable = table.find("cable_mm");

  arm::ArmTracker tracker(config);
  int last_percent = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (hooks.interrupted && hooks.interrupted())
      throw InputError("interrupted; no output written");
    const arm::ArmPose& pose =
        tracker.update(ua.samples[i], fa.samples[i], cable ? table.at(i, *cable) : kNaN);
    engine.update(pose);
    const int percent = static_cast<int>(100 * (i + 1) / n);
    if (hooks.progress && percent != last_percent) hooks.progress(percent);
    last_percent = percent;
  }
  if (!tracker.calibration().done) {
    throw InputError(input + ": the start protocol '" + config.start +
                     "' was not found (needs >= 3 s still in the N-pose, 3 elbow flexion "
                     "cycles, 2 shoulder flexion cycles, then a rest); no trial was scored");
  }
  result.plan_complete = engine.done();
  engine.finish();
  result.trials = engine.results();
  result.samples = n;
  result.calibrated_at_s = tracker.calibration().t_end;
  return result;
}

std::string trials_csv(const std::vector<train::TrialResult>& trials) {
  std::string out = train::trial_csv_header() + "\n";
  for (const train::TrialResult& r : trials) out += r.to_csv_row() + "\n";
  return out;
}

void write_trials_csv(const std::filesystem::path& path,
                      const std::vector<train::TrialResult>& trials) {
  io::AtomicFile f(path);
  f.stream() << trials_csv(trials);
  f.commit();
}

}  // namespace armtrack::offline
