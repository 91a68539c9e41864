// A WebSocket client of `armtrack serve`/`demo`'s pose stream (Boost.Beast, nlohmann-json): prints
// the hook tip (body frame, m) and opening of the first N poses. Usage: stream_client PORT TOKEN [N]
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace net = boost::asio;
namespace ws = boost::beast::websocket;
int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s PORT TOKEN [N]\n", argv[0]);
    return 2;
  }
  try {
    net::io_context ioc;
    ws::stream<net::ip::tcp::socket> stream(ioc);
    net::connect(stream.next_layer(), net::ip::tcp::resolver(ioc).resolve("127.0.0.1", argv[1]));
    stream.handshake("127.0.0.1", std::string("/stream?token=") + argv[2]);
    for (int n = 0, want = argc > 3 ? std::stoi(argv[3]) : 100; n < want;) {
      boost::beast::flat_buffer buf;
      stream.read(buf);
      const auto msg = nlohmann::json::parse(boost::beast::buffers_to_string(buf.data()));
      if (msg.value("type", "") != "pose") continue;  // the first message is the "hello"
      const auto& hook = msg["joints"]["hook"];
      std::printf("t %.3f s  hook %.3f %.3f %.3f m  open %s mm\n", msg["t"].get<double>(),
                  hook[0].get<double>(), hook[1].get<double>(), hook[2].get<double>(),
                  msg["hook_open_mm"].dump().c_str());
      ++n;
    }
    stream.close(ws::close_code::normal);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stream_client: %s\n", e.what());
    return 1;
  }
  return 0;
}
