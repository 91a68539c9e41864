// `armtrack serve --emulate`: a WebSocket client (Beast, live::WsClient) receives the poses of
// the emulated board at its rate with consecutive sequence numbers, and the poses equal those of
// the offline twin (the session's raw log replayed through decoder, codec and arm tracker).
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/live/live_training.hpp"
#include "armtrack/live/pose_chain.hpp"
#include "armtrack/live/server.hpp"
#include "armtrack/live/ws_client.hpp"
#include "armtrack/sim/scenario.hpp"
#include "armtrack/simulate/simulated_arm.hpp"
#include "armtrack/simulate/training_patient.hpp"
#include "armtrack/train/training_engine.hpp"
#include "testing.hpp"

namespace armtrack {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

constexpr const char* kToken = "integration-test-token-0123456789";

/// `armtrack ARGS…` in the background with stdout+stderr on a pipe.
class Process {
 public:
  explicit Process(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::dup2(fds[1], 2);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<char*> argv;
      std::string exe = testing::armtrack_exe().string();
      argv.push_back(exe.data());
      std::vector<std::string> copy = args;
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
  }
  ~Process() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (fd_ >= 0) ::close(fd_);
  }
  /// Reads output until `pattern` matches (returns the match) or `timeout`.
  std::smatch wait_for(const std::regex& pattern, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::smatch m;
    while (std::chrono::steady_clock::now() < deadline) {
      if (std::regex_search(output_, m, pattern)) return m;
      pump(50);
    }
    return m;
  }
  void pump(int ms) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, ms) > 0) {
      char buf[4096];
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n > 0) output_.append(buf, static_cast<std::size_t>(n));
    }
  }
  /// SIGINT, then the exit code (−1 if it had to be killed after 10 s).
  int interrupt() {
    ::kill(pid_, SIGINT);
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        for (int i = 0; i < 5; ++i) pump(10);
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      pump(20);
    }
    return -1;
  }
  const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  bool exited_ = false;
  std::string output_;
};

Quat quat_of(const json& q) {
  return Quat(q[0], q[1], q[2], q[3]);
}
Vec3 vec_of(const json& v) {
  return Vec3(v[0], v[1], v[2]);
}

