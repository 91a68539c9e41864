// The HTTP + WebSocket server on Boost.Beast: one I/O thread; binds, accepts (plain TCP or TLS)
// and fans published messages out to the stream clients. The connections themselves are in
// server_http_session.cpp and server_stream_session.cpp, the viewer's files in static_files.cpp.
#include "armtrack/live/server.hpp"

#include <sys/syscall.h>
#include <unistd.h>

#include "armtrack/core/error.hpp"
#include "armtrack/live/server_impl.hpp"

namespace armtrack::live {

bool Server::Impl::admit(const std::string& address) {
  const auto it = pending_by_address.find(address);
  if (it != pending_by_address.end() && it->second >= cfg.max_pending_per_address) return false;
  if (pending.size() >= cfg.max_pending && !pending.empty()) {
    // Many addresses at once: the oldest unauthenticated connection makes room.
    const auto oldest = pending.begin();
    Session* victim = oldest->second.session;
    remove_pending(oldest->first);
    ++evicted;
    victim->shutdown();
  }
  return true;
}

void Server::Impl::do_accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (ec) {
      log("accept failed: " + ec.message());
    } else {
      beast::error_code pe;
      const auto ep = socket.remote_endpoint(pe);
      std::string address = pe ? "?" : ep.address().to_string();
      std::string peer = pe ? "?" : address + ":" + std::to_string(ep.port());
      if (sessions.size() >= cfg.max_connections) {
        log("refused connection from " + peer + ": " + std::to_string(cfg.max_connections) +
            " connections open");
        ++conn_refused;
        socket.close(pe);
      } else if (!admit(address)) {
        log("refused connection from " + peer + ": " +
            std::to_string(cfg.max_pending_per_address) +
            " connections from this address have not shown the token yet");
        ++conn_refused;
        socket.close(pe);
      } else if (tls) {
        start_http_session(*this, TlsStream(PlainStream(std::move(socket)), *tls), std::move(peer),
                           std::move(address));
      } else {
        start_http_session(*this, PlainStream(std::move(socket)), std::move(peer),
                           std::move(address));
      }
    }
    do_accept();
  });
}

Server::Server(ServerConfig config) : impl_(std::make_shared<Impl>()) {
  Impl& s = *impl_;
  s.cfg = std::move(config);
  s.files = StaticFiles(s.cfg.web_root, s.cfg.node_modules);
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
  if (s.cfg.max_viewers == 0 || s.cfg.max_pending == 0 || s.cfg.max_pending_per_address == 0)
    throw UsageError("the viewer and connection limits must be at least 1");
  s.logger = std::make_unique<RateLimitedLog>(s.cfg.log, s.cfg.log_lines_per_second, 50);
  s.origins = default_allowed_origins(s.cfg.listen_address, s.acceptor.local_endpoint().port(),
                                      s.tls.has_value());
  s.origins.insert(s.origins.end(), s.cfg.allowed_origins.begin(), s.cfg.allowed_origins.end());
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

void Server::publish_event(std::shared_ptr<const std::string> message, std::string retain_key) {
  Impl* s = impl_.get();
  if (s->stopping) return;
  net::post(s->ioc, [s, key = std::move(retain_key),
                     m = Message{std::move(message), 0, {}, /*event=*/true}] {
    if (!key.empty()) s->retained[key] = m;
    for (StreamClient* c : s->clients) c->deliver(m);
  });
}

ServerStats Server::stats(bool clear_latencies) const {
  ServerStats st;
  st.clients = impl_->client_count.load();
  st.messages_sent = impl_->sent.load();
  st.messages_dropped = impl_->dropped.load();
  st.requests_refused = impl_->refused.load();
  st.connections_refused = impl_->conn_refused.load();
  st.pending_evicted = impl_->evicted.load();
  st.log_lines_suppressed = impl_->logger ? impl_->logger->suppressed() : 0;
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
