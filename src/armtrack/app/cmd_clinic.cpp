// `armtrack clinic serve`: the clinic server (docs/clinic.md) — live::Server without a board:
// the sync API of sync/clinic_api.hpp (home systems upload finished sessions into a session
// store, PostgreSQL or SQLite, and a data folder) and the therapist's dashboard and replay over
// that store, tokens from the store's access_tokens.
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include "armtrack/app/clinic_wiring.hpp"
#include "armtrack/app/command.hpp"
#include "armtrack/app/server_options.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/live/live_session.hpp"
#include "armtrack/live/security.hpp"
#include "armtrack/live/server.hpp"
#include "armtrack/sync/clinic_api.hpp"

namespace armtrack::app {
namespace {

struct ClinicOptions {
  std::string db;
  std::string listen = "127.0.0.1";
  int port = 8443;
  std::string tls_cert, tls_key;
  std::string data_dir;
  std::string web;
  bool insecure_http = false;
  double seconds = 0;
};

int run_clinic_serve(const ClinicOptions& o) {
  if (o.port < 0 || o.port > 65535) throw UsageError("--port must be 0..65535");
  if (o.data_dir.empty()) throw UsageError("give --data-dir (where the uploaded raw logs go)");
  live::ServerConfig cfg;
  cfg.listen_address = o.listen;
  cfg.port = static_cast<std::uint16_t>(o.port);
  cfg.tls_cert = o.tls_cert;
  cfg.tls_key = o.tls_key;
  check_listen_tls(cfg, o.insecure_http);
  set_web_files(cfg, o.web, "dashboard.html");
  // The stored raw-log paths must not depend on the folder the server was started from (replay
  // and `session export` open them later).
  const std::filesystem::path data_dir = std::filesystem::absolute(o.data_dir).lexically_normal();
  const std::string db_url = db_location(o.db);
  store::SessionStore db(db_url);
  auto log = [](const std::string& line) { std::cerr << "armtrack clinic: " << line << "\n"; };
  auto clinic = std::make_shared<sync::ClinicSync>(sync::ClinicSyncConfig{&db, data_dir, log});
  // No session token: every request carries a token of the store's access_tokens (a home
  // system's patient token, a therapist's). This one is never shown and belongs to no patient
  // (the sync API and the replay answer it 403, the dashboard too).
  cfg.token = live::random_token(32);
  cfg.token_principal = {live::Role::patient, "none", ""};
  live::ClinicApi dashboard;
  dashboard.no_live_session = "no live session on the clinic server";
  std::vector<live::ApiRoute> routes;
  const TherapistSide side = mount_therapist_side(cfg, routes, db_url, std::move(dashboard));
  cfg.api_bodies = sync::ClinicSync::body_rules();
  cfg.api = [clinic, routes](const live::ApiRequest& r) -> live::ApiResponse {
    if (auto a = (*clinic)(r)) return *a;
    for (const auto& route : routes)
      if (auto a = route(r)) return *a;
    return {404, "{\"error\": \"no API at this path\"}\n"};
  };
  cfg.log = log;
  live::Server server(cfg);
  const std::string base = std::string(server.tls() ? "https" : "http") + "://" +
                           live::url_host(o.listen) + ":" + std::to_string(server.port());
  std::printf("clinic: %s/ (sync API under /api/sync/), store %s, data %s\n", base.c_str(),
              store::redact_url(db_url).c_str(), data_dir.string().c_str());
  std::printf("dashboard: %s/dashboard.html?token=THERAPIST_TOKEN\n", base.c_str());
  std::fflush(stdout);
  if (!server.tls())
    std::fprintf(stderr, "armtrack clinic: NO TLS: %s\n",
                 live::is_loopback_address(o.listen)
                     ? "for a TLS proxy on this host only (home systems sync over HTTPS)"
                     : "--insecure-http, a closed lab network only");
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
          "serve", "Serve the sync API (docs/clinic.md: resumable, idempotent uploads of "
                   "finished sessions and their raw logs into --db and --data-dir) and the "
                   "therapists' dashboard and replay over that store; tokens are --db's "
                   "(`armtrack token add`)");
      add_db_option(*serve, o->db);
      serve->add_option("--listen", o->listen,
                        "Address to bind (0.0.0.0: every interface; anything but loopback needs "
                        "--tls-cert/--tls-key)")
          ->capture_default_str();
      serve->add_option("--port", o->port, "HTTPS port (0 = any free port)")->capture_default_str();
      serve->add_option("--tls-cert", o->tls_cert,
                        "PEM certificate chain of this server: HTTPS only (home systems sync "
                        "over HTTPS only)");
      serve->add_option("--tls-key", o->tls_key, "PEM private key of --tls-cert");
      add_insecure_http_option(*serve, o->insecure_http);
      add_web_option(*serve, o->web);
      serve->add_option("--data-dir", o->data_dir,
                        "Folder of the uploaded raw logs (logs/CODE/SHA256.atlog) and partial "
                        "uploads (incoming/)")
          ->required();
      serve->add_option("--seconds", o->seconds, "Stop after this many seconds (default: Ctrl-C)");
      return [o, serve]() -> int {
        if (serve->parsed()) return run_clinic_serve(*o);
        return 2;
      };
    }};

}  // namespace
}  // namespace armtrack::app
