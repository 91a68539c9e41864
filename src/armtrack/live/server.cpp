// The HTTP + WebSocket server on Boost.Beast: one I/O thread, sessions templated on the stream
// (plain TCP or TLS). The only translation unit of the project's library that includes Beast.
#include "armtrack/live/server.hpp"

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
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <deque>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>
#include <unordered_set>

#include <sys/syscall.h>
#include <unistd.h>

#include "armtrack/core/error.hpp"
#include "armtrack/live/security.hpp"

namespace armtrack::live {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
namespace ssl = boost::asio::ssl;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kTokenCookie = "armtrack_token";
constexpr std::size_t kLatencyRing = 200000;

struct Message {
  std::shared_ptr<const std::string> text;
  std::uint64_t seq = 0;
  Clock::time_point received{};
};

template <class Stream>
constexpr bool kIsTls = !std::is_same_v<Stream, beast::tcp_stream>;

std::string_view mime_type(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".map") return "application/json";
  return "application/octet-stream";
}

/// Is `child` (canonical) inside `root` (canonical)?
bool inside(const std::filesystem::path& root, const std::filesystem::path& child) {
  auto r = root.begin();
  auto c = child.begin();
  for (; r != root.end(); ++r, ++c) {
    if (c == child.end() || *r != *c) return false;
  }
  return true;
}

std::filesystem::path canonical_or_empty(const std::filesystem::path& p) {
  std::error_code ec;
  auto c = std::filesystem::canonical(p, ec);
  return ec ? std::filesystem::path() : c;
}

}  // namespace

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
  ServerConfig cfg;
  std::filesystem::path web_root, three_root, uplot_root;  // canonical
  // Declared before the io_context: handlers the io_context destroys on shutdown touch these.
  std::unordered_set<Session*> sessions;  // I/O thread only
  std::vector<StreamClient*> clients;     // I/O thread only
  std::atomic<std::size_t> client_count{0};
  std::atomic<std::uint64_t> sent{0}, dropped{0}, refused{0};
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

  void log(const std::string& line) const {
    if (cfg.log) cfg.log(line);
  }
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
  template <class Stream>
  void on_stream(Stream stream, std::string peer);
};

