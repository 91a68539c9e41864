// A TCP proxy on loopback that behaves like a bad home uplink, for the clinic-sync test and
// benchmark: every connection is cut (both sockets closed) every `cut_every`, and each direction
// is limited to `bytes_per_second` (0: unlimited). One thread per connection, POSIX sockets.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <list>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace armtrack::testing {

class DropProxy {
 public:
  DropProxy(std::uint16_t upstream_port, std::chrono::milliseconds cut_every,
            double bytes_per_second = 0)
      : upstream_(upstream_port), cut_every_(cut_every), rate_(bytes_per_second) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(listen_fd_, 64) != 0 ||
        ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0)
      throw std::runtime_error("drop proxy: cannot listen");
    port_ = ntohs(a.sin_port);
    acceptor_ = std::thread([this] { accept_loop(); });
    cutter_ = std::thread([this] { cut_loop(); });
  }
  ~DropProxy() {
    stop_ = true;
    ::shutdown(listen_fd_, SHUT_RDWR);
    ::close(listen_fd_);
    acceptor_.join();
    cutter_.join();
    cut_all();
    for (auto& c : links_) c.thread.join();  // the acceptor is gone: the list is fixed
  }
  DropProxy(const DropProxy&) = delete;
  DropProxy& operator=(const DropProxy&) = delete;

  std::uint16_t port() const { return port_; }
  /// Cuts that closed at least one connection.
  int cuts() const { return cuts_; }
  int connections() const { return connections_; }
  /// Bytes passed client → server.
  std::uint64_t bytes_up() const { return up_; }

 private:
  struct Link {
    int client = -1, server = -1;
    std::atomic<bool> cut{false};
    std::thread thread;
  };

  void accept_loop() {
    while (!stop_) {
      const int c = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (c < 0) {
        if (stop_) return;
        continue;
      }
      const int s = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      a.sin_port = htons(upstream_);
      if (::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        ::close(c);
        ::close(s);
        continue;
      }
      ++connections_;
      std::lock_guard lock(mutex_);
      auto& link = links_.emplace_back();
      link.client = c;
      link.server = s;
      link.thread = std::thread([this, &link] { pump(link); });
    }
  }

  void cut_loop() {
    auto next = std::chrono::steady_clock::now() + cut_every_;
    while (!stop_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      if (std::chrono::steady_clock::now() < next) continue;
      next += cut_every_;
      if (cut_all()) ++cuts_;
    }
  }

  bool cut_all() {
    std::lock_guard lock(mutex_);
    bool any = false;
    for (auto& l : links_) {
      if (l.cut.exchange(true)) continue;
      any = true;
      // shutdown wakes the pump's poll; the pump closes the descriptors.
      ::shutdown(l.client, SHUT_RDWR);
      ::shutdown(l.server, SHUT_RDWR);
    }
    return any;
  }

  void pump(Link& l) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    double budget_sent[2] = {0, 0};
    char buf[16384];
    pollfd fds[2] = {{l.client, POLLIN, 0}, {l.server, POLLIN, 0}};
    while (!l.cut && !stop_) {
      if (::poll(fds, 2, 50) < 0) break;
      bool closed = false;
      for (int i = 0; i < 2 && !closed; ++i) {
        if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        std::size_t want = sizeof buf;
        if (rate_ > 0) {
          // Token bucket of one second's worth: wait until this direction may send more.
          const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
          const double allowed = rate_ * elapsed + std::min(rate_, 16384.0) - budget_sent[i];
          if (allowed < 1) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            continue;
          }
          want = std::min<std::size_t>(want, static_cast<std::size_t>(allowed));
        }
        const ssize_t n = ::recv(fds[i].fd, buf, want, 0);
        if (n <= 0) {
          closed = true;
          break;
        }
        budget_sent[i] += static_cast<double>(n);
        if (i == 0) up_ += static_cast<std::uint64_t>(n);
        const int to = fds[1 - i].fd;
        for (ssize_t done = 0; done < n;) {
          const ssize_t w = ::send(to, buf + done, static_cast<std::size_t>(n - done), MSG_NOSIGNAL);
          if (w <= 0) {
            closed = true;
            break;
          }
          done += w;
        }
      }
      if (closed) break;
    }
    std::lock_guard lock(mutex_);  // cut_all() never touches a closed descriptor
    l.cut = true;
    ::close(l.client);
    ::close(l.server);
  }

  std::uint16_t upstream_;
  std::chrono::milliseconds cut_every_;
  double rate_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> cuts_{0}, connections_{0};
  std::atomic<std::uint64_t> up_{0};
  std::mutex mutex_;
  std::list<Link> links_;
  std::thread acceptor_, cutter_;
};

}  // namespace armtrack::testing
