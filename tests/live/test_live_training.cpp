// live::LiveTraining and the training API: the engine on the pose stream with its messages, the
// controls, the plan for the next start (bad plans change nothing) and hostile API requests.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "armtrack/live/frame.hpp"
#include "armtrack/live/live_training.hpp"
#include "armtrack/live/training_api.hpp"
#include "armtrack/train/training_engine.hpp"

namespace armtrack::live {
namespace {

using nlohmann::json;

const train::Workspace kFree = train::Workspace::free_space(0.30, 0.33);

struct Published {
  std::vector<json> messages;
  std::vector<std::string> keys;
  LiveTraining::Publish publish() {
    return [this](std::string m, std::string key) {
      messages.push_back(json::parse(m));
      keys.push_back(std::move(key));
    };
  }
  std::vector<json> events(const std::string& type) const {
    std::vector<json> out;
    for (const json& m : messages)
      if (m["type"] == "train" && m["event"]["type"] == type) out.push_back(m["event"]);
    return out;
  }
};

/// Feeds `seconds` of tracked poses at 100 Hz with the hook tip at `hook`; returns the last state.
json feed(LiveTraining& t, double& time, double seconds, const Vec3& hook) {
  json state;
  for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
    arm::ArmPose p;
    p.t = time;
    p.hook = hook;
    p.calibration = arm::CalibrationState::kTracking;
    state = t.update(p);
    time += 0.01;
  }
  return state;
}

ApiResponse call(const TrainingApi& api, const std::string& method, const std::string& path,
                 const std::string& body = "") {
  ApiRequest r;
  r.method = method;
  r.path = path;
  r.body = body;
  r.target = path;
  return handle_training_api(api, r);
}

TEST(LiveTraining, WorkspaceModeFollowsTheSegments) {
  EXPECT_EQ(workspace_mode_for({"upper_arm", "forearm"}), train::WorkspaceMode::kFreeSpace);
  EXPECT_EQ(workspace_mode_for({"forearm", "upper_arm"}), train::WorkspaceMode::kFreeSpace);
  EXPECT_EQ(workspace_mode_for({"forearm"}), train::WorkspaceMode::kTableTop);
  EXPECT_EQ(workspace_mode_for({}), train::WorkspaceMode::kTableTop);
}

TEST(LiveTraining, PublishesEventsGeometryAndAFrameState) {
  Published out;
  LiveTraining t(train::default_plan(), kFree, 7, out.publish());
  ASSERT_EQ(out.messages.size(), 1u);  // the (empty) geometry of session 1, retained
  EXPECT_EQ(out.messages[0]["type"], "train_geometry");
  EXPECT_EQ(out.keys[0], "train_geometry");
  EXPECT_TRUE(out.messages[0]["geometry"].is_null());
  EXPECT_EQ(out.messages[0]["workspace"]["mode"], "free_space");
  double time = 0.0;
  json state = feed(t, time, 3.0, kFree.home());  // the 2-s rest, then the first trial starts
  ASSERT_EQ(out.events("session_start").size(), 1u);
  ASSERT_EQ(out.events("trial_start").size(), 1u);
  EXPECT_EQ(out.events("session_start")[0]["session"]["seed"], 7);
  EXPECT_EQ(state["status"], "trial");
  EXPECT_EQ(state["exercise"], "reach");
  EXPECT_EQ(state["session"], 1);
  ASSERT_EQ(state["targets"].size(), 1u);
  EXPECT_EQ(state["targets"][0].size(), 4u);  // x, y, z, radius
  EXPECT_TRUE(state["time_left_s"].is_number());
  // One geometry message per trial, the one of the trial the state names.
  std::vector<json> geometries;
  for (const json& m : out.messages)
    if (m["type"] == "train_geometry") geometries.push_back(m);
  ASSERT_EQ(geometries.size(), 2u);
  const json& g = geometries[1];
  EXPECT_EQ(g["type"], "train_geometry");
  EXPECT_EQ(g["trial"], 1);
  EXPECT_EQ(g["geometry"]["exercise"], "reach");
  for (const json& m : out.messages) {
    EXPECT_EQ(m["v"], kStreamVersion);
    if (m["type"] == "train") {
      EXPECT_EQ(out.keys[&m - out.messages.data()], "");
    }
  }
  // The trial's target, reached: a success, in /api/trials with every TrialResult field.
  const json target = state["targets"][0];
  feed(t, time, 1.0, Vec3(target[0], target[1], target[2]));
  ASSERT_EQ(out.events("trial_end").size(), 1u);
  const TrainingApi api{&t, nullptr};
  const ApiResponse r = call(api, "GET", "/api/trials");
  ASSERT_EQ(r.status, 200);
  const json trials = json::parse(r.body);
  ASSERT_EQ(trials["trials"].size(), 1u);
  EXPECT_EQ(trials["trials"][0]["success"], true);
  for (std::string_view column : train::trial_csv_columns())
    EXPECT_TRUE(trials["trials"][0].contains(std::string(column))) << column;
  EXPECT_EQ(trials["summary"]["successes"], 1);
  EXPECT_EQ(trials["session"], 1);
  EXPECT_EQ(trials["workspace"]["mode"], "free_space");
}

TEST(LiveTraining, ControlsPauseResumeNextAndStart) {
  Published out;
  LiveTraining t(train::default_plan(), kFree, 1, out.publish());
  const TrainingApi api{&t, nullptr};
  double time = 0.0;
  feed(t, time, 3.0, kFree.home());
  auto post = [&](const std::string& action) {
    return call(api, "POST", "/api/control", json{{"action", action}}.dump());
  };
  EXPECT_EQ(post("resume").status, 409);  // not paused
  EXPECT_EQ(post("pause").status, 200);
  EXPECT_EQ(out.events("trial_end").back()["result"]["outcome"], "aborted");
  EXPECT_EQ(feed(t, time, 20.0, kFree.home())["status"], "paused");
  EXPECT_EQ(post("pause").status, 409);
  EXPECT_EQ(post("next").status, 409);
  EXPECT_EQ(post("resume").status, 200);
  EXPECT_EQ(feed(t, time, 3.0, kFree.home())["status"], "trial");
  EXPECT_EQ(post("next").status, 200);
  EXPECT_EQ(out.events("trial_end").back()["result"]["outcome"], "skipped");
  // start: the running session ends, a new one (number 2) begins with the next plan.
  ASSERT_EQ(call(api, "PUT", "/api/plan",
                 R"({"exercises":[{"exercise":"open_to_width","level":2,"repetitions":1}]})")
                .status,
            200);
  EXPECT_EQ(post("start").status, 200);
  ASSERT_EQ(out.events("session_end").size(), 1u);
  const json state = feed(t, time, 0.5, kFree.home());
  EXPECT_EQ(state["session"], 2);
  const json trials = json::parse(call(api, "GET", "/api/trials").body);
  EXPECT_EQ(trials["session"], 2);
  EXPECT_TRUE(trials["trials"].empty());
  EXPECT_EQ(trials["plan"]["exercises"][0]["exercise"], "open_to_width");
}

TEST(LiveTraining, BadPlansAreRefusedAndChangeNothing) {
  Published out;
  LiveTraining t(train::default_plan(), train::Workspace::table_top(0.30, 0.33), 1, out.publish());
  const TrainingApi api{&t, nullptr};
  const std::string before = call(api, "GET", "/api/plan").body;
  EXPECT_EQ(json::parse(before), train::plan_to_json(train::default_plan()));
  for (
      const std::string& bad : {
          std::string(R"({"exercises":[{"exercise":"juggle","level":1,"repetitions":1}]})"),
          std::string(
              R"({"exercises":[{"exercise":"grasp_and_place","level":1,"repetitions":1,"width_mm":-3}]})"),
          std::string(R"({"exercises":[{"exercise":"reach","level":6,"repetitions":1}]})"),
          std::string(R"({"exercises":[{"exercise":"reach","level":1,)"),
          std::string(R"({"exercises":[]})"), std::string(""), std::string("[1,2,3]"),
          std::string(R"({"exercises":[{"exercise":"range_of_motion","level":1,"repetitions":1,)"
                      R"("movement":"shoulder_flexion"}]})"),  // table-top: elbow only
      }) {
    const ApiResponse r = call(api, "PUT", "/api/plan", bad);
    EXPECT_EQ(r.status, 400) << bad;
    const json e = json::parse(r.body);
    ASSERT_TRUE(e.contains("error")) << r.body;
    EXPECT_EQ(r.body.find('\n'), r.body.size() - 1) << "one line: " << r.body;
    EXPECT_EQ(call(api, "GET", "/api/plan").body, before) << bad;
  }
  EXPECT_NE(json::parse(call(api, "PUT", "/api/plan",
                             R"({"exercises":[{"exercise":"juggle","level":1,"repetitions":1}]})")
                            .body)["error"]
                .get<std::string>()
                .find("unknown exercise \"juggle\""),
            std::string::npos);
  const ApiResponse good =
      call(api, "POST", "/api/plan",
           R"({"exercises":[{"exercise":"reach","level":3,"repetitions":2}]})");
  EXPECT_EQ(good.status, 200);
  EXPECT_EQ(json::parse(call(api, "GET", "/api/plan").body)["exercises"][0]["level"], 3);
  // The running session keeps its plan until the next start.
  EXPECT_EQ(json::parse(call(api, "GET", "/api/trials").body)["plan"],
            train::plan_to_json(train::default_plan()));
}

TEST(TrainingApi, RefusesWrongMethodsPathsAndBodies) {
  Published out;
  LiveTraining t(train::default_plan(), kFree, 1, out.publish());
  int recalibrations = 0;
  const TrainingApi api{&t, [&] { return ++recalibrations > 0; }};
  EXPECT_EQ(call(api, "GET", "/api/nothing").status, 404);
  EXPECT_EQ(call(api, "PUT", "/api/trials", "{}").status, 405);
  EXPECT_EQ(call(api, "GET", "/api/control").status, 405);
  EXPECT_EQ(call(api, "PUT", "/api/control", R"({"action":"pause"})").status, 405);
  for (const std::string& bad : {std::string("not json"), std::string("[]"), std::string("{}"),
                                 std::string(R"({"action":3})"), std::string(R"({"action":"fly"})"),
                                 std::string(R"({"action":"pause","extra":1})"),
                                 std::string(R"({"action":")") + std::string(5000, 'x') + "\"}"}) {
    const ApiResponse r = call(api, "POST", "/api/control", bad);
    EXPECT_EQ(r.status, 400) << bad.substr(0, 60);
    EXPECT_LT(r.body.size(), 300u) << "errors stay one short line";
  }
  EXPECT_EQ(call(api, "POST", "/api/control", R"({"action":"recalibrate"})").status, 200);
  EXPECT_EQ(recalibrations, 1);
  const TrainingApi not_running{&t, [] { return false; }};
  EXPECT_EQ(call(not_running, "POST", "/api/control", R"({"action":"recalibrate"})").status, 503);
  // Without training: the routes say so; recalibrate still works.
  const TrainingApi off{nullptr, [] { return true; }};
  EXPECT_EQ(call(off, "GET", "/api/trials").status, 404);
  EXPECT_EQ(call(off, "GET", "/api/plan").status, 404);
  EXPECT_EQ(call(off, "POST", "/api/control", R"({"action":"pause"})").status, 409);
  EXPECT_EQ(call(off, "POST", "/api/control", R"({"action":"recalibrate"})").status, 200);
}

}  // namespace
}  // namespace armtrack::live