namespace {

template <class Stream>
class WsSession final : public Session,
                        public StreamClient,
                        public std::enable_shared_from_this<WsSession<Stream>> {
 public:
  WsSession(Server::Impl& impl, Stream&& stream, std::string peer, unsigned decimate)
      : impl_(impl), ws_(std::move(stream)), peer_(std::move(peer)), decimate_(decimate) {
    impl_.sessions.insert(this);
  }
  ~WsSession() override {
    impl_.sessions.erase(this);
    std::erase(impl_.clients, static_cast<StreamClient*>(this));
    if (registered_) impl_.client_count.fetch_sub(1);
  }

  void run(http::request<http::string_body> req) {
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t{};
    t.handshake_timeout = std::chrono::seconds(10);
    t.idle_timeout = std::chrono::seconds(30);
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "armtrack"); }));
    ws_.read_message_max(4096);
    ws_.async_accept(
        req, [self = this->shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  void deliver(const Message& m) override {
    if (closing_ || m.seq % decimate_ != 0) return;
    if (outbox_.size() >= impl_.cfg.client_queue_frames) {
      // The front may be on the wire; drop the oldest one that is not.
      const auto victim = writing_ ? outbox_.begin() + 1 : outbox_.begin();
      if (victim != outbox_.end()) {
        outbox_.erase(victim);
        impl_.dropped.fetch_add(1);
      }
    }
    outbox_.push_back(m);
    if (!writing_) write_next();
  }

  void shutdown() override {
    if (closing_) return;
    closing_ = true;
    auto self = this->shared_from_this();
    ws_.async_close(websocket::close_code::going_away, [self](beast::error_code) {
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().close(ignored);
    });
    // A client that stopped reading never acknowledges the close: cut it after a second.
    auto timer = std::make_shared<net::steady_timer>(impl_.ioc, std::chrono::seconds(1));
    timer->async_wait([self, timer](beast::error_code) {
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().close(ignored);
    });
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) {
      impl_.log("WebSocket handshake with " + peer_ + " failed: " + ec.message());
      return;
    }
    registered_ = true;
    impl_.client_count.fetch_add(1);
    impl_.clients.push_back(this);
    impl_.log("viewer connected from " + peer_ +
              (decimate_ > 1 ? " (every " + std::to_string(decimate_) + ". frame)" : ""));
    const std::string hello = impl_.hello_message();
    if (!hello.empty()) deliver({std::make_shared<const std::string>(hello), 0, {}});
    do_read();
  }

  void do_read() {
    ws_.async_read(in_, [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      if (!closing_) {
        const bool normal = ec == websocket::error::closed || ec == net::error::eof;
        impl_.log("viewer " + peer_ + " disconnected" + (normal ? "" : ": " + ec.message()));
      }
      closing_ = true;
      return;
    }
    const std::string text = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    handle_client_message(text);
    do_read();
  }

  // The stream is read-only: a client may only choose its decimation.
  void handle_client_message(const std::string& text) {
    const auto msg = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    std::string error;
    if (msg.is_discarded() || !msg.is_object()) {
      error = "not a JSON object";
    } else if (msg.value("type", "") != "subscribe") {
      error = "read-only stream: only {\"type\":\"subscribe\",\"decimate\":N} is accepted";
    } else {
      const auto d = msg.find("decimate");
      if (d == msg.end() || !d->is_number_integer() || d->get<long long>() < 1 ||
          d->get<long long>() > 1000) {
        error = "decimate must be an integer 1..1000";
      } else {
        decimate_ = static_cast<unsigned>(d->get<long long>());
        impl_.log("viewer " + peer_ + " now receives every " + std::to_string(decimate_) +
                  ". frame");
      }
    }
    if (!error.empty()) {
      impl_.log("viewer " + peer_ + " sent an invalid message: " + error);
      const nlohmann::json reply = {{"type", "error"}, {"message", error}};
      deliver({std::make_shared<const std::string>(reply.dump()), 0, {}});
    }
  }

  void write_next() {
    writing_ = true;
    ws_.text(true);
    ws_.async_write(net::buffer(*outbox_.front().text),
                    [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                      self->on_write(ec);
                    });
  }

  void on_write(beast::error_code ec) {
    writing_ = false;
    if (ec) {
      outbox_.clear();
      return;
    }
    impl_.record_latency(outbox_.front().received);
    impl_.sent.fetch_add(1);
    outbox_.pop_front();
    if (!outbox_.empty() && !closing_) write_next();
  }

  Server::Impl& impl_;
  websocket::stream<Stream> ws_;
  std::string peer_;
  unsigned decimate_ = 1;
  beast::flat_buffer in_;
  std::deque<Message> outbox_;
  bool writing_ = false;
  bool closing_ = false;
  bool registered_ = false;
};

template <class Stream>
class HttpSession final : public Session, public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  HttpSession(Server::Impl& impl, Stream&& stream, std::string peer)
      : impl_(impl), stream_(std::move(stream)), peer_(std::move(peer)) {
    impl_.sessions.insert(this);
  }
  ~HttpSession() override { impl_.sessions.erase(this); }

  void run() {
    if constexpr (kIsTls<Stream>) {
      beast::get_lowest_layer(stream_).expires_after(impl_.cfg.request_timeout);
      stream_.async_handshake(
          ssl::stream_base::server, [self = this->shared_from_this()](beast::error_code ec) {
            if (ec) {
              self->impl_.log("TLS handshake with " + self->peer_ + " failed: " + ec.message());
              return;
            }
            self->do_read();
          });
    } else {
      do_read();
    }
  }

  void shutdown() override {
    beast::error_code ignored;
    beast::get_lowest_layer(stream_).socket().close(ignored);
  }

 private:
  using Request = http::request<http::string_body>;
  using Response = http::response<http::string_body>;

  void do_read() {
    parser_.emplace();
    parser_->header_limit(impl_.cfg.max_header_bytes);
    parser_->body_limit(16 * 1024);
    beast::get_lowest_layer(stream_).expires_after(impl_.cfg.request_timeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_read(ec);
                     });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == net::error::connection_reset ||
        ec == net::error::operation_aborted) {
      return close();
    }
    if (ec == beast::error::timeout) {
      impl_.log("closed connection from " + peer_ + ": no complete request within " +
                std::to_string(impl_.cfg.request_timeout.count()) + " ms");
      return close();
    }
    if (ec == ssl::error::stream_truncated) return close();
    if (ec) {
      ++impl_.refused;
      const bool too_big = ec == http::error::header_limit || ec == http::error::body_limit ||
                           ec == http::error::buffer_overflow;
      impl_.log("bad request from " + peer_ + ": " + ec.message());
      Request dummy;
      dummy.version(11);
      return send(error_response(dummy,
                                 too_big ? http::status::request_header_fields_too_large
                                         : http::status::bad_request,
                                 too_big ? "request too large" : "malformed request"),
                  /*close_after=*/true);
    }
    handle(parser_->release());
  }

  Response error_response(const Request& req, http::status status, std::string text) {
    Response res{status, req.version()};
    res.set(http::field::server, "armtrack");
    res.set(http::field::content_type, "text/plain; charset=utf-8");
    res.set(http::field::cache_control, "no-store");
    res.body() = std::move(text) + "\n";
    res.prepare_payload();
    return res;
  }

  void refuse(const Request& req, http::status status, const std::string& why,
              const std::string& text) {
    ++impl_.refused;
    impl_.log("refused " + std::string(req.method_string()) + " from " + peer_ + ": " + why);
    send(error_response(req, status, text), /*close_after=*/true);
  }

  /// The token of the request, from the query, an Authorization header or the cookie.
  std::optional<std::string> request_token(const Request& req, bool& from_query) const {
    from_query = false;
    if (auto q = query_parameter(req.target(), "token")) {
      from_query = true;
      return q;
    }
    const auto auth = req[http::field::authorization];
    if (auth.starts_with("Bearer ")) return std::string(auth.substr(7));
    if (auto c = cookie_value(req[http::field::cookie], kTokenCookie)) return c;
    return std::nullopt;
  }

  bool origin_allowed(const Request& req) const {
    const auto origin = req[http::field::origin];
    if (origin.empty()) return true;  // not a browser; the token is the check
    const std::string own =
        std::string(kIsTls<Stream> ? "https://" : "http://") + std::string(req[http::field::host]);
    if (origin == own) return true;
    for (const auto& allowed : impl_.cfg.allowed_origins) {
      if (origin == allowed) return true;
    }
    return false;
  }

  void handle(Request req) {
    const auto path = safe_request_path(req.target());
    if (!path) return refuse(req, http::status::bad_request, "unsafe path", "bad path");
    bool from_query = false;
    const auto token = request_token(req, from_query);
    if (!impl_.cfg.token.empty() && (!token || !secrets_equal(*token, impl_.cfg.token))) {
      return refuse(req, http::status::unauthorized,
                    std::string(token ? "wrong" : "no") + " access token for " + *path,
                    "access token required (open the URL armtrack printed at start)");
    }
    if (websocket::is_upgrade(req)) {
      if (*path != "/stream")
        return refuse(req, http::status::not_found, "no stream at " + *path, "not found");
      if (!origin_allowed(req)) {
        return refuse(req, http::status::forbidden,
                      "WebSocket from foreign origin " + std::string(req[http::field::origin]),
                      "origin not allowed");
      }
      unsigned decimate = 1;
      if (auto d = query_parameter(req.target(), "decimate")) {
        try {
          decimate = static_cast<unsigned>(std::clamp(std::stoi(*d), 1, 1000));
        } catch (const std::exception&) {
          return refuse(req, http::status::bad_request, "bad decimate",
                        "decimate: integer 1..1000");
        }
      }
      beast::get_lowest_layer(stream_).expires_never();
      std::make_shared<WsSession<Stream>>(impl_, std::move(stream_), peer_, decimate)
          ->run(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      return refuse(req, http::status::method_not_allowed, "method not allowed",
                    "only GET and HEAD");
    }
    const auto file = resolve(*path);
    if (file.empty()) {
      ++impl_.refused;
      impl_.log("not found: " + *path + " (from " + peer_ + ")");
      return send(error_response(req, http::status::not_found, "not found"), false);
    }
    std::ifstream in(file, std::ios::binary);
    std::ostringstream body;
    body << in.rdbuf();
    Response res{http::status::ok, req.version()};
    res.set(http::field::server, "armtrack");
    res.set(http::field::content_type, mime_type(file));
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("Referrer-Policy", "no-referrer");
    res.set("Content-Security-Policy",
            "default-src 'self'; connect-src 'self' ws: wss:; img-src 'self' data:; "
            "style-src 'self' 'unsafe-inline'; frame-ancestors 'none'");
    if (from_query && !impl_.cfg.token.empty()) {
      res.set(http::field::set_cookie, std::string(kTokenCookie) + "=" + impl_.cfg.token +
                                           "; Path=/; HttpOnly; SameSite=Strict" +
                                           (kIsTls<Stream> ? "; Secure" : ""));
    }
    res.keep_alive(req.keep_alive());
    if (req.method() == http::verb::head) {
      res.content_length(body.str().size());
    } else {
      res.body() = body.str();
      res.prepare_payload();
    }
    send(std::move(res), !req.keep_alive());
  }

  /// Maps a checked URL path to a file inside the web root or the two vendor folders.
  std::filesystem::path resolve(const std::string& path) const {
    std::filesystem::path root = impl_.web_root;
    std::string rel = path.substr(1);
    if (rel.empty()) rel = "index.html";
    if (rel.starts_with("vendor/three/")) {
      root = impl_.three_root;
      rel = rel.substr(13);
    } else if (rel.starts_with("vendor/uplot/")) {
      root = impl_.uplot_root;
      rel = rel.substr(13);
    }
    if (root.empty()) return {};
    auto file = canonical_or_empty(root / rel);
    if (file.empty() || !inside(root, file) || !std::filesystem::is_regular_file(file)) return {};
    return file;
  }

  void send(Response res, bool close_after) {
    auto shared = std::make_shared<Response>(std::move(res));
    http::async_write(
        stream_, *shared,
        [self = this->shared_from_this(), shared, close_after](beast::error_code ec, std::size_t) {
          if (ec || close_after) return self->close();
          self->do_read();
        });
  }

  void close() {
    beast::error_code ignored;
    if constexpr (kIsTls<Stream>) {
      beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(1));
      stream_.async_shutdown([self = this->shared_from_this()](beast::error_code) {});
    } else {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    }
  }

  Server::Impl& impl_;
  Stream stream_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace

