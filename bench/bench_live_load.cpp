// The live server under load and attack, against a real `armtrack demo` process (the emulated
// board at the device rate, the real pipeline and server): many viewers at once, slowloris, a
// flood of bad tokens and malformed HTTP/WebSocket traffic, and a soak. Every viewer checks that
// it gets every pose frame (consecutive `seq`); the demo's RSS, open fds and CPU are sampled
// from /proc. The clients are one epoll-style poll loop (raw sockets, a minimal WebSocket
// reader), so 200 viewers cost one thread. Figures: bench/README.md, 'Live server under load'.
//
// Usage:
//   bench_live_load viewers N SECONDS        N viewers at once; admitted, frames, gaps
//   bench_live_load hostile SECONDS          20 viewers + 1000 slowloris + bad-token flood +
//                                            malformed HTTP/WebSocket; RSS bounded, no gaps
//   bench_live_load soak SECONDS [VIEWERS]   RSS and fds every 10 s (default 20 viewers)
// Options (after the mode): --armtrack PATH (default: ../bin/armtrack next to this program),
//   --max-viewers N, --client-queue FRAMES (passed to demo).
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
constexpr const char* kToken = "bench-load-token-0123456789abcdef";

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- the demo process ------------------------------------------------------------------

struct Demo {
  pid_t pid = -1;
  std::uint16_t port = 0;
  std::filesystem::path dir;
  std::filesystem::path log;  // its stderr
};

Demo start_demo(const std::string& exe, double seconds, const std::string& extra) {
  Demo d;
  char tmpl[] = "/tmp/bench-live-load-XXXXXX";
  d.dir = ::mkdtemp(tmpl);
  d.log = d.dir / "demo.log";
  int out[2];
  if (::pipe(out) != 0) throw std::runtime_error("pipe");
  d.pid = ::fork();
  if (d.pid == 0) {
    ::dup2(out[1], 1);
    const int err = ::open(d.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(err, 2);
    ::close(out[0]);
    const std::string cmd = "exec '" + exe + "' demo --http-port 0 --no-training --token " +
                            kToken + " --seconds " + std::to_string(seconds) + " --record-dir '" +
                            (d.dir / "sessions").string() + "' " + extra;
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(out[1]);
  FILE* f = ::fdopen(out[0], "r");
  char line[512];
  while (std::fgets(line, sizeof line, f)) {
    const char* p = std::strstr(line, "127.0.0.1:");
    if (p && std::strncmp(line, "viewer:", 7) == 0) {
      d.port = static_cast<std::uint16_t>(std::atoi(p + 10));
      break;
    }
  }
  std::thread([f] {  // keep draining its stdout
    char buf[512];
    while (std::fgets(buf, sizeof buf, f)) {
    }
    std::fclose(f);
  }).detach();
  if (d.port == 0) throw std::runtime_error("demo did not print its URL; see " + d.log.string());
  return d;
}

void stop_demo(Demo& d) {
  if (d.pid <= 0) return;
  ::kill(d.pid, SIGTERM);
  int st = 0;
  ::waitpid(d.pid, &st, 0);
  d.pid = -1;
}

struct ProcSample {
  double rss_mb = 0;
  double anon_mb = 0;  ///< RssAnon: heap, stacks, anonymous mappings
  double file_mb = 0;  ///< RssFile: pages of the binary, libraries and mapped files
  int fds = 0;
  double cpu_s = 0;
};

ProcSample sample_proc(pid_t pid) {
  ProcSample s;
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    double* field = key == "VmRSS:"     ? &s.rss_mb
                    : key == "RssAnon:" ? &s.anon_mb
                    : key == "RssFile:" ? &s.file_mb
                                        : nullptr;
    if (field) {
      double kb = 0;
      status >> kb;
      *field = kb / 1024.0;
    }
    std::getline(status, key);
  }
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
    ++s.fds;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close != std::string::npos) {
    std::istringstream rest(text.substr(close + 2));
    std::string field;
    double ut = 0, st = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
      if (i == 14) ut = std::stod(field);
      if (i == 15) st = std::stod(field);
    }
    s.cpu_s = (ut + st) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }
  return s;
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double l = 0;
  in >> l;
  return l;
}

// ---- sockets -----------------------------------------------------------------------------

