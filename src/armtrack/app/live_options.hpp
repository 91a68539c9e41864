// Options and the run loop shared by `armtrack serve` and `armtrack demo` (one behaviour, one
// set of flags): server, security, training plan, sinks, recording; runs until Ctrl-C.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "armtrack/app/clinic_wiring.hpp"
#include "armtrack/app/command.hpp"
#include "armtrack/app/retention_options.hpp"
#include "armtrack/app/server_options.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/app/store_recorder.hpp"
#include "armtrack/app/sync_options.hpp"
#include "armtrack/sync/background_sync.hpp"
#include "armtrack/sync/https_client.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/live/board_link.hpp"
#include "armtrack/live/live_session.hpp"
#include "armtrack/live/security.hpp"
#include "armtrack/train/plan.hpp"

namespace armtrack::app {

struct LiveOptions {
  live::LiveSessionSettings session;
  // The board: a serial device (serve --port) or the emulated board playing `scenario`.
  std::string port;
  std::vector<std::string> segments{"upper_arm", "forearm"};  // sensor ids' segments (--port)
  std::string scenario = "rehab-session";
  std::uint64_t seed = 1;
  std::string listen = "127.0.0.1";
  int http_port = 8080;
  std::string token;
  std::string web;
  bool insecure_http = false;  // --insecure-http: plain HTTP/MQTT off the machine (closed lab)
  std::string record_dir;
  // Home systems record every session: by default the oldest go once the folder passes 10 GB.
  io::RetentionPolicy retention{0.0, 10000.0};
  std::string plan;          // --plan FILE; empty = train::default_plan()
  bool no_training = false;  // --no-training: tracking only
  std::string osc;           // host:port
  std::string osc_mode = "both";
  bool left_arm = false;
  std::string mqtt;  // host:port
  std::string mqtt_prefix = "armtrack";
  std::string mqtt_user;
  std::string mqtt_password_file;
  std::string mqtt_ca, mqtt_cert, mqtt_key;
  unsigned mqtt_decimate = 1;
  bool open = false;
  double seconds = 0;             // stop after (tests); 0 = until Ctrl-C
  bool any_port_if_busy = false;  // demo: take a free port when --http-port's is in use
  std::string patient;            // --patient CODE: record the training in the session store
  std::string db;                 // --db
  SyncFlags sync;                 // --sync-to …: upload finished sessions to the clinic
  double sync_wait_s = 30;        // at the end, wait this long for the upload of the run's sessions
};

inline std::pair<std::string, std::uint16_t> parse_host_port(const std::string& text,
                                                             const std::string& flag,
                                                             std::uint16_t default_port) {
  const auto colon = text.rfind(':');
  std::string host = colon == std::string::npos ? text : text.substr(0, colon);
  int port = default_port;
  if (colon != std::string::npos) {
    try {
      port = std::stoi(text.substr(colon + 1));
    } catch (const std::exception&) {
      port = -1;
    }
  }
  if (host.empty() || port <= 0 || port > 65535) {
    throw UsageError(flag + " must be HOST[:PORT] (got '" + text + "')");
  }
  return {host, static_cast<std::uint16_t>(port)};
}

inline void add_live_options(CLI::App& sub, const std::shared_ptr<LiveOptions>& o) {
  auto& s = o->session;
  sub.add_option("--listen", o->listen,
                 "Address to bind; anything but loopback exposes the viewer to the network "
                 "and needs --tls-cert/--tls-key (the access token is always required)")
      ->capture_default_str();
  sub.add_option("--http-port", o->http_port, "HTTP/WebSocket port (0 = any free port)")
      ->capture_default_str();
  sub.add_option("--token", o->token,
                 "Access token (at least 16 characters); default: a random one, printed at start");
  sub.add_option("--allow-origin", s.server.allowed_origins,
                 "Also accept WebSocket connections and changes from pages of this origin "
                 "(scheme://host[:port], e.g. the public name of this server or a therapist's "
                 "viewer); repeatable. Always allowed: the loopback names and the --listen "
                 "address with --http-port (docs/streaming.md)");
  sub.add_option("--client-queue", s.server.client_queue_frames,
                 "Frames a viewer may fall behind before its oldest are dropped (per viewer; "
                 "raise it for a jittery remote link)")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{100000}));
  sub.add_option("--max-viewers", s.server.max_viewers,
                 "Most simultaneous viewers (more get 503); the default is what this server "
                 "sustained at the device rate in bench/README.md")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{1}, std::size_t{100000}));
  sub.add_option("--tls-cert", s.server.tls_cert, "PEM certificate chain: serve HTTPS/WSS only");
  sub.add_option("--tls-key", s.server.tls_key, "PEM private key of --tls-cert");
  add_insecure_http_option(sub, o->insecure_http);
  add_web_option(sub, o->web);
  sub.add_option("--record-dir", o->record_dir,
                 "Folder of the session recordings (default ~/.local/share/armtrack/sessions)");
  add_retention_options(sub, o->retention);
  sub.add_option("--plan", o->plan,
                 "Training plan (JSON, docs/training.md) of the first session (default: the "
                 "built-in plan; the viewer's API can replace it for the next start)");
  sub.add_flag("--no-training", o->no_training, "Tracking only: no exercises, no training API");
  sub.add_option("--osc", o->osc, "Send OSC/VMC to HOST[:PORT] (VMC's default port 39539)");
  sub.add_option("--osc-mode", o->osc_mode, "OSC messages: armtrack, vmc or both")
      ->capture_default_str();
  sub.add_flag("--left-arm", o->left_arm, "VMC bone names of the left arm");
  sub.add_option("--mqtt", o->mqtt, "Publish to the MQTT broker HOST[:PORT] (default port 1883)");
  sub.add_option("--mqtt-prefix", o->mqtt_prefix, "Topic prefix")->capture_default_str();
  sub.add_option("--mqtt-user", o->mqtt_user, "MQTT user name");
  sub.add_option("--mqtt-password-file", o->mqtt_password_file,
                 "File holding the MQTT password (or set ARMTRACK_MQTT_PASSWORD)");
  sub.add_option("--mqtt-ca", o->mqtt_ca, "CA certificate of the broker: connect with TLS");
  sub.add_option("--mqtt-cert", o->mqtt_cert, "Client certificate for the broker (TLS)");
  sub.add_option("--mqtt-key", o->mqtt_key, "Client key for the broker (TLS)");
  sub.add_option("--mqtt-decimate", o->mqtt_decimate, "Publish every n-th frame")
      ->capture_default_str();
  sub.add_flag("--open", o->open, "Open the viewer in the default browser");
  sub.add_option("--seconds", o->seconds, "Stop after this many seconds (default: Ctrl-C)");
  add_patient_option(sub, o->patient, o->db, "the training sessions and their trials");
  add_sync_options(sub, o->sync, "sync-");
  sub.add_option("--sync-wait", o->sync_wait_s,
                 "At the end, seconds to wait for the upload of this run's sessions (what is not "
                 "done stays queued for the next run or `armtrack sync`)")
      ->capture_default_str();
}

