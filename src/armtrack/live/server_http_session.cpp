// One HTTP connection of the live server: reads requests (size and time limits), checks the
// access token and, for a WebSocket upgrade, the Origin; answers with the viewer's static files
// or hands the connection to a stream session. Every refusal costs a log line, never the process.
#include "armtrack/live/server_impl.hpp"  // first: it configures Beast

#include <algorithm>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <nlohmann/json.hpp>

#include "armtrack/live/security.hpp"

namespace armtrack::live {

namespace websocket = beast::websocket;

namespace {

constexpr const char* kTokenCookie = "armtrack_token";

template <class Stream>
class HttpSession final : public Session, public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  HttpSession(Server::Impl& impl, Stream&& stream, std::string peer, const std::string& address)
      : impl_(impl),
        stream_(std::move(stream)),
        peer_(std::move(peer)),
        pending_id_(impl_.add_pending(this, address)),
        auth_deadline_(Clock::now() + impl_.cfg.auth_timeout) {
    impl_.sessions.insert(this);
  }
  ~HttpSession() override {
    impl_.remove_pending(pending_id_);
    impl_.sessions.erase(this);
  }

  void run() {
    if constexpr (kIsTls<Stream>) {
      beast::get_lowest_layer(stream_).expires_at(auth_deadline_);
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
  using Request = HttpRequest;
  using Response = http::response<http::string_body>;

  void do_read() {
    parser_.emplace();
    parser_->header_limit(impl_.cfg.max_header_bytes);
    // Beast checks a Content-Length against the limit while parsing the header: the largest
    // any rule allows here, narrowed in on_header() once the request is known.
    std::size_t widest = kDefaultApiBodyBytes;
    for (const ApiBodyRule& rule : impl_.cfg.api_bodies) widest = std::max(widest, rule.max_body_bytes);
    parser_->body_limit(widest);
    // Until it has shown the token, the connection has auth_timeout from its accept in all.
    if (authenticated_) {
      beast::get_lowest_layer(stream_).expires_after(impl_.cfg.request_timeout);
    } else {
      beast::get_lowest_layer(stream_).expires_at(auth_deadline_);
    }
    // The header first: a body rule (ServerConfig::api_bodies) may allow a larger body.
    http::async_read_header(stream_, buffer_, *parser_,
                            [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                              self->on_header(ec);
                            });
  }

  void on_header(beast::error_code ec) {
    if (ec) return on_read(ec);
    std::size_t limit = kDefaultApiBodyBytes;
    if (const ApiBodyRule* rule = body_rule(parser_->get())) {
      bool from_query = false, matched = false;
      if (principal_of(request_token(parser_->get(), from_query), matched) && matched)
        limit = rule->max_body_bytes;
    }
    parser_->body_limit(limit);  // a chunked body is held to it while it is read
    if (const auto length = parser_->content_length(); length && *length > limit)
      return on_read(http::error::body_limit);
    http::async_read(stream_, buffer_, *parser_,
                     [self = this->shared_from_this()](beast::error_code ec2, std::size_t) {
                       self->on_read(ec2);
                     });
  }

  /// The ApiBodyRule of a request's method and path, or nullptr.
  const ApiBodyRule* body_rule(const Request& req) const {
    const auto method = req.method_string();
    std::optional<std::string> path;
    for (const ApiBodyRule& rule : impl_.cfg.api_bodies) {
      if (method != rule.method) continue;
      if (!path) path = safe_request_path(req.target());
      if (path && path->starts_with(rule.path_prefix)) return &rule;
    }
    return nullptr;
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == net::error::connection_reset ||
        ec == net::error::operation_aborted) {
      return close();
    }
    if (ec == beast::error::timeout) {
      const auto limit = authenticated_ ? impl_.cfg.request_timeout : impl_.cfg.auth_timeout;
      impl_.log("closed connection from " + peer_ + ": no complete request within " +
                std::to_string(limit.count()) + " ms");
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

  /// The principal a request's token authenticates as: the session's own token first, then
  /// ServerConfig::authenticate; without a session token (loopback only) a request with no
  /// known token is the session's patient.
  /// `matched` tells whether the token itself was recognised (only such a token becomes a cookie).
  std::optional<Principal> principal_of(const std::optional<std::string>& token,
                                        bool& matched) const {
    const auto& cfg = impl_.cfg;
    matched = true;
    if (token && !cfg.token.empty() && secrets_equal(*token, cfg.token)) return cfg.token_principal;
    if (token && cfg.authenticate) {
      if (auto who = cfg.authenticate(*token)) return who;
    }
    matched = false;
    if (cfg.token.empty()) return cfg.token_principal;
    return std::nullopt;
  }

  // The allow-list is fixed at start (ServerConfig::allowed_origins and the defaults of the
  // listen address); the request's own Host header is never trusted.
  bool origin_allowed(const Request& req) const {
    const auto origin = req[http::field::origin];
    if (origin.empty()) return true;  // not a browser; the token is the check
    return origin_in(origin, impl_.origins);
  }

  void handle(Request req) {
    const auto path = safe_request_path(req.target());
    if (!path) return refuse(req, http::status::bad_request, "unsafe path", "bad path");
    bool from_query = false;
    const auto token = request_token(req, from_query);
    bool matched = false;
    const auto who = principal_of(token, matched);
    if (!who) {
      return refuse(req, http::status::unauthorized,
                    std::string(token ? "wrong" : "no") + " access token for " + *path,
                    "access token required (open the URL armtrack printed at start)");
    }
    principal_ = *who;
    token_shown_ = matched ? token : std::nullopt;
    if (!authenticated_) {
      authenticated_ = true;
      impl_.remove_pending(pending_id_);
    }
    if (const PathRole* gate = gate_of(*path); gate && !role_at_least(principal_.role, gate->role))
      return refuse_role(req, *path, *gate);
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
        const auto parsed = parse_decimate(*d);
        if (!parsed) {
          return refuse(req, http::status::bad_request, "bad decimate '" + printable(*d, 40) + "'",
                        "decimate must be an integer 1..1000");
        }
        decimate = *parsed;
      }
      if (impl_.stream_sessions >= impl_.cfg.max_viewers) {
        return refuse(req, http::status::service_unavailable,
                      std::to_string(impl_.cfg.max_viewers) + " viewers connected",
                      "too many viewers (" + std::to_string(impl_.cfg.max_viewers) +
                          "); try again later");
      }
      beast::get_lowest_layer(stream_).expires_never();
      start_stream_session(impl_, std::move(stream_), peer_, decimate, std::move(req));
      return;
    }
    if (path->starts_with("/api/")) return handle_api(req, *path);
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      return refuse(req, http::status::method_not_allowed, "method not allowed",
                    "only GET and HEAD");
    }
    auto file = impl_.files.find(*path);
    if (!file) {
      ++impl_.refused;
      impl_.log("not found: " + *path + " (from " + peer_ + ")");
      return send(error_response(req, http::status::not_found, "not found"), false);
    }
    Response res{http::status::ok, req.version()};
    res.set(http::field::server, "armtrack");
    res.set(http::field::content_type, file->content_type);
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("Referrer-Policy", "no-referrer");
    res.set("Content-Security-Policy",
            "default-src 'self'; connect-src 'self' ws: wss:; img-src 'self' data:; "
            "style-src 'self' 'unsafe-inline'; frame-ancestors 'none'");
    if (from_query && token_shown_) {
      res.set(http::field::set_cookie, std::string(kTokenCookie) + "=" + *token_shown_ +
                                           "; Path=/; HttpOnly; SameSite=Strict" +
                                           (kIsTls<Stream> ? "; Secure" : ""));
    }
    res.keep_alive(req.keep_alive());
    if (req.method() == http::verb::head) {
      res.content_length(file->body.size());
    } else {
      res.body() = std::move(file->body);
      res.prepare_payload();
    }
    send(std::move(res), !req.keep_alive());
  }