/// Non-blocking TCP connection from `source` (a 127.x.y.z address) to 127.0.0.1:port.
int connect_from(const std::string& source, std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in src{};
  src.sin_family = AF_INET;
  ::inet_pton(AF_INET, source.c_str(), &src.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src) != 0) {
    ::close(fd);
    return -1;
  }
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  dst.sin_port = htons(port);
  ::inet_pton(AF_INET, "127.0.0.1", &dst.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&dst), sizeof dst) != 0) {
    ::close(fd);
    return -1;
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

void send_all(int fd, const std::string& data) {
  std::size_t done = 0;
  const auto until = Clock::now() + 2s;
  while (done < data.size() && Clock::now() < until) {
    const ssize_t n = ::send(fd, data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd, POLLOUT, 0};
      ::poll(&p, 1, 50);
    } else {
      return;
    }
  }
}

std::string upgrade_request(const std::string& target, const std::string& token_header) {
  return "GET " + target +
         " HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n" +
         token_header + "\r\n";
}

// ---- viewers: a minimal WebSocket reader per connection, all in one poll loop -------------

struct Viewer {
  int fd = -1;
  bool upgraded = false;
  bool closed = false;
  int status = 0;  // HTTP status of the handshake answer
  std::string in;
  std::uint64_t frames = 0, gaps = 0, missing = 0;
  std::int64_t first_seq = -1, last_seq = -1;
  Clock::time_point first_at{}, last_at{};

  void on_message(const char* p, std::size_t n) {
    const std::string_view m(p, n);
    if (m.find("\"type\":\"pose\"") == std::string_view::npos) return;
    const auto k = m.find("\"seq\":");
    if (k == std::string_view::npos) return;
    const std::int64_t seq = std::atoll(std::string(m.substr(k + 6, 20)).c_str());
    if (last_seq >= 0 && seq != last_seq + 1) {
      ++gaps;
      if (seq > last_seq) missing += static_cast<std::uint64_t>(seq - last_seq - 1);
    }
    if (first_seq < 0) {
      first_seq = seq;
      first_at = Clock::now();
    }
    last_seq = seq;
    last_at = Clock::now();
    ++frames;
  }

  // Parses what arrived: the 101 answer, then server frames (unmasked).
  void parse() {
    if (!upgraded) {
      const auto end = in.find("\r\n\r\n");
      if (end == std::string::npos) return;
      status = std::atoi(in.c_str() + 9);
      if (status != 101) {
        closed = true;
        return;
      }
      upgraded = true;
      in.erase(0, end + 4);
    }
    std::size_t pos = 0;
    for (;;) {
      if (in.size() - pos < 2) break;
      const auto b0 = static_cast<unsigned char>(in[pos]);
      std::uint64_t len = static_cast<unsigned char>(in[pos + 1]) & 0x7f;
      std::size_t head = 2;
      if (len == 126) {
        if (in.size() - pos < 4) break;
        len = (static_cast<unsigned char>(in[pos + 2]) << 8) | static_cast<unsigned char>(in[pos + 3]);
        head = 4;
      } else if (len == 127) {
        if (in.size() - pos < 10) break;
        len = 0;
        for (int i = 0; i < 8; ++i) len = (len << 8) | static_cast<unsigned char>(in[pos + 2 + i]);
        head = 10;
      }
      if (in.size() - pos - head < len) break;
      const int opcode = b0 & 0x0f;
      if (opcode == 1) on_message(in.data() + pos + head, len);
      if (opcode == 8) closed = true;
      if (opcode == 9) {  // ping: answer with a masked pong (zero mask)
        std::string pong = "\x8a";
        pong.push_back(static_cast<char>(0x80 | std::min<std::uint64_t>(len, 125)));
        pong.append(4, '\0');
        pong.append(in, pos + head, std::min<std::uint64_t>(len, 125));
        send_all(fd, pong);
      }
      pos += head + len;
    }
    in.erase(0, pos);
  }
};

/// Runs `viewers` (already connected, handshake sent) until `until`, reading everything.
void pump(std::vector<Viewer>& viewers, Clock::time_point until, const std::atomic<bool>* stop) {
  std::vector<pollfd> fds;
  char buf[65536];
  while (Clock::now() < until && !(stop && stop->load())) {
    fds.clear();
    for (auto& v : viewers) fds.push_back({v.closed ? -1 : v.fd, POLLIN, 0});
    ::poll(fds.data(), fds.size(), 50);
    for (std::size_t i = 0; i < viewers.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Viewer& v = viewers[i];
      for (;;) {
        const ssize_t n = ::recv(v.fd, buf, sizeof buf, 0);
        if (n > 0) {
          v.in.append(buf, static_cast<std::size_t>(n));
          if (n < static_cast<ssize_t>(sizeof buf)) break;
        } else {
          if (n == 0 || (errno != EAGAIN && errno != EINTR)) v.closed = true;
          break;
        }
      }
      v.parse();
    }
  }
}