/// Completes the session settings from the flags (throws UsageError on bad combinations).
inline void finish_live_options(LiveOptions& o) {
  auto& s = o.session;
  if (o.http_port < 0 || o.http_port > 65535) throw UsageError("--http-port must be 0..65535");
  s.server.listen_address = o.listen;
  s.server.port = static_cast<std::uint16_t>(o.http_port);
  if (!o.token.empty() && o.token.size() < 16) {
    throw UsageError("--token must have at least 16 characters");
  }
  s.server.token = o.token.empty() ? live::random_token(16) : o.token;
  check_listen_tls(s.server, o.insecure_http);
  set_web_files(s.server, o.web);
  s.server.log = [](const std::string& line) { std::cerr << "armtrack: " << line << "\n"; };
  if (!o.record_dir.empty()) s.record_dir = o.record_dir;
  if (o.no_training && !o.plan.empty())
    throw UsageError("--plan and --no-training exclude each other");
  s.training = !o.no_training;
  if (!o.plan.empty()) s.plan = train::read_plan(o.plan);
  s.training_seed = o.seed;  // an emulated training session's own seed is the same
  if (!o.osc.empty()) {
    live::OscSettings osc;
    std::tie(osc.host, osc.port) = parse_host_port(o.osc, "--osc", 39539);
    if (o.osc_mode != "armtrack" && o.osc_mode != "vmc" && o.osc_mode != "both") {
      throw UsageError("--osc-mode must be armtrack, vmc or both");
    }
    osc.armtrack = o.osc_mode != "vmc";
    osc.vmc = o.osc_mode != "armtrack";
    osc.left_arm = o.left_arm;
    if (!live::is_loopback_address(osc.host))
      std::fprintf(stderr,
                   "armtrack: --osc %s: OSC is plain UDP (poses only, no patient code or token), "
                   "readable on the network it crosses\n",
                   osc.host.c_str());
    s.osc = osc;
  }
  if (!o.mqtt.empty()) {
    live::MqttSettings m;
    std::tie(m.host, m.port) = parse_host_port(o.mqtt, "--mqtt", 1883);
    m.prefix = o.mqtt_prefix;
    m.username = o.mqtt_user;
    if (!o.mqtt_password_file.empty()) {
      std::ifstream in(o.mqtt_password_file);
      if (!in) throw InputError(o.mqtt_password_file + ": cannot read the MQTT password");
      std::getline(in, m.password);
    } else if (const char* pw = std::getenv("ARMTRACK_MQTT_PASSWORD")) {
      m.password = pw;
    }
    m.ca_file = o.mqtt_ca;
    m.cert_file = o.mqtt_cert;
    m.key_file = o.mqtt_key;
    m.decimate = o.mqtt_decimate;
    if (!live::is_loopback_address(m.host) && m.ca_file.empty() && !o.insecure_http)
      throw UsageError("--mqtt " + m.host +
                       " is another machine: give --mqtt-ca (TLS to the broker) or "
                       "--insecure-http on a closed lab network");
    if (m.prefix.empty() || m.prefix.find_first_of("#+") != std::string::npos) {
      throw UsageError("--mqtt-prefix must be a non-empty topic without wildcards");
    }
    s.mqtt = m;
  }
}