  /// The strictest ServerConfig::path_roles entry whose prefix the path starts with.
  const PathRole* gate_of(const std::string& path) const {
    const PathRole* gate = nullptr;
    for (const PathRole& g : impl_.cfg.path_roles)
      if (path.starts_with(g.prefix) && (!gate || role_at_least(g.role, gate->role))) gate = &g;
    return gate;
  }

  /// 403 for a token whose role is too low for the path: readable for the person who opened it.
  void refuse_role(const Request& req, const std::string& path, const PathRole& gate) {
    const std::string need(role_name(gate.role));
    const std::string have(role_name(principal_.role));
    const auto a = [](const std::string& w) { return w == "admin" ? "an " + w : "a " + w; };
    const std::string why = path + " needs " + a(need) + " token (this one is " + a(have) + "'s)";
    if (path.starts_with("/api/")) return refuse_api(req, http::status::forbidden, why);
    ++impl_.refused;
    impl_.log("refused " + std::string(req.method_string()) + " from " + peer_ + ": " + why);
    Response res = error_response(req, http::status::forbidden, why);
    if (path.ends_with(".html") || path.ends_with("/")) {
      res.set(http::field::content_type, "text/html; charset=utf-8");
      res.body() = "<!doctype html><html lang=\"en\"><meta charset=\"utf-8\"><title>armtrack — "
                   "not allowed</title><body style=\"font:18px system-ui;margin:3em\"><h1>Not "
                   "allowed</h1><p>This page is for " + need + "s. The token you used is " +
                   a(have) + "'s token.</p><p>Ask the clinic for " + a(need) +
                   " token, or open the training page the patient's armtrack printed.</p>\n";
      res.prepare_payload();
    }
    send(std::move(res), /*close_after=*/true);
  }

