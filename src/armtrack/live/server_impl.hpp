// Inside live::Server (Boost.Beast): Server::Impl, the message queued to viewers, and the entry
// points of the two kinds of connection. Included only by server.cpp (listening, accepting,
// publishing), server_http_session.cpp and server_stream_session.cpp.
#pragma once

// Beast's string_view is std::string_view here, so the helpers of security.hpp take it directly.
#define BOOST_BEAST_USE_STD_STRING_VIEW

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>.
#include <utility>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <unordered_set>
#include <vector>

#include "armtrack/live/security.hpp"
#include "armtrack/live/server.hpp"
#include "armtrack/live/static_files.hpp"

namespace armtrack::live {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace ssl = boost::asio::ssl;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

/// The two streams a connection runs on: plain TCP, or TLS over TCP.
using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;
template <class Stream>
constexpr bool kIsTls = !std::is_same_v<Stream, PlainStream>;

using HttpRequest = http::request<http::string_body>;

/// One message for the viewers: the JSON text, its frame number (decimation) and the host time
/// its data arrived (latency statistics; default when it has none). An event is neither
/// decimated nor dropped.
struct Message {
  std::shared_ptr<const std::string> text;
  std::uint64_t seq = 0;
  Clock::time_point received{};
  bool event = false;
};

/// Anything the server may have to shut down.
class Session {
 public:
  virtual ~Session() = default;
  virtual void shutdown() = 0;
};

/// A connected WebSocket viewer.
class StreamClient {
 public:
  virtual ~StreamClient() = default;
  virtual void deliver(const Message& message) = 0;
};

struct Server::Impl {
  static constexpr std::size_t kLatencyRing = 200000;

  ServerConfig cfg;
  StaticFiles files;
  // Declared before the io_context: handlers the io_context destroys on shutdown touch these.
  std::unordered_set<Session*> sessions;    // I/O thread only
  std::vector<StreamClient*> clients;       // I/O thread only
  std::map<std::string, Message> retained;  // I/O thread only: sent to new clients after hello
  std::atomic<std::size_t> client_count{0};
  std::atomic<std::uint64_t> sent{0}, dropped{0}, refused{0}, conn_refused{0}, evicted{0};
  // Connections that have not shown the token yet (I/O thread only): by accept order, and
  // how many per client address.
  struct Pending {
    Session* session;
    std::string address;
  };
  std::map<std::uint64_t, Pending> pending;
  std::map<std::string, std::size_t> pending_by_address;
  std::uint64_t next_pending_id = 1;
  std::size_t stream_sessions = 0;  // I/O thread only: viewers, handshake included
  std::vector<std::string> origins;  // allowed Origin values (fixed after construction)
  std::unique_ptr<RateLimitedLog> logger;
  mutable std::mutex mutex;  // guards hello, latencies
  std::string hello;
  std::vector<float> latencies;
  std::size_t latency_next = 0;
  bool latency_wrapped = false;
  std::atomic<bool> stopping{false};
  std::atomic<long> io_tid{0};

  net::io_context ioc{1};
  std::optional<ssl::context> tls;
  tcp::acceptor acceptor{ioc};
  std::thread thread;

  /// Every line is escaped (security.hpp printable()) and rate-limited.
  void log(const std::string& line) const {
    if (logger) (*logger)(line);
  }
  /// Registers a new connection as not yet authenticated; returns its id.
  std::uint64_t add_pending(Session* session, const std::string& address) {
    const std::uint64_t id = next_pending_id++;
    pending.emplace(id, Pending{session, address});
    ++pending_by_address[address];
    return id;
  }
  /// It showed the token, or it is gone (idempotent).
  void remove_pending(std::uint64_t id) {
    const auto it = pending.find(id);
    if (it == pending.end()) return;
    const auto a = pending_by_address.find(it->second.address);
    if (a != pending_by_address.end() && --a->second == 0) pending_by_address.erase(a);
    pending.erase(it);
  }
  /// Room for one more connection from `address` (false: refuse it); closes the oldest
  /// unauthenticated connection when all addresses together have too many.
  bool admit(const std::string& address);
  void record_latency(Clock::time_point received) {
    if (received.time_since_epoch().count() == 0) return;
    const float us = std::chrono::duration<float, std::micro>(Clock::now() - received).count();
    std::lock_guard lock(mutex);
    if (latencies.size() < kLatencyRing) {
      latencies.push_back(us);
    } else {
      latencies[latency_next] = us;
      latency_wrapped = true;
    }
    latency_next = (latency_next + 1) % kLatencyRing;
  }
  std::string hello_message() const {
    std::lock_guard lock(mutex);
    return hello;
  }
  void do_accept();
};

/// Serves HTTP requests on a new connection (TLS handshake first) until it closes or becomes a
/// stream (server_http_session.cpp). Instantiated for PlainStream and TlsStream.
template <class Stream>
void start_http_session(Server::Impl& impl, Stream stream, std::string peer, std::string address);

/// Completes the WebSocket handshake of `req` and streams to the viewer, every `decimate`-th
/// frame (server_stream_session.cpp). Instantiated for PlainStream and TlsStream.
template <class Stream>
void start_stream_session(Server::Impl& impl, Stream stream, std::string peer, unsigned decimate,
                          HttpRequest req);

}  // namespace armtrack::live
