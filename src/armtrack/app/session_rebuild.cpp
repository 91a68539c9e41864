#include "armtrack/app/session_rebuild.hpp"

#include <cmath>
#include <fstream>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/live/pose_chain.hpp"
#include "armtrack/offline/rescore.hpp"
#include "armtrack/train/plan.hpp"
#include "armtrack/train/training_engine.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::app {
namespace {

namespace fs = std::filesystem;

/// A live session: the poses of its window (log_from_s, log_to_s] into a fresh engine, each
/// control applied after the pose it followed live.
std::vector<train::TrialResult> replay_atlog(const store::SessionRecord& s,
                                             const std::vector<store::SessionControl>& controls) {
  const std::string where = "session " + std::to_string(s.id);
  const arm::ArmConfig config = arm::parse_arm_config(s.arm_config_json, where + " arm config");
  train::TrainingEngine engine(train::parse_plan(s.plan_json, where + " plan"),
                               train::workspace_from_config(config, s.workspace()),
                               s.seed);
  std::size_t next_control = 0;
  auto apply_controls_before = [&](double t) {
    while (next_control < controls.size() &&
           (std::isnan(controls[next_control].after_s) || controls[next_control].after_s < t)) {
      const std::string& a = controls[next_control++].action;
      if (a == "pause") {
        engine.pause();
      } else if (a == "resume") {
        engine.resume();
      } else if (a == "next") {
        engine.skip();
      }
    }
  };
  live::replay_raw_log(s.raw_log, config, [&](const live::LiveFrame& f) {
    const double t = f.pose.t;
    if (!s.holds_pose_at(t)) return;
    apply_controls_before(t);
    engine.update(f.pose);
  });
  apply_controls_before(INFINITY);
  // A session cut short by a new "start" ended with the engine's finish() (its running trial
  // aborted); one that ran to its plan's end is done already (finish() does nothing then).
  if (s.status == "restarted" || s.status == "complete") engine.finish();
  return engine.results();
}

/// An offline session: `armtrack train` again, on the stored plan and arm config.
std::vector<train::TrialResult> rescore_csv(const store::SessionRecord& s) {
  const fs::path dir = fs::temp_directory_path() /
                       ("armtrack-rebuild-" + std::to_string(s.id) + "-" +
                        std::to_string(std::hash<std::string>{}(s.raw_log.string())));
  fs::create_directories(dir);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  std::ofstream(dir / "arm.json") << s.arm_config_json;
  std::ofstream(dir / "plan.json") << s.plan_json;
  offline::RescoreRun run;
  run.input = s.raw_log;
  run.config = dir / "arm.json";
  run.plan = dir / "plan.json";
  run.seed = s.seed;
  return offline::rescore(run).trials;
}

}  // namespace

RebuiltSession rebuild_session(const store::SessionRecord& s,
                               const std::vector<store::SessionControl>& controls) {
  if (!fs::exists(s.raw_log))
    throw InputError("session " + std::to_string(s.id) + ": raw log " + s.raw_log.string() +
                     " is missing; nothing rebuilt");
  RebuiltSession out;
  out.sha256 = store::file_sha256(s.raw_log);
  if (!s.raw_log_sha256.empty() && s.raw_log_sha256 != out.sha256)
    throw InputError("session " + std::to_string(s.id) + ": raw log " + s.raw_log.string() +
                     " has SHA-256 " + out.sha256.substr(0, 12) + "…, the session recorded " +
                     s.raw_log_sha256.substr(0, 12) + "…; not rebuilt");
  out.trials = s.log_format == store::LogFormat::kImuCsv ? rescore_csv(s) : replay_atlog(s, controls);
  return out;
}

}  // namespace armtrack::app