std::vector<Viewer> connect_viewers(int n, std::uint16_t port) {
  std::vector<Viewer> viewers(static_cast<std::size_t>(n));
  for (auto& v : viewers) {
    v.fd = connect_from("127.0.0.1", port);
    if (v.fd < 0) {
      v.closed = true;
      continue;
    }
    send_all(v.fd, upgrade_request("/stream", std::string("Authorization: Bearer ") + kToken +
                                                  "\r\n"));
  }
  return viewers;
}

struct ViewerSummary {
  int admitted = 0, refused = 0, lost = 0;
  std::uint64_t gaps = 0, missing = 0, min_frames = 0, max_frames = 0;
  double min_rate = 0, median_rate = 0;
  std::map<int, int> statuses;
};

ViewerSummary summarise(const std::vector<Viewer>& viewers) {
  ViewerSummary s;
  std::vector<double> rates;
  std::vector<std::uint64_t> frames;
  for (const auto& v : viewers) {
    if (v.upgraded) {
      ++s.admitted;
      if (v.closed) ++s.lost;
      s.gaps += v.gaps;
      s.missing += v.missing;
      frames.push_back(v.frames);
      const double span = std::chrono::duration<double>(v.last_at - v.first_at).count();
      rates.push_back(span > 0 ? static_cast<double>(v.frames - 1) / span : 0.0);
    } else {
      ++s.refused;
      ++s.statuses[v.status];
    }
  }
  if (!rates.empty()) {
    std::sort(rates.begin(), rates.end());
    std::sort(frames.begin(), frames.end());
    s.min_rate = rates.front();
    s.median_rate = rates[rates.size() / 2];
    s.min_frames = frames.front();
    s.max_frames = frames.back();
  }
  return s;
}

void print_viewers(const char* label, const ViewerSummary& s) {
  std::printf(
      "%s: admitted %d, refused %d", label, s.admitted, s.refused);
  for (const auto& [code, n] : s.statuses) std::printf(" (%d× HTTP %d)", n, code);
  std::printf(", closed by the server %d; frames per viewer %llu..%llu, rate min %.2f / median "
              "%.2f Hz; sequence gaps %llu (%llu frames missing)\n",
              s.lost, static_cast<unsigned long long>(s.min_frames),
              static_cast<unsigned long long>(s.max_frames), s.min_rate, s.median_rate,
              static_cast<unsigned long long>(s.gaps), static_cast<unsigned long long>(s.missing));
}

/// Samples the demo every `every` until `until` (on its own thread); peak and last values.
struct Sampler {
  std::vector<std::pair<double, ProcSample>> samples;
  std::thread thread;
  std::atomic<bool> stop{false};
  void start(pid_t pid, std::chrono::milliseconds every) {
    const auto t0 = Clock::now();
    thread = std::thread([this, pid, every, t0] {
      while (!stop) {
        samples.emplace_back(seconds_since(t0), sample_proc(pid));
        for (auto w = 0ms; w < every && !stop; w += 50ms) std::this_thread::sleep_for(50ms);
      }
    });
  }
  void finish() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
  double peak_rss() const {
    double m = 0;
    for (const auto& [t, s] : samples) m = std::max(m, s.rss_mb);
    return m;
  }
  int peak_fds() const {
    int m = 0;
    for (const auto& [t, s] : samples) m = std::max(m, s.fds);
    return m;
  }
};

void raise_fd_limit() {
  rlimit r{};
  ::getrlimit(RLIMIT_NOFILE, &r);
  r.rlim_cur = r.rlim_max;
  ::setrlimit(RLIMIT_NOFILE, &r);
}

// ---- modes -------------------------------------------------------------------------------

