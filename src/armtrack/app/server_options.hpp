// What every armtrack server shares (`serve`, `demo`, `clinic serve`): the web files it serves
// (--web, the vendor folder) and the rule that what leaves the machine is encrypted
// (docs/access.md, "TLS"): a non-loopback --listen needs --tls-cert/--tls-key, a remote MQTT
// broker --mqtt-ca, unless --insecure-http says the network is a closed lab's.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

#include "armtrack/core/error.hpp"
#include "armtrack/live/security.hpp"
#include "armtrack/live/server.hpp"
#include "armtrack/live/web_paths.hpp"

namespace armtrack::app {

inline void add_web_option(CLI::App& sub, std::string& web) {
  sub.add_option("--web", web,
                 "Folder of the web pages (default: the installed share/armtrack/web; for a "
                 "build-tree binary the source tree's web/)");
}

inline void add_insecure_http_option(CLI::App& sub, bool& insecure) {
  sub.add_flag("--insecure-http", insecure,
               "Closed lab network only: allow plain HTTP on a non-loopback --listen (and plain "
               "MQTT to a broker on another host); the token and the patient's data then cross "
               "the network unencrypted (docs/access.md, \"TLS\")");
}

/// Sets the web root and node_modules of `server` from --web (empty: the default); throws
/// InputError when `page` or three.js is missing there.
inline void set_web_files(live::ServerConfig& server, const std::string& web,
                          const std::string& page = "index.html") {
  server.web_root = web.empty() ? live::default_web_root() : std::filesystem::path(web);
  server.node_modules = live::default_node_modules();
  if (!web.empty() && !std::filesystem::exists(server.node_modules)) {
    server.node_modules = std::filesystem::path(web) / ".." / "node_modules";
  }
  if (!std::filesystem::exists(server.web_root / page)) {
    throw InputError(server.web_root.string() + ": no " + page + "; use --web DIR");
  }
  if (!std::filesystem::exists(server.node_modules / "three")) {
    throw InputError(server.node_modules.string() +
                     ": three.js missing (run scripts/setup, which runs npm)");
  }
}

/// Refuses (UsageError, one line) a server reachable from the network without TLS, unless
/// `insecure_http` (a certificate without its key is the Server's own error).
inline void check_listen_tls(const live::ServerConfig& server, bool insecure_http) {
  if (live::is_loopback_address(server.listen_address) ||
      !(server.tls_cert.empty() && server.tls_key.empty()) ||
      insecure_http)
    return;
  throw UsageError("--listen " + server.listen_address +
                   " is reachable from the network: give --tls-cert and --tls-key (or "
                   "--insecure-http on a closed lab network)");
}

}  // namespace armtrack::app