TEST(LiveServe, StreamsTheEmulatedBoardAndMatchesTheOfflineReplay) {
  testing::TempDir dir;
  // Every pose is compared below, so this client must not lose any: a deep queue (60 s) rides out
  // the stalls of a loaded CI machine (the default 0.3 s dropped 27 frames once under ctest -j2).
  Process serve({"serve", "--emulate", "--scenario", "rehab-session", "--http-port", "0", "--token",
                 kToken, "--record-dir", (dir / "rec").string(), "--seconds", "120",
                 "--client-queue", "6000"});
  const auto m = serve.wait_for(std::regex(R"(stream: ws://127\.0\.0\.1:(\d+)/stream)"), 30s);
  ASSERT_FALSE(m.empty()) << serve.output();
  const auto port = static_cast<std::uint16_t>(std::stoi(m[1].str()));

  live::WsClientOptions o;
  o.port = port;
  o.token = kToken;
  live::WsClient client(o);
  const json hello = json::parse(client.read(10s).value_or("{}"));
  ASSERT_EQ(hello.value("type", ""), "hello") << hello.dump();
  const double rate = hello["rate_hz"];
  ASSERT_GT(rate, 50.0);

  // The poses of the whole start protocol (still N-pose, elbow and shoulder cycles, ≈ 30 s) and
  // two seconds of tracking after it: `armtrack arm` below needs the complete protocol.
  std::vector<json> poses;
  std::vector<json> train_events;  // the exercise engine's, on the same stream
  std::size_t tracking = 0;
  const auto t_start = std::chrono::steady_clock::now();
  while (tracking < static_cast<std::size_t>(2 * rate)) {
    auto text = client.read(5s);
    ASSERT_TRUE(text.has_value()) << "no pose within 5 s; " << serve.output();
    json msg = json::parse(*text);
    if (msg["type"] == "train") train_events.push_back(msg["event"]);
    if (msg["type"] == "train" || msg["type"] == "train_geometry") continue;
    ASSERT_EQ(msg["type"], "pose");
    if (msg["calibration"]["state"] == "tracking") ++tracking;
    poses.push_back(std::move(msg));
    ASSERT_LT(poses.size(), static_cast<std::size_t>(90 * rate)) << "never calibrated";
    serve.pump(0);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  client.close();
  EXPECT_EQ(serve.interrupt(), 0) << serve.output();

  // Consecutive sequence numbers and device counters, device time = counter / rate.
  for (std::size_t i = 1; i < poses.size(); ++i) {
    ASSERT_EQ(poses[i]["seq"].get<std::uint64_t>(), poses[i - 1]["seq"].get<std::uint64_t>() + 1);
    ASSERT_EQ(poses[i]["counter"].get<std::uint64_t>(),
              poses[i - 1]["counter"].get<std::uint64_t>() + 1);
    EXPECT_NEAR(poses[i]["t"].get<double>() - poses[i - 1]["t"].get<double>(), 1.0 / rate, 1e-9);
  }
  EXPECT_EQ(poses.front()["frame"], "body");
  EXPECT_EQ(poses.front()["quat_order"], "wxyz");
  // At the device's rate: the poses arrived in real time (generous bounds: a loaded machine).
  EXPECT_GT(poses.size() / wall_s, 0.7 * rate);
  EXPECT_LT(poses.size() / wall_s, 1.5 * rate);

  // The recording, replayed offline through the same chain, gives the same poses, bit for bit.
  std::vector<std::filesystem::path> logs;
  for (const auto& e : std::filesystem::directory_iterator(dir / "rec")) logs.push_back(e.path());
  ASSERT_EQ(logs.size(), 1u);
  EXPECT_EQ(logs[0].extension(), ".atlog");
  EXPECT_EQ(logs[0].filename().string().find("rehab"), std::string::npos);
  sim::ScenarioOptions so;
  so.seed = 1;
  const auto scenario = sim::make_scenario("rehab-session", so);
  arm::ArmConfig config = simulate::arm_config_of(*scenario->arm_description());
  config.rate_hz = 1e6 / std::lround(1e6 / scenario->rate_hz());
  std::map<std::uint64_t, live::LiveFrame> offline;
  live::replay_raw_log(logs[0], config, [&](const live::LiveFrame& f) { offline[f.seq] = f; });
  ASSERT_GE(offline.size(), poses.size());
  for (const json& p : poses) {
    const auto seq = p["seq"].get<std::uint64_t>();
    ASSERT_TRUE(offline.count(seq)) << seq;
    const live::LiveFrame& f = offline[seq];
    SCOPED_TRACE("seq " + std::to_string(seq));
    EXPECT_EQ(p["counter"].get<std::uint32_t>(), f.counter);
    EXPECT_EQ(p["t"].get<double>(), f.pose.t);
    EXPECT_TRUE(quat_of(p["segments"]["upper_arm"]["q"]).coeffs() == f.pose.upper_arm.coeffs());
    EXPECT_TRUE(quat_of(p["segments"]["forearm"]["q"]).coeffs() == f.pose.forearm.coeffs());
    EXPECT_TRUE(vec_of(p["joints"]["elbow"]) == f.pose.elbow);
    EXPECT_TRUE(vec_of(p["joints"]["hook"]) == f.pose.hook);
    EXPECT_EQ(p["hook_open_mm"].get<double>(), f.pose.hook_open_mm);
    EXPECT_EQ(p["calibration"]["state"], live::calibration_state_name(f.pose.calibration));
  }

  // The exercise engine on the replayed poses (the offline re-scoring) reports what the live
  // one streamed: the same state at every pose and the same events.
  train::TrainingEngine engine(
      train::default_plan(), train::workspace_from_config(config, train::WorkspaceMode::kFreeSpace),
      /*seed=*/1);
  std::vector<json> offline_events;
  for (const json& p : poses) {
    for (const auto& e : engine.update(offline[p["seq"].get<std::uint64_t>()].pose))
      offline_events.push_back(e.to_json());
    ASSERT_EQ(p["train"]["status"], train::status_name(engine.status())) << p["seq"];
    ASSERT_EQ(p["train"]["t"], engine.state_json()["t"]);
  }
  EXPECT_EQ(train_events, offline_events);
  EXPECT_FALSE(offline_events.empty()) << "the session started once tracking";

  // And the offline command line: `armtrack convert` the recording, `armtrack arm` the CSV. Its
  // numbers pass through CSV text, so they agree to the CSV's precision, not bit for bit.
  const auto stem = dir / "offline";
  const auto conv = testing::run_armtrack("convert --input '" + logs[0].string() + "' --output '" +
                                          stem.string() + "'");
  ASSERT_EQ(conv.exit_code, 0) << conv.output;
  std::ofstream(dir / "arm.json") << arm::arm_config_json(config);
  const auto arm = testing::run_armtrack("arm --input '" + stem.string() + ".csv' --config '" +
                                         (dir / "arm.json").string() + "' --output '" +
                                         (dir / "poses.csv").string() + "'");
  ASSERT_EQ(arm.exit_code, 0) << arm.output;
  std::ifstream csv(dir / "poses.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  for (std::stringstream hs(line); std::getline(hs, line, ',');) header.push_back(line);
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t ct = col("t"), chx = col("hook_x"), chy = col("hook_y"), chz = col("hook_z");
  ASSERT_LT(chz, header.size()) << "no hook_z column";
  std::map<long long, Vec3> offline_hook;  // by sample number
  for (std::string row; std::getline(csv, row);) {
    std::vector<double> v;
    for (std::stringstream rs(row); std::getline(rs, line, ',');) {
      v.push_back(line.empty() ? kNaN : std::stod(line));
    }
    if (v.size() <= chz) continue;
    offline_hook[std::llround(v[ct] * rate)] = Vec3(v[chx], v[chy], v[chz]);
  }
  std::size_t compared = 0;
  for (const json& p : poses) {
    const auto it = offline_hook.find(std::llround(p["t"].get<double>() * rate));
    if (it == offline_hook.end()) continue;
    ++compared;
    EXPECT_LT((it->second - vec_of(p["joints"]["hook"])).norm(), 1e-4)
        << "t " << p["t"] << ": armtrack arm " << it->second.transpose() << ", stream "
        << vec_of(p["joints"]["hook"]).transpose();
  }
  EXPECT_GT(compared, poses.size() * 9 / 10);
}

TEST(LiveServe, RefusesRequestsWithoutTheToken) {
  testing::TempDir dir;
  Process serve({"serve", "--emulate", "--http-port", "0", "--token", kToken, "--record-dir",
                 (dir / "rec").string(), "--seconds", "30"});
  const auto m = serve.wait_for(std::regex(R"(viewer: http://127\.0\.0\.1:(\d+)/\?token=)"), 30s);
  ASSERT_FALSE(m.empty()) << serve.output();
  const auto port = static_cast<std::uint16_t>(std::stoi(m[1].str()));
  const std::string req = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  EXPECT_EQ(live::http_status(live::raw_http_exchange("127.0.0.1", port, req, 3000ms)), 401);
  live::WsClientOptions o;
  o.port = port;
  try {
    live::WsClient c(o);
    ADD_FAILURE() << "stream without token accepted";
  } catch (const live::HandshakeRefused& e) {
    EXPECT_EQ(e.status, 401);
  }
  EXPECT_EQ(serve.interrupt(), 0) << serve.output();
  EXPECT_NE(serve.output().find("refused GET"), std::string::npos) << serve.output();
}

TEST(LiveDemo, TakesAFreePortWhenItsPortIsInUse) {
  live::ServerConfig busy_cfg;
  busy_cfg.port = 0;
  live::Server busy(busy_cfg);
  const std::string busy_port = std::to_string(busy.port());
  testing::TempDir dir;
  Process demo({"demo", "--http-port", busy_port, "--token", kToken, "--record-dir",
                (dir / "rec").string(), "--seconds", "30"});
  const auto m = demo.wait_for(std::regex(R"(viewer: http://127\.0\.0\.1:(\d+)/\?token=)"), 30s);
  ASSERT_FALSE(m.empty()) << demo.output();
  EXPECT_NE(m[1].str(), busy_port);
  EXPECT_NE(demo.output().find("cannot listen on 127.0.0.1:" + busy_port), std::string::npos)
      << demo.output();
  EXPECT_NE(demo.output().find("using a free port instead"), std::string::npos) << demo.output();
  EXPECT_EQ(demo.interrupt(), 0) << demo.output();
  // serve does not: the port it was given is the one its clients expect.
  const auto r = testing::run_armtrack("serve --emulate --http-port " + busy_port +
                                       " --record-dir " + (dir / "rec").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot listen on 127.0.0.1:" + busy_port), std::string::npos)
      << r.output;
}

/// The emulated session's port once serve/demo printed its URLs (0 if it did not).
std::uint16_t port_of(Process& p) {
  const auto m = p.wait_for(std::regex(R"(viewer: http://127\.0\.0\.1:(\d+)/\?token=)"), 30s);
  return m.empty() ? 0 : static_cast<std::uint16_t>(std::stoi(m[1].str()));
}

std::string api_get(std::uint16_t port, const std::string& path) {
  return live::raw_http_exchange("127.0.0.1", port,
                                 "GET " + path +
                                     " HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: "
                                     "Bearer " +
                                     std::string(kToken) + "\r\nConnection: close\r\n\r\n",
                                 3000ms);
}

// The exercise engine runs on the live poses: the hello names its mode, a new viewer gets the
// retained geometry message, every pose carries the engine's state, the API answers; with
// --no-training none of it; a bad --plan file is refused before anything starts.
TEST(LiveServe, TrainingOnTheStreamAndTheApi) {
  testing::TempDir dir;
  for (const bool training : {true, false}) {
    std::vector<std::string> args{"serve",     "--emulate", "--http-port",  "0",
                                  "--token",   kToken,      "--record-dir", (dir / "rec").string(),
                                  "--seconds", "30"};
    if (!training) args.push_back("--no-training");
    Process serve(args);
    const auto port = port_of(serve);
    ASSERT_NE(port, 0) << serve.output();
    live::WsClientOptions o;
    o.port = port;
    o.token = kToken;
    live::WsClient c(o);
    const json hello = json::parse(c.read(5000ms).value_or("{}"));
    if (training) {
      EXPECT_EQ(hello["training"], "free_space");
      const json geometry = json::parse(c.read(5000ms).value_or("{}"));
      EXPECT_EQ(geometry["type"], "train_geometry");
      EXPECT_EQ(geometry["workspace"]["mode"], "free_space");
    } else {
      EXPECT_TRUE(hello["training"].is_null());
    }
    const json pose = json::parse(c.read(5000ms).value_or("{}"));
    ASSERT_EQ(pose["type"], "pose");
    const std::string trials = api_get(port, "/api/trials");
    if (training) {
      EXPECT_EQ(pose["train"]["status"], "waiting_calibration");
      EXPECT_EQ(pose["train"]["session"], 1);
      EXPECT_EQ(live::http_status(trials), 200) << trials;
      EXPECT_NE(trials.find("\"trials\":[]"), std::string::npos) << trials;
      EXPECT_EQ(live::http_status(api_get(port, "/api/plan")), 200);
    } else {
      EXPECT_FALSE(pose.contains("train"));
      EXPECT_EQ(live::http_status(trials), 404);
    }
    c.close();
    EXPECT_EQ(serve.interrupt(), 0) << serve.output();
  }
  std::ofstream(dir / "bad.json")
      << R"({"exercises":[{"exercise":"juggle","level":1,"repetitions":1}]})";
  const auto bad = testing::run_armtrack("serve --emulate --plan " + (dir / "bad.json").string() +
                                         " --record-dir " + (dir / "rec").string());
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("unknown exercise \"juggle\""), std::string::npos) << bad.output;
}

TEST(LiveServe, BadUsageExitsTwo) {
  const auto r = testing::run_armtrack("serve");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const auto r2 = testing::run_armtrack("serve --emulate --token short");
  EXPECT_EQ(r2.exit_code, 2) << r2.output;
}


// The one-IMU board through the live chain: a forearm-only board (sensor id 0 = forearm) runs
// the table-top tracker, the exercise engine gets table-top poses and reports trials; boards that
// do not fit the arm.json are refused with one line.
TEST(LiveTableTop, ForearmOnlyBoardThroughThePoseChainProducesTrainingEvents) {
  simulate::register_training_scenarios();
  sim::ScenarioOptions so;
  so.seed = 3;
  const auto scenario = sim::make_scenario("training-session-table", so);
  ASSERT_EQ(scenario->segments(), std::vector<std::string>{"forearm"});
  arm::ArmConfig config = simulate::arm_config_of(*scenario->arm_description());
  const double period = std::lround(1e6 / scenario->rate_hz()) * 1e-6;
  config.rate_hz = 1.0 / period;
  live::PoseChain chain(config, scenario->segments());
  EXPECT_EQ(chain.mode(), arm::TrackingMode::kTableTop);
  const train::WorkspaceMode mode = live::workspace_mode_for(scenario->segments());
  ASSERT_EQ(mode, train::WorkspaceMode::kTableTop);
  std::vector<json> events;
  live::LiveTraining training(train::default_plan(), train::workspace_from_config(config, mode),
                              so.seed, [&](std::string message, std::string) {
                                const json m = json::parse(message);
                                if (m["type"] == "train") events.push_back(m["event"]);
                              });
  sim::BoardSource& source = scenario->source();
  int trial_ends = 0, successes = 0;
  bool saw_tracking = false;
  for (std::uint32_t k = 0; k * period < 150.0 && trial_ends < 6; ++k) {
    const double t = k * period;
    const sim::BoardReading r = source.sample(t);
    ImuSample s;
    s.counter = k;
    s.sensor_id = 0;
    s.t = t;
    s.gyr = r.imu[0].gyr;
    s.acc = r.imu[0].acc;
    s.temp_c = r.imu[0].temp_c;
    s.cable_mm = r.cable_mm;
    auto frame = chain.add(s);
    ASSERT_TRUE(frame) << "one IMU: every sample is a frame";
    EXPECT_FALSE(frame->imu[0].present);
    EXPECT_TRUE(frame->imu[1].present);
    EXPECT_EQ(frame->pose.mode, arm::TrackingMode::kTableTop);
    if (frame->pose.calibration == arm::CalibrationState::kTracking && !saw_tracking) {
      saw_tracking = true;
      const json msg = json::parse(live::encode_pose_message(*frame, {}));
      EXPECT_EQ(msg["tracking"], "table_top");
      EXPECT_TRUE(msg["angles_rad"]["shoulder_elevation"].is_null());
      EXPECT_TRUE(msg["angles_rad"]["elbow_flexion"].is_number());
    }
    events.clear();
    const json state = training.update(frame->pose);
    for (const json& e : events) {
      if (e["type"] != "trial_end") continue;
      ++trial_ends;
      successes += e["result"]["success"].get<bool>() ? 1 : 0;
    }
    (void)state;
  }
  EXPECT_TRUE(saw_tracking);
  EXPECT_GE(trial_ends, 5);
  EXPECT_GE(successes, 4);  // the 4th reach is the deliberate timeout
  EXPECT_EQ(json::parse(training.trials_json().dump())["workspace"]["mode"], "table_top");

  // Boards and arm.json that do not fit: one-line errors, not a wrong pose.
  const auto refused = [&](const std::vector<std::string>& segments, const arm::ArmConfig& c,
                           const std::string& what) {
    try {
      live::PoseChain bad(c, segments);
      ADD_FAILURE() << "accepted " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused({"upper_arm"}, config, "needs an IMU on the forearm");
  refused({"upper_arm", "forearm"}, config, "segments.upper_arm.mounting");
  sim::ScenarioOptions two;
  const auto rehab = sim::make_scenario("rehab-session", two);
  refused({"forearm"}, simulate::arm_config_of(*rehab->arm_description()),
          "'table-top' start protocol");
}

}  // namespace
}  // namespace armtrack