int run_viewers(const std::string& exe, int n, double seconds, const std::string& extra) {
  Demo demo = start_demo(exe, seconds + 30, extra);
  std::this_thread::sleep_for(2s);  // the board streams
  const ProcSample before = sample_proc(demo.pid);
  Sampler sampler;
  sampler.start(demo.pid, 1000ms);
  const auto t0 = Clock::now();
  auto viewers = connect_viewers(n, demo.port);
  std::printf("%d viewers connected in %.2f s\n", n, seconds_since(t0));
  pump(viewers, t0 + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(seconds)),
       nullptr);
  const ProcSample after = sample_proc(demo.pid);
  sampler.finish();
  print_viewers("viewers", summarise(viewers));
  std::printf("demo: CPU %.1f %% of one core, RSS %.1f -> %.1f MB (peak %.1f), fds %d -> %d; "
              "load average %.1f\n",
              100.0 * (after.cpu_s - before.cpu_s) / seconds, before.rss_mb, after.rss_mb,
              sampler.peak_rss(), before.fds, after.fds, load_average());
  for (auto& v : viewers)
    if (v.fd >= 0) ::close(v.fd);
  stop_demo(demo);
  return 0;
}

/// Slowloris: `count` connections that send half a request and then a byte every 2 s, and
/// reconnect when the server closes them; from `sources` in turn.
void slowloris(std::uint16_t port, int count, const std::vector<std::string>& sources,
               const std::atomic<bool>& stop, std::atomic<std::uint64_t>& closed_by_server,
               std::atomic<std::uint64_t>& opened) {
  std::vector<int> fds(static_cast<std::size_t>(count), -1);
  std::vector<Clock::time_point> next_drip(fds.size(), Clock::now());
  std::size_t src = 0;
  char buf[4096];
  while (!stop) {
    for (std::size_t i = 0; i < fds.size() && !stop; ++i) {
      if (fds[i] < 0) {
        fds[i] = connect_from(sources[src++ % sources.size()], port);
        if (fds[i] < 0) continue;
        ++opened;
        send_all(fds[i], "GET / HTTP/1.1\r\nHost: x\r\n");
        next_drip[i] = Clock::now() + 2s;
        continue;
      }
      const ssize_t n = ::recv(fds[i], buf, sizeof buf, 0);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
        ::close(fds[i]);
        fds[i] = -1;
        ++closed_by_server;
        continue;
      }
      if (Clock::now() >= next_drip[i]) {
        send_all(fds[i], "X");
        next_drip[i] = Clock::now() + 2s;
      }
    }
    std::this_thread::sleep_for(20ms);
  }
  for (int fd : fds)
    if (fd >= 0) ::close(fd);
}

/// One hostile request on a new connection; returns the HTTP status (0: none, closed).
int hostile_exchange(std::uint16_t port, const std::string& source, const std::string& request,
                     std::chrono::milliseconds wait) {
  const int fd = connect_from(source, port);
  if (fd < 0) return -1;
  send_all(fd, request);
  std::string got;
  char buf[4096];
  const auto until = Clock::now() + wait;
  while (Clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    got.append(buf, static_cast<std::size_t>(n));
    if (got.find("\r\n\r\n") != std::string::npos && got.compare(0, 12, "HTTP/1.1 101") != 0)
      break;
  }
  ::close(fd);
  return got.size() > 12 ? std::atoi(got.c_str() + 9) : 0;
}

/// WebSocket frames a client must not send (masked as a client's must be, or not).
std::string ws_frame(unsigned char b0, std::uint64_t declared, const std::string& payload,
                     bool masked) {
  std::string f(1, static_cast<char>(b0));
  const unsigned char m = masked ? 0x80 : 0;
  if (declared < 126) {
    f.push_back(static_cast<char>(m | declared));
  } else if (declared < 65536) {
    f.push_back(static_cast<char>(m | 126));
    f.push_back(static_cast<char>(declared >> 8));
    f.push_back(static_cast<char>(declared & 0xff));
  } else {
    f.push_back(static_cast<char>(m | 127));
    for (int i = 7; i >= 0; --i) f.push_back(static_cast<char>((declared >> (8 * i)) & 0xff));
  }
  if (masked) f.append(4, '\0');
  return f + payload;
}

