#include "armtrack/live/live_session.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/live/security.hpp"
#include "armtrack/live/training_api.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::live {

namespace {

class ServerSink final : public FrameSink {
 public:
  explicit ServerSink(Server& server) : server_(server) {}
  void publish(const LiveFrame& frame, const std::shared_ptr<const std::string>& json) override {
    server_.publish(json, frame.seq, frame.received);
  }

 private:
  Server& server_;
};

std::string utc_stamp() {
  return utc_now("%Y%m%dT%H%M%SZ");
}

}  // namespace

std::filesystem::path default_record_dir() {
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg) {
    return std::filesystem::path(xdg) / "armtrack" / "sessions";
  }
  if (const char* home = std::getenv("HOME"); home && *home) {
    return std::filesystem::path(home) / ".local" / "share" / "armtrack" / "sessions";
  }
  return "armtrack-sessions";
}

std::string url_host(const std::string& listen) {
  if (listen == "0.0.0.0" || listen == "::" || listen.empty()) return "127.0.0.1";
  if (listen.find(':') != std::string::npos && listen.front() != '[') return "[" + listen + "]";
  return listen;
}

LiveSession::LiveSession(LiveSessionSettings settings, BoardLink& board)
    : settings_(std::move(settings)), board_(board), session_id_(random_token(6)) {}

LiveSession::~LiveSession() {
  stop();
}

void LiveSession::start() {
  // What the board is and how the arm is built.
  PipelineSettings ps;
  arm::ArmConfig arm_config = settings_.arm_config.empty()
                                  ? board_.default_arm_config()
                                  : arm::read_arm_config(settings_.arm_config);
  ps.segments = board_.segments();
  if (settings_.rate_hz <= 0) settings_.rate_hz = board_.default_rate_hz();
  if (settings_.rate_hz <= 0) settings_.rate_hz = arm_config.rate_hz;
  if (!(settings_.rate_hz >= 1.0 && settings_.rate_hz <= 819.2)) {
    throw UsageError("the sample rate must be 1..819.2 Hz");
  }
  const auto period_us = static_cast<std::uint32_t>(std::lround(1e6 / settings_.rate_hz));
  arm_config.rate_hz = 1e6 / period_us;

  io::AcquisitionSettings& acq = ps.acquisition;
  acq.wire = {protocol::Format::kArmtrack, protocol::Encoding::kBinary};
  acq.sample_period_us = period_us;
  acq.imu_count = static_cast<int>(ps.segments.size());
  imu_count_ = acq.imu_count;
  acq.max_reconnects = -1;  // a live session keeps trying until it is stopped
  ps.arm = arm_config;

  // Recording: named by time and the random session id, never by the patient.
  if (settings_.record_dir.empty()) settings_.record_dir = default_record_dir();
  recording_ = settings_.record_dir / (utc_stamp() + "-" + session_id_ + ".atlog");
  ps.raw_log = recording_;

  // The exercises: the workspace mode follows the board's segments.
  std::string training_mode;
  if (settings_.training) {
    const train::WorkspaceMode mode = workspace_mode_for(ps.segments);
    training_mode = std::string(train::workspace_mode_name(mode));
    train::TrainingPlan plan = train::default_plan();
    if (settings_.plan) {
      plan = *settings_.plan;
    } else if (const std::string json = board_.training_plan_json(); !json.empty()) {
      plan = train::parse_plan(json, board_.name() + " plan.json");
    }
    std::uint64_t seed = board_.training_seed() ? board_.training_seed() : 1;
    if (settings_.training_seed) seed = *settings_.training_seed;
    training_ = std::make_unique<LiveTraining>(
        plan, train::workspace_from_config(arm_config, mode), seed,
        [this](std::string message, std::string key) {
          if (Server* s = publish_to_.load())
            s->publish_event(std::make_shared<const std::string>(std::move(message)),
                             std::move(key));
        },
        settings_.observer);
    ps.training = training_.get();
  }
  ServerConfig server_config = settings_.server;
  server_config.api = [training = training_.get(), this](const ApiRequest& request) {
    for (const auto& route : settings_.api_routes) {
      if (auto answer = route(request)) return *answer;
    }
    return handle_training_api({training,
                                [this] {
                                  Pipeline* p = running_pipeline_.load();
                                  return p && p->request_recalibration();
                                }},
                               request);
  };

  // Server first, so a port in use fails before anything else starts.
  server_ = std::make_unique<Server>(server_config);
  SessionInfo info;
  info.rate_hz = arm_config.rate_hz;
  info.imu_count = acq.imu_count;
  info.upper_arm_length_m = arm_config.upper_arm.length_m;
  info.forearm_length_m = arm_config.forearm.length_m;
  info.source = board_.name();
  info.filter = "arm-tracker";
  info.session_id = session_id_;
  info.training_mode = training_mode;
  server_->set_hello(encode_hello_message(info, true));
  publish_to_ = server_.get();
  if (training_) training_->announce();
  ws_sink_ = std::make_unique<ServerSink>(*server_);
  std::vector<FrameSink*> sinks{ws_sink_.get()};
  if (settings_.osc) {
    settings_.osc->upper_arm_length_m = arm_config.upper_arm.length_m;
    settings_.osc->forearm_length_m = arm_config.forearm.length_m;
    osc_ = std::make_unique<OscSink>(*settings_.osc);
    sinks.push_back(osc_.get());
  }
  if (settings_.mqtt) {
    settings_.mqtt->session_id = session_id_;
    settings_.mqtt->status_json = encode_hello_message(info, true);
    mqtt_ = std::make_unique<MqttSink>(*settings_.mqtt);
    sinks.push_back(mqtt_.get());
  }

  device_path_ = board_.open({period_us, acq.wire, acq.imu_count});
  board_open_ = true;
  acq.port = device_path_;
  if (settings_.observer && training_) {
    observer_running_ = true;
    settings_.observer->run_started({recording_, arm::arm_config_json(arm_config), board_.name()});
  }
  pipeline_ = std::make_unique<Pipeline>(ps, sinks);
  pipeline_->start();
  running_pipeline_ = pipeline_.get();
}