template <class Stream>
void Server::Impl::on_stream(Stream stream, std::string peer) {
  std::make_shared<HttpSession<Stream>>(*this, std::move(stream), std::move(peer))->run();
}

void Server::Impl::do_accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (ec) {
      log("accept failed: " + ec.message());
    } else {
      beast::error_code pe;
      const auto ep = socket.remote_endpoint(pe);
      std::string peer = pe ? "?" : ep.address().to_string() + ":" + std::to_string(ep.port());
      if (sessions.size() >= cfg.max_connections) {
        log("refused connection from " + peer + ": " + std::to_string(cfg.max_connections) +
            " connections open");
        ++refused;
        socket.close(pe);
      } else if (tls) {
        on_stream(beast::ssl_stream<beast::tcp_stream>(beast::tcp_stream(std::move(socket)), *tls),
                  std::move(peer));
      } else {
        on_stream(beast::tcp_stream(std::move(socket)), std::move(peer));
      }
    }
    do_accept();
  });
}

Server::Server(ServerConfig config) : impl_(std::make_shared<Impl>()) {
  Impl& s = *impl_;
  s.cfg = std::move(config);
  s.web_root = canonical_or_empty(s.cfg.web_root);
  s.three_root = canonical_or_empty(s.cfg.node_modules / "three");
  s.uplot_root = canonical_or_empty(s.cfg.node_modules / "uplot" / "dist");
  if (!s.cfg.tls_cert.empty() || !s.cfg.tls_key.empty()) {
    if (s.cfg.tls_cert.empty() || s.cfg.tls_key.empty()) {
      throw UsageError("TLS needs both a certificate and a key");
    }
    s.tls.emplace(ssl::context::tls_server);
    s.tls->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                       ssl::context::no_sslv3 | ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1);
    try {
      s.tls->use_certificate_chain_file(s.cfg.tls_cert.string());
    } catch (const std::exception& e) {
      throw InputError(s.cfg.tls_cert.string() + ": cannot use as TLS certificate: " + e.what());
    }
    try {
      s.tls->use_private_key_file(s.cfg.tls_key.string(), ssl::context::pem);
    } catch (const std::exception& e) {
      throw InputError(s.cfg.tls_key.string() + ": cannot use as TLS private key: " + e.what());
    }
  }
  const std::string host = s.cfg.listen_address == "localhost" ? "127.0.0.1" : s.cfg.listen_address;
  beast::error_code ec;
  const auto address = net::ip::make_address(host, ec);
  if (ec) throw UsageError("listen address '" + s.cfg.listen_address + "' is not an IP address");
  const tcp::endpoint endpoint(address, s.cfg.port);
  const std::string where = s.cfg.listen_address + ":" + std::to_string(s.cfg.port);
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw ListenError("cannot listen on " + where + ": " + ec.message());
  s.do_accept();
  s.thread = std::thread([&s] {
    s.io_tid = static_cast<long>(::syscall(SYS_gettid));
    s.ioc.run();
  });
}

