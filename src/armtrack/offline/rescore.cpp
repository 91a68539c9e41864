#include "armtrack/offline/rescore.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/board_tracker.hpp"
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

bool has_segment(const io::CsvTable& table, const std::string& segment) {
  const auto segments = io::imu_segments(table);
  return std::find(segments.begin(), segments.end(), segment) != segments.end();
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
    const auto mode = train::workspace_mode_from_name(
        t["mode"].is_string() ? t["mode"].get<std::string>() : std::string());
    if (!mode) throw InputError(source + ": training.mode: must be \"free_space\" or \"table_top\"");
    out.mode = *mode;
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

  const std::string input = run.input.string();
  const io::CsvTable table = io::read_csv(run.input);
  // The recording's IMUs choose the tracker: upper_arm + forearm → free-space, forearm alone →
  // table-top (the workspace follows unless arm.json's training.mode says the same explicitly).
  const bool upper = has_segment(table, "upper_arm");
  if (!has_segment(table, "forearm"))
    throw InputError(input + ":1: no forearm.* columns: re-scoring needs the forearm IMU (with "
                     "upper_arm.* for free-space, alone for table-top)");
  const arm::TrackingMode tracking = arm::tracking_mode_for(config, upper, true);
  const train::WorkspaceMode tracked_mode = tracking == arm::TrackingMode::kTableTop
                                                ? train::WorkspaceMode::kTableTop
                                                : train::WorkspaceMode::kFreeSpace;
  result.mode = section.mode.value_or(tracked_mode);
  if (result.mode != tracked_mode) {
    throw InputError(run.config.string() + ": training.mode: " +
                     std::string(train::workspace_mode_name(result.mode)) + " does not fit " +
                     input + " (" + (upper ? "upper_arm and forearm IMUs: free_space" :
                                             "the forearm IMU alone: table_top") + ")");
  }
  train::TrainingEngine engine(std::move(plan), train::workspace_from_config(config, result.mode),
                               result.seed);
  const io::ImuRecording fa = io::imu_from_table(table, "forearm");
  const io::ImuRecording ua = upper ? io::imu_from_table(table, "upper_arm") : io::ImuRecording{};
  const std::size_t n = fa.samples.size();
  if (n < 2) throw InputError(input + ": needs at least two samples");
  const auto cable = table.find("cable_mm");

  arm::BoardTracker tracker(config, tracking);
  int last_percent = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (hooks.interrupted && hooks.interrupted())
      throw InputError("interrupted; no output written");
    const arm::ArmPose& pose = tracker.update(upper ? &ua.samples[i] : nullptr, fa.samples[i],
                                              cable ? table.at(i, *cable) : kNaN);
    engine.update(pose);
    const int percent = static_cast<int>(100 * (i + 1) / n);
    if (hooks.progress && percent != last_percent) hooks.progress(percent);
    last_percent = percent;
  }
  if (!tracker.calibration().done) {
    throw InputError(input + ": " + tracker.start_protocol_help() + "; no trial was scored");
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
