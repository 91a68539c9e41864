// `armtrack clinic serve`: the clinic server home systems upload finished sessions to
// (docs/clinic.md) — live::Server without a board, HTTPS only, with the sync API of
// sync/clinic_api.hpp storing into a session store (PostgreSQL or SQLite) and a data folder.
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include "armtrack/app/command.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/live/security.hpp"
#include "armtrack/live/server.hpp"
#include "armtrack/sync/clinic_api.hpp"
#include "armtrack/sync/home_tokens.hpp"

namespace armtrack::app {
namespace {

struct ClinicOptions {
  std::string db;
  std::string listen = "127.0.0.1";
  int port = 8443;
  std::string tls_cert, tls_key;
  std::string data_dir;
  std::string home_tokens;
  double seconds = 0;
};

int run_clinic_serve(const ClinicOptions& o) {
  if (o.port < 0 || o.port > 65535) throw UsageError("--port must be 0..65535");
  if (o.tls_cert.empty() || o.tls_key.empty())
    throw UsageError("the clinic server runs HTTPS only: give --tls-cert and --tls-key");
  if (o.data_dir.empty()) throw UsageError("give --data-dir (where the uploaded raw logs go)");
  if (o.home_tokens.empty())
    throw UsageError("give --home-tokens FILE (a line \"CODE TOKEN\" per home system)");
  const auto authenticate = sync::read_home_tokens(o.home_tokens);
  store::SessionStore db(db_location(o.db));
  auto log = [](const std::string& line) { std::cerr << "armtrack clinic: " << line << "\n"; };
  auto clinic = std::make_shared<sync::ClinicSync>(sync::ClinicSyncConfig{&db, o.data_dir, log});
  live::ServerConfig cfg;
  cfg.listen_address = o.listen;
  cfg.port = static_cast<std::uint16_t>(o.port);
  cfg.tls_cert = o.tls_cert;
  cfg.tls_key = o.tls_key;
  // No session token: every request must carry a home system's token. This one is never shown
  // and belongs to no patient (the sync API answers it 403).
  cfg.token = live::random_token(32);
  cfg.token_principal = {live::Role::patient, "none", ""};
  cfg.authenticate = authenticate;
  cfg.api_bodies = sync::ClinicSync::body_rules();
  cfg.api = [clinic](const live::ApiRequest& r) -> live::ApiResponse {
    if (auto a = (*clinic)(r)) return *a;
    return {404, "{\"error\": \"no API at this path\"}\n"};
  };
  cfg.log = log;
  live::Server server(cfg);
  std::printf("clinic: https://%s:%u/ (sync API under /api/sync/), store %s, data %s\n",
              o.listen.c_str(), server.port(), store::redact_url(db_location(o.db)).c_str(),
              o.data_dir.c_str());
  std::fflush(stdout);
  std::fprintf(stderr, "armtrack clinic: Ctrl-C stops\n");
  const auto t0 = std::chrono::steady_clock::now();
  while (!interrupted()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (o.seconds > 0 &&
        std::chrono::steady_clock::now() - t0 >= std::chrono::duration<double>(o.seconds))
      break;
  }
  server.stop();
  return 0;
}

const Registration reg{
    "clinic", "Clinic server: receives the home systems' finished sessions over HTTPS",
    [](CLI::App& sub) {
      sub.require_subcommand(1);
      auto o = std::make_shared<ClinicOptions>();
      auto* serve = sub.add_subcommand(
          "serve", "Serve the sync API (docs/clinic.md): resumable, idempotent uploads of "
                   "finished sessions and their raw logs into --db and --data-dir");
      add_db_option(*serve, o->db);
      serve->add_option("--listen", o->listen, "Address to bind (0.0.0.0: every interface)")
          ->capture_default_str();
      serve->add_option("--port", o->port, "HTTPS port (0 = any free port)")->capture_default_str();
      serve->add_option("--tls-cert", o->tls_cert, "PEM certificate chain of this server")
          ->required();
      serve->add_option("--tls-key", o->tls_key, "PEM private key of --tls-cert")->required();
      serve->add_option("--data-dir", o->data_dir,
                        "Folder of the uploaded raw logs (logs/CODE/SHA256.atlog) and partial "
                        "uploads (incoming/)")
          ->required();
      serve->add_option("--home-tokens", o->home_tokens,
                        "File of \"CODE TOKEN\" lines: each home system's token and its "
                        "patient (a token uploads only that patient's sessions)")
          ->required();
      serve->add_option("--seconds", o->seconds, "Stop after this many seconds (default: Ctrl-C)");
      return [o, serve]() -> int {
        if (serve->parsed()) return run_clinic_serve(*o);
        return 2;
      };
    }};

}  // namespace
}  // namespace armtrack::app