Server::~Server() {
  stop();
}

std::uint16_t Server::port() const {
  return impl_->acceptor.local_endpoint().port();
}
bool Server::tls() const {
  return impl_->tls.has_value();
}

void Server::set_hello(std::string message) {
  std::lock_guard lock(impl_->mutex);
  impl_->hello = std::move(message);
}

void Server::publish(std::shared_ptr<const std::string> message, std::uint64_t seq,
                     Clock::time_point received) {
  Impl* s = impl_.get();
  if (s->stopping) return;
  net::post(s->ioc, [s, m = Message{std::move(message), seq, received}] {
    for (StreamClient* c : s->clients) c->deliver(m);
  });
}

ServerStats Server::stats(bool clear_latencies) const {
  ServerStats st;
  st.clients = impl_->client_count.load();
  st.messages_sent = impl_->sent.load();
  st.messages_dropped = impl_->dropped.load();
  st.requests_refused = impl_->refused.load();
  st.io_tid = impl_->io_tid.load();
  std::lock_guard lock(impl_->mutex);
  auto& l = impl_->latencies;
  if (impl_->latency_wrapped) {
    st.write_latency_us.assign(l.begin() + static_cast<long>(impl_->latency_next), l.end());
    st.write_latency_us.insert(st.write_latency_us.end(), l.begin(),
                               l.begin() + static_cast<long>(impl_->latency_next));
  } else {
    st.write_latency_us = l;
  }
  if (clear_latencies) {
    l.clear();
    impl_->latency_next = 0;
    impl_->latency_wrapped = false;
  }
  return st;
}

void Server::stop() {
  Impl& s = *impl_;
  if (s.stopping.exchange(true)) return;
  net::post(s.ioc, [&s] {
    beast::error_code ignored;
    s.acceptor.close(ignored);
    const std::vector<Session*> open(s.sessions.begin(), s.sessions.end());
    for (Session* session : open) session->shutdown();
  });
  // Every session finishes within a second or two of shutdown(); then run() returns.
  const auto deadline = Clock::now() + std::chrono::seconds(3);
  while (!s.ioc.stopped() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  s.ioc.stop();
  if (s.thread.joinable()) s.thread.join();
}

}  // namespace armtrack::live
