// Fuzz target: the live server as a hostile network client meets it — HTTP requests (static
// files, the token, the training API with its plan and control bodies) and, after a valid
// WebSocket handshake, raw WebSocket frames. One real server on loopback for the whole run; each
// input is one TCP connection: byte 0 chooses HTTP (even) or WebSocket (odd), the rest is sent,
// then the client half-closes and reads until the server closes. A crash, a hang (libFuzzer's
// -timeout), a sanitizer report or a log line with a control byte is a defect.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "armtrack/live/live_training.hpp"
#include "armtrack/live/server.hpp"
#include "armtrack/live/training_api.hpp"
#include "armtrack/train/plan.hpp"
#include "armtrack/train/workspace.hpp"
#include "fuzz_support.hpp"

using namespace armtrack;

namespace {

constexpr const char* kToken = "fuzz-token-0123456789";

struct Fixture {
  std::unique_ptr<live::LiveTraining> training;
  live::TrainingApi api;
  std::unique_ptr<live::Server> server;

  Fixture() {
    const auto web = fuzz::scratch_dir() / "web";
    std::filesystem::create_directories(web);
    std::ofstream(web / "index.html") << "<!doctype html><title>armtrack</title>";
    training = std::make_unique<live::LiveTraining>(
        train::default_plan(), train::Workspace::free_space(0.30, 0.27), 1,
        [](std::string, std::string) {});
    api.training = training.get();
    api.recalibrate = [] { return true; };
    live::ServerConfig cfg;
    cfg.port = 0;
    cfg.web_root = web;
    cfg.node_modules = fuzz::scratch_dir() / "node_modules";
    cfg.token = kToken;
    cfg.request_timeout = std::chrono::milliseconds(300);
    cfg.api = [this](const live::ApiRequest& r) { return live::handle_training_api(api, r); };
    cfg.log = [](const std::string& line) {
      for (const unsigned char c : line)
        if (c < 0x20 || c == 0x7f) {
          std::fprintf(stderr, "log line with control byte 0x%02x: %s\n", c, line.c_str());
          std::abort();
        }
    };
    server = std::make_unique<live::Server>(cfg);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

/// One connection: sends `bytes`, half-closes, reads until the server closes (or 2 s).
void exchange(std::uint16_t port, const std::string& bytes) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) std::abort();
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return;  // refused (a connection limit): the server's choice
  }
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);
  char buf[4096];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    if (::recv(fd, buf, sizeof buf, 0) <= 0) break;
  }
  ::close(fd);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  Fixture& f = fixture();
  std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  if (data[0] % 2 == 1) {
    bytes = std::string("GET /stream HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                        "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                        "Sec-WebSocket-Version: 13\r\nAuthorization: Bearer ") +
            kToken + "\r\n\r\n" + bytes;
  }
  exchange(f.server->port(), bytes);
  return 0;
}
