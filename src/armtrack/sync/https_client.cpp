#include "armtrack/sync/https_client.hpp"

#define BOOST_BEAST_USE_STD_STRING_VIEW

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>.
#include <utility>

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <optional>

namespace armtrack::sync {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace ssl = boost::asio::ssl;
using tcp = net::ip::tcp;

std::string RemoteUrl::text() const {
  return "https://" + host + ":" + std::to_string(port);
}

RemoteUrl parse_remote_url(const std::string& url) {
  const std::string scheme = "https://";
  if (url.starts_with("http://"))
    throw UsageError("'" + url + "': plain HTTP would send the token and the patient's sessions "
                     "unencrypted; the clinic server is https://HOST[:PORT]");
  if (!url.starts_with(scheme))
    throw UsageError("the clinic server is https://HOST[:PORT] (got '" + url + "')");
  std::string rest = url.substr(scheme.size());
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  if (rest.find('/') != std::string::npos || rest.find('@') != std::string::npos)
    throw UsageError("the clinic server is https://HOST[:PORT], no path (got '" + url + "')");
  RemoteUrl r;
  std::string port;
  if (rest.starts_with("[")) {  // [v6]:port
    const auto close = rest.find(']');
    if (close == std::string::npos) throw UsageError("bad address in '" + url + "'");
    r.host = rest.substr(1, close - 1);
    if (close + 1 < rest.size()) {
      if (rest[close + 1] != ':') throw UsageError("bad address in '" + url + "'");
      port = rest.substr(close + 2);
    }
  } else if (const auto colon = rest.rfind(':'); colon != std::string::npos) {
    r.host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
  } else {
    r.host = rest;
  }
  if (r.host.empty()) throw UsageError("no host in '" + url + "'");
  if (!port.empty()) {
    int p = 0;
    for (const char c : port) {
      if (c < '0' || c > '9' || p > 65535) throw UsageError("bad port in '" + url + "'");
      p = p * 10 + (c - '0');
    }
    if (p <= 0 || p > 65535) throw UsageError("bad port in '" + url + "'");
    r.port = static_cast<std::uint16_t>(p);
  }
  return r;
}

struct HttpsClient::Impl {
  HttpsClientOptions o;
  net::io_context ioc;
  ssl::context ctx{ssl::context::tls_client};
  std::optional<beast::ssl_stream<beast::tcp_stream>> stream;
  beast::flat_buffer buffer;
  int connections = 0;

  /// Runs the io_context until `done`, the deadline or stop(); false when not done.
  bool run_until(const bool& done, std::chrono::steady_clock::time_point deadline) {
    ioc.restart();
    while (!done) {
      if (o.stop && o.stop()) return false;
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return false;
      ioc.run_one_for(std::min<std::chrono::steady_clock::duration>(deadline - now,
                                                                    std::chrono::milliseconds(100)));
      if (ioc.stopped()) ioc.restart();
    }
    return true;
  }

  [[noreturn]] void fail(const std::string& what, beast::error_code ec) {
    close();
    if (o.stop && o.stop()) throw NetworkError(o.remote.text() + ": stopped");
    throw NetworkError(o.remote.text() + ": " + what + (ec ? ": " + ec.message() : ""));
  }

  void close() {
    if (stream) {
      beast::error_code ignored;
      beast::get_lowest_layer(*stream).socket().close(ignored);
      stream.reset();
    }
    buffer.clear();
  }

  template <class Start>
  beast::error_code wait(const char* what, Start&& start) {
    bool done = false;
    beast::error_code result;
    start([&](beast::error_code ec, auto&&...) {
      result = ec;
      done = true;
    });
    if (!run_until(done, std::chrono::steady_clock::now() + o.timeout)) {
      // Closing the socket cancels the operation; let its handler run before this frame ends.
      beast::error_code ignored;
      beast::get_lowest_layer(*stream).socket().close(ignored);
      ioc.restart();
      while (!done && ioc.run_one_for(std::chrono::milliseconds(100)) > 0) {
      }
      fail(std::string(what) + " timed out", {});
    }
    return result;
  }

  void connect() {
    close();
    stream.emplace(ioc, ctx);
    ++connections;
    tcp::resolver resolver(ioc);
    beast::error_code ec;
    const auto results = resolver.resolve(o.remote.host, std::to_string(o.remote.port), ec);
    if (ec) fail("cannot resolve " + o.remote.host, ec);
    ec = wait("connect", [&](auto h) { beast::get_lowest_layer(*stream).async_connect(results, h); });
    if (ec) fail("cannot connect", ec);
    // SNI: SSL_set_tlsext_host_name is a macro with an old-style cast; this is what it expands to.
    ::SSL_ctrl(stream->native_handle(), SSL_CTRL_SET_TLSEXT_HOSTNAME, TLSEXT_NAMETYPE_host_name,
               const_cast<char*>(o.remote.host.c_str()));
    stream->set_verify_callback(ssl::host_name_verification(o.remote.host));
    ec = wait("TLS handshake", [&](auto h) { stream->async_handshake(ssl::stream_base::client, h); });
    if (ec) {
      const long verify = ::SSL_get_verify_result(stream->native_handle());
      if (verify != X509_V_OK) {
        const std::string why = ::X509_verify_cert_error_string(verify);
        close();
        throw CertificateError(
            o.remote.text() + ": the server's certificate is not trusted (" + why +
            (o.ca_file.empty() ? "); give the clinic's certificate with --ca FILE"
                               : "; not signed by " + o.ca_file.string() + ")"));
      }
      fail("TLS handshake failed", ec);
    }
  }
};

HttpsClient::HttpsClient(HttpsClientOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->o = std::move(options);
  auto& ctx = impl_->ctx;
  ctx.set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                  ssl::context::no_sslv3 | ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1);
  ctx.set_verify_mode(ssl::verify_peer);
  beast::error_code ec;
  if (!impl_->o.ca_file.empty()) {
    ctx.load_verify_file(impl_->o.ca_file.string(), ec);
    if (ec)
      throw InputError(impl_->o.ca_file.string() + ": cannot read it as PEM certificates (" +
                       ec.message() + ")");
  } else {
    ctx.set_default_verify_paths(ec);
  }
}

HttpsClient::~HttpsClient() {
  impl_->close();
}

int HttpsClient::connections() const {
  return impl_->connections;
}

void HttpsClient::disconnect() {
  impl_->close();
}

HttpsResponse HttpsClient::request(const std::string& method, const std::string& target,
                                   const std::string& token, const std::string& body,
                                   const std::string& content_type) {
  auto& d = *impl_;
  if (!d.stream) d.connect();
  http::request<http::string_body> req{http::string_to_verb(method), target, 11};
  req.set(http::field::host, d.o.remote.host);
  req.set(http::field::user_agent, "armtrack-sync");
  if (!token.empty()) req.set(http::field::authorization, "Bearer " + token);
  if (!content_type.empty()) req.set(http::field::content_type, content_type);
  req.keep_alive(true);
  req.body() = body;
  req.prepare_payload();
  beast::error_code ec = d.wait("request", [&](auto h) { http::async_write(*d.stream, req, h); });
  if (ec) d.fail("sending " + method + " failed", ec);
  http::response_parser<http::string_body> parser;
  parser.body_limit(1 << 20);
  ec = d.wait("answer", [&](auto h) { http::async_read(*d.stream, d.buffer, parser, h); });
  if (ec) d.fail("no answer to " + method, ec);
  auto res = parser.release();
  if (!res.keep_alive()) d.close();
  return {static_cast<int>(res.result_int()), std::move(res.body())};
}

}  // namespace armtrack::sync
