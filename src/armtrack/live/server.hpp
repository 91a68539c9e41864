// The HTTP + WebSocket sink: serves the viewer and streams JSON to every client; Beast stays in
// server*.cpp. See docs/streaming.md, 'Security model' and 'The stream'.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/core/error.hpp"
#include "armtrack/live/principal.hpp"

namespace armtrack::live {

/// The server cannot bind or listen on its address and port (in use, not permitted, …).
class ListenError : public InputError {
 public:
  using InputError::InputError;
};

/// A request under /api/ as the server hands it to ServerConfig::api (token, method, Origin and
/// Content-Type already checked; body at most 16 KiB of JSON unless an ApiBodyRule allows more).
struct ApiRequest {
  std::string method;  ///< GET, HEAD, PUT or POST
  std::string path;    ///< percent-decoded, e.g. "/api/trials"
  std::string body;
  Principal principal;  ///< who sent it (the token's role)
  std::string target;   ///< the raw request target, query included (for query_parameter)
};

/// The answer: an HTTP status and a JSON body (one line for errors: {"error": "..."}).
struct ApiResponse {
  int status = 200;
  std::string body;
};

/// One part of the /api/ tree (e.g. /api/clinic/, /api/replay/): its answer, or empty when the
/// path is not its own (the next route is asked).
using ApiRoute = std::function<std::optional<ApiResponse>(const ApiRequest&)>;

/// Paths that need more than the patient role: every request whose path starts with `prefix`
/// (e.g. "/dashboard" for /dashboard.html, .js, .css) needs at least `role`.
struct PathRole {
  std::string prefix;
  Role role = Role::therapist;
};

/// Largest body of a PUT/POST under /api/ that no ApiBodyRule matches, bytes.
inline constexpr std::size_t kDefaultApiBodyBytes = 16 * 1024;

/// A part of the /api/ tree whose PUT or POST bodies are not small JSON (e.g. the clinic's raw
/// log upload, docs/clinic.md): there, the body must have this Content-Type (only this one) and
/// may have up to `max_body_bytes` — granted only to a request whose header already carries a
/// recognised token, so an unauthenticated client never gets past the default 16 KiB.
struct ApiBodyRule {
  std::string method;        ///< "PUT" or "POST"
  std::string path_prefix;   ///< e.g. "/api/sync/patients/" (percent-decoded path)
  std::string content_type;  ///< e.g. "application/octet-stream" (compared case-insensitively)
  std::size_t max_body_bytes = kDefaultApiBodyBytes;
};

/// Default cap on simultaneous viewers (ServerConfig::max_viewers), from the measurement in
/// bench/README.md, 'Live server under load'.
inline constexpr std::size_t kDefaultMaxViewers = 256;

struct ServerConfig {
  /// Address to bind. Anything but a loopback address exposes the server to the network.
  std::string listen_address = "127.0.0.1";
  /// TCP port; 0 picks a free one (see Server::port()).
  std::uint16_t port = 8080;
  /// The viewer's files (index.html …).
  std::filesystem::path web_root;
  /// node_modules with three/ and uplot/, served under /vendor/three/ and /vendor/uplot/.
  std::filesystem::path node_modules;
  /// Access token every request must carry; empty disables the check (loopback only). It is
  /// the token of the session's own patient: it authenticates as `token_principal`.
  std::string token;
  Principal token_principal{Role::patient, "session", ""};
  /// Other tokens (e.g. the store's access tokens, docs/streaming.md 'Security model'): the
  /// principal a token belongs to, or empty when it is unknown or revoked. Called on the I/O
  /// thread for a request whose token is not `token`; must be quick and thread-safe.
  std::function<std::optional<Principal>(std::string_view token)> authenticate;
  /// Role-gated paths (files and /api/ alike): a request with a valid token of a lesser role
  /// gets 403 (an HTML page for a page, JSON under /api/, text otherwise); without a token 401.
  std::vector<PathRole> path_roles;
  /// Origins (scheme://host[:port]) allowed to open the stream and to PUT/POST, besides
  /// default_allowed_origins() of the listen address and port (security.hpp: loopback names,
  /// the listen address, for a wildcard address the interfaces and the host name). The Host
  /// header of a request never counts. docs/streaming.md, 'Security model'.
  std::vector<std::string> allowed_origins;
  /// PEM certificate chain and private key; both set → HTTPS/WSS only.
  std::filesystem::path tls_cert;
  std::filesystem::path tls_key;
  /// Frames a client may have queued before the oldest is dropped (per client): 0.3 s at
  /// 100 Hz rides out a busy browser, a client that stopped reading loses frames after that.
  std::size_t client_queue_frames = 32;
  /// Longest time a client that has shown the token may take to send a complete HTTP request.
  std::chrono::milliseconds request_timeout{10000};
  /// Longest time a new connection may take (TLS handshake included) to send its first
  /// complete request, which must carry the token (pre-auth slowloris guard).
  std::chrono::milliseconds auth_timeout{5000};
  /// Largest accepted HTTP request header, bytes.
  std::uint32_t max_header_bytes = 8192;
  /// Connections from one client address that have not shown the token yet; more from that
  /// address are refused at once.
  std::size_t max_pending_per_address = 8;
  /// Connections from all addresses that have not shown the token yet; past it the oldest of
  /// them is closed, so a flood from many addresses cannot lock legitimate viewers out.
  std::size_t max_pending = 128;
  /// Most simultaneous WebSocket viewers; more get 503. Set from the measurement in
  /// bench/README.md, 'Live server under load'.
  std::size_t max_viewers = kDefaultMaxViewers;
  /// Most simultaneous connections of every kind; more are refused.
  std::size_t max_connections = 1024;
  /// Log lines a second (average; bursts of 50): more are counted and reported as one line.
  double log_lines_per_second = 20;
  /// Answers requests under /api/ (called on the I/O thread; must return quickly); unset → 404.
  /// PUT and POST from a browser must come from the server's own origin (or an allowed one) and
  /// carry Content-Type application/json (or the type of the ApiBodyRule their path matches).
  std::function<ApiResponse(const ApiRequest&)> api;
  /// Parts of /api/ with other bodies (first match wins); none by default.
  std::vector<ApiBodyRule> api_bodies;
  /// One line a call: refused requests, client errors, connects and disconnects.
  std::function<void(const std::string&)> log;
};

/// Counters and the recent per-write latencies, for the status line and the benchmark.
struct ServerStats {
  std::size_t clients = 0;
  std::uint64_t messages_sent = 0;
  std::uint64_t messages_dropped = 0;  ///< dropped for clients that did not keep up
  std::uint64_t requests_refused = 0;  ///< 401/403/4xx answers
  std::uint64_t connections_refused = 0;  ///< closed at accept (per-address or total limit)
  std::uint64_t pending_evicted = 0;      ///< pre-auth connections closed for newer ones
  std::uint64_t log_lines_suppressed = 0;
  /// Time from `received` (publish argument) to completion of the WebSocket write, µs, for the
  /// most recent writes (ring buffer, newest last); only writes of messages with a `received`.
  std::vector<float> write_latency_us;
  /// Kernel thread id of the I/O thread (CPU accounting in bench/bench_live.cpp).
  long io_tid = 0;
};

class Server {
 public:
  /// Binds and starts serving on its own I/O thread; throws ListenError when the address and
  /// port cannot be bound, InputError when the certificate cannot be read, etc.
  explicit Server(ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;
  bool tls() const;

  /// Message sent to each client right after its handshake (e.g. the session description).
  void set_hello(std::string message);
  /// Queues `message` to every client (never blocks on a client). `seq` drives per-client
  /// decimation; `received` (host time the data arrived) feeds the latency statistics.
  void publish(std::shared_ptr<const std::string> message, std::uint64_t seq,
               std::chrono::steady_clock::time_point received = {});

  /// Queues an event message (e.g. a training event) to every client: sent whatever its
  /// decimation and never dropped for a lagging client (its oldest pose messages go instead).
  /// With a `retain_key`, the latest message of that key is also sent to each new client right
  /// after the hello.
  void publish_event(std::shared_ptr<const std::string> message, std::string retain_key = {});

  /// Snapshot of the counters; `clear_latencies` empties the latency ring afterwards.
  ServerStats stats(bool clear_latencies = false) const;

  /// Closes every connection (WebSocket close frame "going away") and stops the I/O thread.
  void stop();

  struct Impl;  ///< implementation (server_impl.hpp); public only so its sessions can name it

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace armtrack::live