int run_hostile(const std::string& exe, double seconds, const std::string& extra) {
  raise_fd_limit();
  Demo demo = start_demo(exe, seconds + 30, extra);
  std::this_thread::sleep_for(2s);
  const ProcSample before = sample_proc(demo.pid);
  Sampler sampler;
  sampler.start(demo.pid, 500ms);
  std::atomic<bool> stop{false};
  const auto t0 = Clock::now();
  auto viewers = connect_viewers(20, demo.port);
  std::thread pumper([&] { pump(viewers, Clock::now() + 24h, &stop); });
  std::this_thread::sleep_for(3s);  // the viewers are streaming before the attack

  // 1000 slowloris connections: 500 from one address, 500 from 250 addresses.
  std::vector<std::string> one{"127.0.3.1"}, many;
  for (int i = 1; i <= 250; ++i) many.push_back("127.0.4." + std::to_string(i));
  std::atomic<std::uint64_t> sl_closed{0}, sl_opened{0};
  std::thread sl1([&] { slowloris(demo.port, 500, one, stop, sl_closed, sl_opened); });
  std::thread sl2([&] { slowloris(demo.port, 500, many, stop, sl_closed, sl_opened); });

  // A flood of wrong and missing tokens, malformed and oversized HTTP, bad WebSocket frames.
  std::map<std::string, std::map<int, std::uint64_t>> outcomes;
  std::uint64_t requests = 0;
  const std::string bearer = std::string("Authorization: Bearer ") + kToken + "\r\n";
  const std::vector<std::pair<std::string, std::string>> attacks = {
      {"wrong token", "GET /?token=wrong-token-wrong-token HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"missing token", "GET /index.html HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"wrong token (WebSocket)", upgrade_request("/stream?token=nope", "")},
      {"oversized header (64 KiB)",
       "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(65536, 'a') + "\r\n\r\n"},
      {"oversized body (1 MiB)", "PUT /api/plan HTTP/1.1\r\nHost: x\r\n" + bearer +
                                     "Content-Type: application/json\r\nContent-Length: 1048576"
                                     "\r\n\r\n" +
                                     std::string(1 << 20, '{')},
      {"malformed request line", std::string("\x16\x03\x01\x02\x00garbage\r\n\r\n", 18)},
      {"log injection", "GET /%0aarmtrack:%20forged%1b[31m HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"WebSocket: 16 MiB frame", upgrade_request("/stream", bearer) +
                                      ws_frame(0x81, 16u << 20, std::string(4096, 'x'), true)},
      {"WebSocket: unmasked frame", upgrade_request("/stream", bearer) +
                                        ws_frame(0x81, 5, "hello", false)},
      {"WebSocket: bad opcode", upgrade_request("/stream", bearer) + ws_frame(0x83, 3, "abc", true)},
      {"WebSocket: 5 KiB message", upgrade_request("/stream", bearer) +
                                       ws_frame(0x81, 5000, std::string(5000, '{'), true)},
  };
  std::thread flood([&] {
    std::size_t k = 0;
    while (!stop) {
      const auto& [name, request] = attacks[k++ % attacks.size()];
      const bool ws = name.rfind("WebSocket:", 0) == 0;
      const int status = hostile_exchange(demo.port, "127.0.5.1", request, ws ? 300ms : 1000ms);
      ++outcomes[name][status];
      ++requests;
    }
  });
  const double attack_s = seconds;
  std::this_thread::sleep_for(std::chrono::duration<double>(attack_s));
  const auto attack_end = Clock::now();
  // A viewer that comes during the attack is admitted too.
  auto late = connect_viewers(1, demo.port);
  pump(late, Clock::now() + 3s, nullptr);
  stop = true;
  flood.join();
  sl1.join();
  sl2.join();
  pumper.join();
  const ProcSample after = sample_proc(demo.pid);
  sampler.finish();
  const double attack_wall = std::chrono::duration<double>(attack_end - t0).count() - 3;
  print_viewers("legitimate viewers", summarise(viewers));
  print_viewers("a viewer arriving during the attack", summarise(late));
  std::printf("slowloris: %llu connections opened, %llu closed by the server (%.0f/s)\n",
              static_cast<unsigned long long>(sl_opened.load()),
              static_cast<unsigned long long>(sl_closed.load()),
              static_cast<double>(sl_closed.load()) / attack_wall);
  std::printf("flood: %llu hostile requests (%.0f/s), by kind (HTTP status: count):\n",
              static_cast<unsigned long long>(requests), static_cast<double>(requests) / attack_wall);
  for (const auto& [name, st] : outcomes) {
    std::printf("  %-28s", name.c_str());
    for (const auto& [code, n] : st)
      std::printf(" %d: %llu", code, static_cast<unsigned long long>(n));
    std::printf("\n");
  }
  std::printf("demo: RSS %.1f MB before, peak %.1f MB, after %.1f MB; fds peak %d; CPU %.0f %% of "
              "one core; log %.1f KB for the whole run; load average %.1f\n",
              before.rss_mb, sampler.peak_rss(), after.rss_mb, sampler.peak_fds(),
              100.0 * (after.cpu_s - before.cpu_s) / seconds_since(t0),
              static_cast<double>(std::filesystem::file_size(demo.log)) / 1024.0, load_average());
  for (auto& v : viewers)
    if (v.fd >= 0) ::close(v.fd);
  stop_demo(demo);
  return 0;
}

int run_soak(const std::string& exe, double seconds, int n, const std::string& extra) {
  // The demo outlives the 2 s start, the 60 s warm-up and the soak itself.
  Demo demo = start_demo(exe, seconds + 120, extra);
  std::this_thread::sleep_for(2s);
  auto viewers = connect_viewers(n, demo.port);
  std::atomic<bool> stop{false};
  std::thread pumper([&] { pump(viewers, Clock::now() + 24h, &stop); });
  // Warm-up: the start protocol and the first allocations settle.
  std::this_thread::sleep_for(60s);
  const auto t0 = Clock::now();
  std::vector<std::pair<double, ProcSample>> samples;
  while (seconds_since(t0) < seconds) {
    samples.emplace_back(seconds_since(t0), sample_proc(demo.pid));
    // The trace as it goes (a run cut short still shows its figures).
    const ProcSample& last = samples.back().second;
    std::fprintf(stderr, "soak t %.0f s: RSS %.1f MB (anonymous %.2f, file %.2f), fds %d\n",
                 samples.back().first, last.rss_mb, last.anon_mb, last.file_mb, last.fds);
    std::this_thread::sleep_for(10s);
  }
  samples.emplace_back(seconds_since(t0), sample_proc(demo.pid));
  stop = true;
  pumper.join();
  double rss_min = 1e9, rss_max = 0;
  int fd_min = 1 << 30, fd_max = 0;
  for (const auto& [t, s] : samples) {
    rss_min = std::min(rss_min, s.rss_mb);
    rss_max = std::max(rss_max, s.rss_mb);
    fd_min = std::min(fd_min, s.fds);
    fd_max = std::max(fd_max, s.fds);
  }
  print_viewers("viewers", summarise(viewers));
  const ProcSample& first = samples.front().second;
  const ProcSample& last = samples.back().second;
  std::printf("soak: anonymous memory first %.2f, last %.2f MB; file-backed first %.2f, last %.2f MB\n",
              first.anon_mb, last.anon_mb, first.file_mb, last.file_mb);
  std::printf("soak %.0f s after 60 s warm-up, %zu samples: RSS first %.1f, last %.1f, min %.1f, "
              "max %.1f MB (spread %.1f %%); fds first %d, last %d, min %d, max %d; CPU %.1f %% of "
              "one core; load average %.1f\n",
              seconds, samples.size(), samples.front().second.rss_mb, samples.back().second.rss_mb,
              rss_min, rss_max, 100.0 * (rss_max - rss_min) / rss_min, samples.front().second.fds,
              samples.back().second.fds, fd_min, fd_max,
              100.0 * (samples.back().second.cpu_s - samples.front().second.cpu_s) / seconds,
              load_average());
  for (auto& v : viewers)
    if (v.fd >= 0) ::close(v.fd);
  stop_demo(demo);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGPIPE, SIG_IGN);
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string exe = (std::filesystem::canonical("/proc/self/exe").parent_path() / ".." / "bin" /
                     "armtrack")
                        .lexically_normal()
                        .string();
  std::string extra;
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] == "--armtrack") {
      exe = args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      --i;
    } else if (args[i] == "--max-viewers" || args[i] == "--client-queue") {
      extra += " " + args[i] + " " + args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
      --i;
    }
  }
  try {
    if (args.size() >= 3 && args[0] == "viewers")
      return run_viewers(exe, std::stoi(args[1]), std::stod(args[2]), extra);
    if (args.size() >= 2 && args[0] == "hostile") return run_hostile(exe, std::stod(args[1]), extra);
    if (args.size() >= 2 && args[0] == "soak")
      return run_soak(exe, std::stod(args[1]), args.size() >= 3 ? std::stoi(args[2]) : 20, extra);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_live_load: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr,
               "usage: bench_live_load viewers N SECONDS | hostile SECONDS | soak SECONDS "
               "[VIEWERS]  [--armtrack PATH] [--max-viewers N] [--client-queue FRAMES]\n");
  return 2;
}