  // The message may quote the request (a path): escaped, so never binary or invalid UTF-8.
  static std::string json_error(const std::string& message) {
    return nlohmann::json{{"error", printable(message, 300)}}.dump(
               -1, ' ', false, nlohmann::json::error_handler_t::replace) +
           "\n";
  }

  Response json_response(const Request& req, int status, std::string body) {
    Response res{static_cast<http::status>(status), req.version()};
    res.set(http::field::server, "armtrack");
    res.set(http::field::content_type, "application/json");
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("Referrer-Policy", "no-referrer");
    res.keep_alive(req.keep_alive());
    res.body() = std::move(body);
    res.prepare_payload();
    return res;
  }

  void refuse_api(const Request& req, http::status status, const std::string& why) {
    ++impl_.refused;
    impl_.log("refused " + std::string(req.method_string()) + " from " + peer_ + ": " + why);
    send(json_response(req, static_cast<int>(status), json_error(why)), !req.keep_alive());
  }

  // /api/…: the token has been checked. PUT/POST change the session, so a browser's must come
  // from an allowed origin and be JSON (a cross-site form cannot send that without a CORS
  // preflight, which this server never grants).
  void handle_api(const Request& req, const std::string& path) {
    const auto method = req.method();
    const bool changes = method == http::verb::put || method == http::verb::post;
    if (!changes && method != http::verb::get && method != http::verb::head) {
      return refuse_api(req, http::status::method_not_allowed,
                        "method " + std::string(req.method_string()) + " not allowed on " + path);
    }
    if (changes && !origin_allowed(req)) {
      return refuse_api(req, http::status::forbidden,
                        std::string(req.method_string()) + " " + path + " from foreign origin " +
                            std::string(req[http::field::origin]));
    }
    if (changes) {
      const auto type = req[http::field::content_type];
      const auto semi = type.find(';');
      std::string base(type.substr(0, semi == std::string_view::npos ? type.size() : semi));
      while (!base.empty() && base.back() == ' ') base.pop_back();
      std::transform(base.begin(), base.end(), base.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      const ApiBodyRule* rule = body_rule(req);
      std::string wanted = rule ? rule->content_type : "application/json";
      std::transform(wanted.begin(), wanted.end(), wanted.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (base != wanted) {
        return refuse_api(req, http::status::unsupported_media_type,
                          std::string(req.method_string()) + " " + path +
                              ": Content-Type must be " + wanted);
      }
    }
    if (!impl_.cfg.api) return refuse_api(req, http::status::not_found, "no API at " + path);
    ApiResponse answer;
    try {
      answer = impl_.cfg.api({std::string(req.method_string()), path, req.body(), principal_,
                              std::string(req.target())});
    } catch (const std::exception& e) {
      impl_.log("API " + path + " failed: " + e.what());
      answer = {500, json_error("internal error")};
    }
    if (answer.status >= 400) {
      ++impl_.refused;
      impl_.log(std::string(req.method_string()) + " " + path + " from " + peer_ + ": " +
                std::to_string(answer.status));
    }
    if (answer.status < 100 || answer.status > 599) answer.status = 500;
    Response res = json_response(req, answer.status, std::move(answer.body));
    if (method == http::verb::head) {
      const auto length = res.body().size();
      res.body().clear();
      res.content_length(length);
    }
    send(std::move(res), !req.keep_alive());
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
  std::uint64_t pending_id_;
  Clock::time_point auth_deadline_;
  bool authenticated_ = false;
  Principal principal_;                     // of the last authenticated request
  std::optional<std::string> token_shown_;  // its token (set as the cookie when from the query)
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace

template <class Stream>
void start_http_session(Server::Impl& impl, Stream stream, std::string peer, std::string address) {
  std::make_shared<HttpSession<Stream>>(impl, std::move(stream), std::move(peer), address)->run();
}

template void start_http_session<PlainStream>(Server::Impl&, PlainStream, std::string,
                                              std::string);
template void start_http_session<TlsStream>(Server::Impl&, TlsStream, std::string, std::string);

}  // namespace armtrack::live
