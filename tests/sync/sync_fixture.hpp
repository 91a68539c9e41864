// Clinic sync's test and benchmark set-up: a self-signed certificate, a synthetic raw log of
// valid records (io::RawLogWriter) at the board link's byte rate, a home store with one finished
// session of it, and a clinic server (live::Server + sync::ClinicSync, TLS) on a store.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "armtrack/io/raw_log.hpp"
#include "armtrack/live/server.hpp"
#include "armtrack/store/session_store.hpp"
#include "armtrack/sync/clinic_api.hpp"

namespace armtrack::testing {

/// cert.pem and key.pem in `dir`, for 127.0.0.1 and localhost (subjectAltName).
inline void make_certificate(const std::filesystem::path& dir, const std::string& cn = "127.0.0.1") {
  const std::string cmd =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=" + cn +
      " -addext subjectAltName=IP:127.0.0.1,DNS:localhost -keyout '" + (dir / "key.pem").string() +
      "' -out '" + (dir / "cert.pem").string() + "' >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("openssl CLI missing");
}

/// A raw log of `seconds` at `bytes_per_second` of serial data (one record per 10.38 ms sample
/// period, pseudo-random bytes), plus the config record. Returns its size.
inline std::uint64_t write_raw_log(const std::filesystem::path& path, double seconds,
                                   double bytes_per_second = 11176, std::uint32_t seed = 1) {
  io::RawLogWriter w(path, std::chrono::milliseconds(60000));
  w.config(R"({"format":"armtrack","period_us":10380,"imus":4,"port":"synthetic"})");
  std::mt19937 rng(seed);
  const double period = 0.01038;
  const auto per_record = static_cast<std::size_t>(bytes_per_second * period);
  std::vector<std::uint8_t> bytes(per_record);
  w.stream_start(0);
  const auto records = static_cast<std::uint64_t>(seconds / period);
  for (std::uint64_t k = 0; k < records; ++k) {
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    w.serial(bytes, static_cast<std::uint64_t>(static_cast<double>(k) * period * 1e9));
  }
  w.close();
  return std::filesystem::file_size(path);
}

inline train::TrialResult trial(int n) {
  train::TrialResult t;
  t.trial = n;
  t.exercise = train::ExerciseKind::kReach;
  t.level = 1 + n % 3;
  t.start_s = 10.0 * n + 0.123456789;
  t.end_s = 10.0 * n + 7.1;
  t.success = n % 2 == 0;
  t.outcome = t.success ? train::Outcome::kSuccess : train::Outcome::kTimeout;
  t.movement_time_s = 5.5 + n / 7.0;
  t.endpoint_error_m = 0.0123 * n;
  t.sparc = -1.0 / 3.0;
  return t;
}

/// A finished session of `patient` in `home` with `trials` trials and the raw log `log`.
inline std::int64_t add_finished_session(store::SessionStore& home, const std::string& patient,
                                         const std::filesystem::path& log, int trials,
                                         int live_session = 1) {
  if (!home.find_patient(patient)) {
    store::Patient p;
    p.code = patient;
    p.side = "left";
    p.forearm_length_m = 0.27;
    p.device = "/dev/rfcomm0";
    home.add_patient(p);
  }
  store::NewSession s;
  s.patient = patient;
  s.source = "demo";
  s.plan_json = R"({"exercises":[{"kind":"reach","repetitions":3}]})";
  s.seed = 7;
  s.arm_config_json = R"({"rate_hz":96.34})";
  s.raw_log = std::filesystem::absolute(log);
  s.live_session = live_session;
  s.calibration = "/home/someone/private/board.cal";
  const std::int64_t id = home.begin_session(s);
  std::vector<train::TrialResult> ts;
  for (int i = 1; i <= trials; ++i) ts.push_back(trial(i));
  home.add_trials(id, ts);
  home.add_control(id, {12.5, "pause"});
  home.add_control(id, {20.0, "resume"});
  home.end_session(id, "complete", 3600.0, store::file_sha256(log));
  return id;
}

/// A clinic server on loopback (TLS with `dir`/cert.pem) storing into `location`; `tokens`:
/// token → patient code of each home system.
class Clinic {
 public:
  Clinic(const std::string& location, const std::filesystem::path& dir,
         std::vector<std::pair<std::string, std::string>> tokens)
      : store_(location), tokens_(std::move(tokens)) {
    sync_ = std::make_shared<sync::ClinicSync>(sync::ClinicSyncConfig{&store_, dir / "clinic-data", {}});
    live::ServerConfig cfg;
    cfg.port = 0;
    cfg.tls_cert = dir / "cert.pem";
    cfg.tls_key = dir / "key.pem";
    cfg.token = "never-shown-clinic-session-token";
    cfg.token_principal = {live::Role::patient, "none", ""};
    cfg.authenticate = [this](std::string_view t) -> std::optional<live::Principal> {
      for (const auto& [token, code] : tokens_)
        if (token == t) return live::Principal{live::Role::patient, "home-" + code, code};
      return std::nullopt;
    };
    cfg.api_bodies = sync::ClinicSync::body_rules();
    auto route = sync_;
    cfg.api = [route](const live::ApiRequest& r) -> live::ApiResponse {
      if (auto a = (*route)(r)) return *a;
      return {404, "{\"error\":\"no API\"}"};
    };
    server_ = std::make_unique<live::Server>(cfg);
  }
  ~Clinic() { server_->stop(); }
  std::uint16_t port() const { return server_->port(); }
  store::SessionStore& store() { return store_; }
  sync::ClinicSync& sync() { return *sync_; }

 private:
  store::SessionStore store_;
  std::vector<std::pair<std::string, std::string>> tokens_;
  std::shared_ptr<sync::ClinicSync> sync_;
  std::unique_ptr<live::Server> server_;
};

}  // namespace armtrack::testing