void LiveSession::stop() {
  running_pipeline_ = nullptr;
  if (pipeline_) pipeline_->stop();
  if (board_open_) board_.close();
  board_open_ = false;
  if (server_) server_->stop();
  mqtt_.reset();
  if (observer_running_) {
    observer_running_ = false;
    settings_.observer->run_stopped(training_->last_pose_s());
  }
}

std::string LiveSession::viewer_url() const {
  const bool tls = server_ && server_->tls();
  return std::string(tls ? "https://" : "http://") + url_host(settings_.server.listen_address) +
         ":" + std::to_string(server_ ? server_->port() : settings_.server.port) +
         "/?token=" + settings_.server.token;
}

std::string LiveSession::stream_url() const {
  const bool tls = server_ && server_->tls();
  return std::string(tls ? "wss://" : "ws://") + url_host(settings_.server.listen_address) + ":" +
         std::to_string(server_ ? server_->port() : settings_.server.port) +
         "/stream?token=" + settings_.server.token;
}

std::string LiveSession::device_path() const {
  return device_path_;
}

std::string LiveSession::status_line() const {
  if (!pipeline_) return "starting";
  const PipelineStats p = pipeline_->stats();
  const ServerStats s = server_ ? server_->stats() : ServerStats{};
  char buf[256];
  std::snprintf(
      buf, sizeof buf, "%s, %.1f Hz, %llu frames, lost %llu, dropped %llu, viewers %zu, %s %.0f%%",
      io::to_string(p.acquisition.state), p.acquisition.samples_per_s / std::max(1, imu_count_),
      static_cast<unsigned long long>(p.frames),
      static_cast<unsigned long long>(p.acquisition.lost_frames),
      static_cast<unsigned long long>(p.dropped), s.clients, calibration_state_name(p.calibration),
      100.0 * p.calibration_progress);
  return pipeline_->recording_error().empty() ? std::string(buf)
                                              : std::string(buf) + ", NOT RECORDING";
}

std::string LiveSession::error() const {
  return pipeline_ ? pipeline_->error() : "";
}

std::string LiveSession::recording_error() const {
  return pipeline_ ? pipeline_->recording_error() : "";
}

}  // namespace armtrack::live
