// A whole live session (`armtrack serve`, `armtrack demo`): board link, pipeline, exercise engine,
// server, sinks. See docs/streaming.md, 'Code'.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>
#include <string>

#include "armtrack/live/board_link.hpp"
#include "armtrack/live/live_training.hpp"
#include "armtrack/live/mqtt_sink.hpp"
#include "armtrack/live/osc_sink.hpp"
#include "armtrack/live/pipeline.hpp"
#include "armtrack/live/server.hpp"

namespace armtrack::live {

struct LiveSessionSettings {
  /// arm.json; empty → the board's own (an emulated scenario's) — required with a real port.
  std::filesystem::path arm_config;
  /// Sample rate to configure, Hz; 0 → the board's default, then arm.json's rate_hz.
  double rate_hz = 0.0;
  /// Folder of the session recordings (<UTC time>-<session id>.atlog).
  std::filesystem::path record_dir;
  ServerConfig server;
  /// Run the exercise engine on the poses (false: tracking only, `--no-training`).
  bool training = true;
  /// The plan of the first training session (`--plan`; later ones: PUT /api/plan); unset: the
  /// board's (an emulated training session's plan.json), else train::default_plan().
  std::optional<train::TrainingPlan> plan;
  /// Seed of the targets' placement (train::TrainingEngine); unset: the board's, else 1.
  std::optional<std::uint64_t> training_seed;
  std::optional<OscSettings> osc;
  std::optional<MqttSettings> mqtt;
  /// Told about the run and its training (a session store); may be null; must outlive the
  /// session.
  TrainingObserver* observer = nullptr;
  /// Further /api/ routes, asked in order before the training API (/api/trials, /api/plan,
  /// /api/control); each is called on the server's I/O thread.
  std::vector<ApiRoute> api_routes;
};

class LiveSession {
 public:
  /// `board` must outlive the session; the session opens it in start() and closes it in stop().
  LiveSession(LiveSessionSettings settings, BoardLink& board);
  ~LiveSession();
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  /// Starts server, board link and pipeline. Throws InputError/UsageError.
  void start();
  void stop();

  const std::string& session_id() const { return session_id_; }
  /// http(s)://host:port/?token=… and ws(s)://host:port/stream?token=…
  std::string viewer_url() const;
  std::string stream_url() const;
  const std::filesystem::path& recording() const { return recording_; }
  /// Device path the pipeline reads (the pty when emulating; valid after start()).
  std::string device_path() const;
  /// One status line: rate, frames, lost, dropped, viewers, calibration.
  std::string status_line() const;
  /// Non-empty when the acquisition gave up (its one-line error).
  std::string error() const;
  /// Non-empty when the session is not (or no longer) recorded: the folder is not writable or
  /// the disk filled (one line naming the file); tracking and streaming go on.
  std::string recording_error() const;

  Server* server() { return server_.get(); }
  Pipeline* pipeline() { return pipeline_.get(); }
  /// The exercise engine (nullptr without training; valid after start()).
  LiveTraining* training() { return training_.get(); }

 private:
  LiveSessionSettings settings_;
  BoardLink& board_;
  std::string device_path_;
  bool board_open_ = false;
  bool observer_running_ = false;  ///< run_started() was called, run_stopped() not yet
  std::string session_id_;
  std::filesystem::path recording_;
  int imu_count_ = 2;
  // The training outlives the server, whose API handler uses it.
  std::unique_ptr<LiveTraining> training_;
  std::atomic<Server*> publish_to_{nullptr};          // where training messages go once serving
  std::atomic<Pipeline*> running_pipeline_{nullptr};  // for the API's recalibrate
  std::unique_ptr<Server> server_;
  std::unique_ptr<FrameSink> ws_sink_;
  std::unique_ptr<OscSink> osc_;
  std::unique_ptr<MqttSink> mqtt_;
  std::unique_ptr<Pipeline> pipeline_;
};

/// Default folder of the recordings: $XDG_DATA_HOME/armtrack/sessions or
/// ~/.local/share/armtrack/sessions.
std::filesystem::path default_record_dir();

/// Host part for URLs: the listen address, or 127.0.0.1 for a wildcard address.
std::string url_host(const std::string& listen_address);

}  // namespace armtrack::live
