// A WebSocket viewer of the live server: the handshake, its own bounded queue of messages (the
// oldest not yet on the wire is dropped when it falls behind), and the one message a viewer may
// send, {"type":"subscribe","decimate":N}.
#include "armtrack/live/server_impl.hpp"  // first: it configures Beast

#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <deque>
#include <nlohmann/json.hpp>

namespace armtrack::live {

namespace websocket = beast::websocket;

namespace {

template <class Stream>
class StreamSession final : public Session,
                            public StreamClient,
                            public std::enable_shared_from_this<StreamSession<Stream>> {
 public:
  StreamSession(Server::Impl& impl, Stream&& stream, std::string peer, unsigned decimate)
      : impl_(impl), ws_(std::move(stream)), peer_(std::move(peer)), decimate_(decimate) {
    impl_.sessions.insert(this);
    ++impl_.stream_sessions;
  }
  ~StreamSession() override {
    --impl_.stream_sessions;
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
    if (closing_ || (!m.event && m.seq % decimate_ != 0)) return;
    if (outbox_.size() >= impl_.cfg.client_queue_frames) {
      // The front may be on the wire; drop the oldest one that is not, an event only when a
      // client that stopped reading has four queues' worth of them.
      const auto first = writing_ ? outbox_.begin() + 1 : outbox_.begin();
      auto victim = first;
      while (victim != outbox_.end() && victim->event) ++victim;
      if (victim == outbox_.end() && outbox_.size() >= 4 * impl_.cfg.client_queue_frames)
        victim = first;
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
    if (!hello.empty()) deliver({std::make_shared<const std::string>(hello), 0, {}, true});
    for (const auto& [key, message] : impl_.retained) deliver(message);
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

}  // namespace

template <class Stream>
void start_stream_session(Server::Impl& impl, Stream stream, std::string peer, unsigned decimate,
                          HttpRequest req) {
  std::make_shared<StreamSession<Stream>>(impl, std::move(stream), std::move(peer), decimate)
      ->run(std::move(req));
}

template void start_stream_session<PlainStream>(Server::Impl&, PlainStream, std::string, unsigned,
                                                HttpRequest);
template void start_stream_session<TlsStream>(Server::Impl&, TlsStream, std::string, unsigned,
                                              HttpRequest);

}  // namespace armtrack::live