/// The viewer's URL turned into the dashboard's, for a therapist's token:
/// "http://host:port/dashboard.html?token=THERAPIST_TOKEN".
inline std::string dashboard_url(const std::string& viewer_url) {
  return viewer_url.substr(0, viewer_url.find("/?")) + "/dashboard.html?token=THERAPIST_TOKEN";
}

/// Makes the board of the session (after the flags were checked): a serial port or the emulator.
using MakeBoard = std::function<std::unique_ptr<live::BoardLink>()>;

/// Runs a session on the board `make_board` gives until Ctrl-C (or --seconds); prints the URLs
/// on stdout.
inline int run_live_session(LiveOptions& o, const char* command, const MakeBoard& make_board) {
  finish_live_options(o);
  // The patient's record: checked before anything starts, told about every trial as it ends.
  // The store also answers the dashboard: its tokens, /api/clinic/, /api/replay/, the plan.
  std::unique_ptr<StoreRecorder> recorder;
  std::optional<ClinicWiring> clinic;
  if (!o.patient.empty()) {
    if (o.no_training) throw UsageError("--patient records training: drop --no-training");
    store::check_patient_code(o.patient);
    recorder = std::make_unique<StoreRecorder>(db_location(o.db), o.patient, command);
    o.session.observer = recorder.get();
    o.session.server.token_principal.patient_code = o.patient;  // the session token is theirs
    clinic = wire_clinic(o.session, db_location(o.db), o.patient, !o.plan.empty(), *recorder);
  } else if (!o.db.empty()) {
    throw UsageError("--db needs --patient CODE");
  }
  // Clinic sync in the background: the backlog now, this run's sessions when it ends.
  std::unique_ptr<sync::BackgroundSync> uploads;
  if (!o.sync.to.empty()) {
    if (o.patient.empty()) throw UsageError("--sync-to uploads the store's sessions: give --patient CODE");
    sync::UploadOptions u = sync_upload_options(o.sync, "sync-");
    sync::parse_remote_url(u.remote);
    const std::string cmd = command;
    u.log = [cmd](const std::string& line) {
      std::fprintf(stderr, "armtrack %s: sync: %s\n", cmd.c_str(), line.c_str());
    };
    uploads = std::make_unique<sync::BackgroundSync>(db_location(o.db), std::move(u));
  }
  const std::unique_ptr<live::BoardLink> board = make_board();
  std::optional<live::LiveSession> session_holder;
  session_holder.emplace(o.session, *board);
  try {
    try {
      session_holder->start();
    } catch (const live::ListenError& e) {
      if (!o.any_port_if_busy) throw;
      std::fprintf(stderr, "armtrack %s: %s; using a free port instead\n", command, e.what());
      session_holder.reset();
      o.session.server.port = 0;
      session_holder.emplace(o.session, *board);
      session_holder->start();
    }
  } catch (const live::ListenError&) {
    throw;
  } catch (const InputError& e) {
    // Perhaps a prescribed plan this board cannot play (a shoulder movement on a table-top
    // board): say which plan the start was given.
    if (!clinic || !clinic->plan) throw;
    throw InputError(std::string(e.what()) + " (starting with " + clinic->plan_note() +
                     "; --plan FILE plays another)");
  }
  live::LiveSession& session = *session_holder;
  if (clinic) clinic->training->store(session.training());
  const std::string viewer = session.viewer_url();
  std::printf("viewer: %s\nstream: %s\n", viewer.c_str(), session.stream_url().c_str());
  std::fflush(stdout);
  std::fprintf(stderr, "armtrack %s: session %s, device %s, recording %s%s\n", command,
               session.session_id().c_str(), session.device_path().c_str(),
               session.recording().string().c_str(),
               clinic && clinic->plan ? (", " + clinic->plan_note()).c_str() : "");
  if (clinic)
    std::fprintf(stderr,
                 "armtrack %s: dashboard for therapists: %s (`armtrack token add --role "
                 "therapist` makes a token)\n",
                 command, dashboard_url(viewer).c_str());
  housekeep_recordings(command, session.recording().parent_path(), o.retention,
                       session.recording());
  if (!live::is_loopback_address(o.listen)) {
    std::fprintf(
        stderr,
        "armtrack %s: listening on %s — reachable from the network; give the token only "
        "to the therapist%s\n",
        command, o.listen.c_str(),
        session.server()->tls() ? "" : " (NO TLS, --insecure-http: a closed lab network only)");
  }
  if (o.open) {
    const std::string cmd = "xdg-open '" + viewer + "' >/dev/null 2>&1 &";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "armtrack %s: could not open a browser; open the URL above\n", command);
    }
  }
  std::fprintf(stderr, "armtrack %s: Ctrl-C stops\n", command);
  const auto t0 = std::chrono::steady_clock::now();
  auto last_status = t0;
  int rc = 0;
  bool told_recording_error = false;
  while (!interrupted()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto now = std::chrono::steady_clock::now();
    if (o.seconds > 0 && now - t0 >= std::chrono::duration<double>(o.seconds)) break;
    if (const std::string err = session.error(); !err.empty()) {
      std::fprintf(stderr, "armtrack %s: %s\n", command, err.c_str());
      rc = 1;
      break;
    }
    if (!told_recording_error) {
      if (const std::string err = session.recording_error(); !err.empty()) {
        told_recording_error = true;
        std::fprintf(stderr, "armtrack %s: NOT RECORDING: %s; tracking and streaming go on\n",
                     command, err.c_str());
      }
    }
    if (now - last_status >= std::chrono::seconds(5)) {
      last_status = now;
      std::fprintf(stderr, "armtrack %s: %s\n", command, session.status_line().c_str());
    }
  }
  std::fprintf(stderr, "armtrack %s: stopping\n", command);
  if (clinic) clinic->training->store(nullptr);
  session.stop();
  if (const std::string err = session.recording_error(); !err.empty()) {
    std::fprintf(stderr, "armtrack %s: %s; NOT RECORDED: %s\n", command,
                 session.status_line().c_str(), err.c_str());
  } else {
    std::fprintf(stderr, "armtrack %s: %s; recording %s\n", command,
                 session.status_line().c_str(), session.recording().string().c_str());
  }
  if (uploads) {
    std::fprintf(stderr, "armtrack %s: uploading the finished sessions to %s (up to %.0f s)\n",
                 command, o.sync.to.c_str(), o.sync_wait_s);
    const sync::SyncReport r = uploads->finish(
        std::chrono::milliseconds(static_cast<long long>(o.sync_wait_s * 1000)));
    std::fprintf(stderr, "armtrack %s: sync: %d stored, %d already there, %d failed%s%s\n", command,
                 r.stored, r.already, r.failed, r.error.empty() ? "" : "; last error: ",
                 r.error.c_str());
  }
  return rc;
}

}  // namespace armtrack::app
