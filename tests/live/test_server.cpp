// live::Server: static files, the token and Origin checks, hostile requests, the stream with
// per-client decimation, and a client that stops reading.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "armtrack/core/error.hpp"
#include "armtrack/live/security.hpp"
#include "armtrack/live/server.hpp"
#include "armtrack/live/ws_client.hpp"
#include "testing.hpp"

namespace armtrack::live {
namespace {

using namespace std::chrono_literals;

constexpr const char* kToken = "0123456789abcdef0123456789abcdef";

/// A TCP connection from `source` (any 127.x.y.z: all of 127/8 is loopback) that sends nothing.
int idle_connection(const char* source, std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in src{};
  src.sin_family = AF_INET;
  ::inet_pton(AF_INET, source, &src.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src) != 0) return -1;
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  dst.sin_port = htons(port);
  ::inet_pton(AF_INET, "127.0.0.1", &dst.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&dst), sizeof dst) != 0) return -1;
  return fd;
}

/// True when the server has closed `fd` (end of stream or reset) within `timeout`.
bool closed_by_server(int fd, std::chrono::milliseconds timeout) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
  char c;
  return ::read(fd, &c, 1) <= 0;
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_.path() / "web");
    std::ofstream(dir_.path() / "web" / "index.html") << "<!doctype html><title>viewer</title>";
    std::ofstream(dir_.path() / "secret.txt") << "outside the web root";
  }
  ServerConfig config() {
    ServerConfig c;
    c.port = 0;
    c.web_root = dir_.path() / "web";
    c.node_modules = testing::source_dir() / "node_modules";
    c.token = kToken;
    c.request_timeout = 400ms;
    c.auth_timeout = 400ms;
    c.log = [this](const std::string& line) {
      std::lock_guard lock(log_mutex_);
      log_ += line + "\n";
    };
    return c;
  }
  std::string get(Server& s, const std::string& target, const std::string& extra = "") {
    return raw_http_exchange(
        "127.0.0.1", s.port(),
        "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra + "Connection: close\r\n\r\n",
        3000ms);
  }
  std::string log() {
    std::lock_guard lock(log_mutex_);
    return log_;
  }
  WsClientOptions ws_options(const Server& s) {
    WsClientOptions o;
    o.port = s.port();
    o.token = kToken;
    return o;
  }

  testing::TempDir dir_;
  std::mutex log_mutex_;
  std::string log_;
};

TEST_F(ServerTest, RefusesRequestsWithoutTheToken) {
  Server s(config());
  EXPECT_EQ(http_status(get(s, "/")), 401);
  EXPECT_EQ(http_status(get(s, "/?token=wrong")), 401);
  EXPECT_EQ(http_status(get(s, "/index.html", "Authorization: Bearer nope\r\n")), 401);
  EXPECT_NE(log().find("refused GET"), std::string::npos);
  EXPECT_EQ(log().find(kToken), std::string::npos) << "the token must never be logged";
}

TEST_F(ServerTest, ServesTheViewerWithTokenAndSetsTheCookie) {
  Server s(config());
  const std::string r = get(s, std::string("/?token=") + kToken);
  EXPECT_EQ(http_status(r), 200);
  EXPECT_NE(r.find("<title>viewer</title>"), std::string::npos);
  EXPECT_NE(r.find("Set-Cookie: armtrack_token="), std::string::npos);
  EXPECT_NE(r.find("HttpOnly"), std::string::npos);
  const std::string c =
      get(s, "/index.html", std::string("Cookie: x=1; armtrack_token=") + kToken + "\r\n");
  EXPECT_EQ(http_status(c), 200);
  const std::string three = get(s, "/vendor/three/build/three.module.js",
                                std::string("Cookie: armtrack_token=") + kToken + "\r\n");
  EXPECT_EQ(http_status(three), 200);
  EXPECT_NE(three.find("text/javascript"), std::string::npos);
}

TEST_F(ServerTest, RefusesPathTraversal) {
  Server s(config());
  const std::string auth = std::string("Authorization: Bearer ") + kToken + "\r\n";
  for (const char* target :
       {"/../secret.txt", "/%2e%2e/secret.txt", "/vendor/three/../../../etc/passwd",
        "/..%2fsecret.txt", "/a/./b", "//etc/passwd", "/%00", "/x\\..\\y", "/%zz"}) {
    const int status = http_status(get(s, target, auth));
    EXPECT_TRUE(status == 400 || status == 404) << target << " → " << status;
  }
  EXPECT_EQ(http_status(get(s, "/nonexistent.js", auth)), 404);
  EXPECT_EQ(http_status(get(s, "/vendor/three/package.json", auth)), 200);
}

TEST_F(ServerTest, SurvivesMalformedHugeAndIdleClients) {
  Server s(config());
  EXPECT_EQ(http_status(raw_http_exchange("127.0.0.1", s.port(), "NONSENSE\r\n\r\n", 3000ms)), 400);
  const std::string huge =
      "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'a') + "\r\n\r\n";
  EXPECT_EQ(http_status(raw_http_exchange("127.0.0.1", s.port(), huge, 3000ms)), 431);
  // A slowloris client sends half a request and waits: the server closes it, answering nothing.
  const std::string partial =
      raw_http_exchange("127.0.0.1", s.port(), "GET / HTTP/1.1\r\nHost: x\r\n", 3000ms);
  EXPECT_TRUE(partial.empty()) << partial;
  std::this_thread::sleep_for(50ms);
  EXPECT_NE(log().find("no complete request"), std::string::npos) << log();
  EXPECT_NE(log().find("bad request"), std::string::npos) << log();
  // Still serving.
  EXPECT_EQ(http_status(get(s, std::string("/?token=") + kToken)), 200);
}

TEST_F(ServerTest, WebSocketNeedsTokenAndOwnOrigin) {
  Server s(config());
  WsClientOptions o = ws_options(s);
  o.token.clear();
  try {
    WsClient c(o);
    FAIL() << "handshake without token accepted";
  } catch (const HandshakeRefused& e) {
    EXPECT_EQ(e.status, 401) << e.what();
  }
  o = ws_options(s);
  o.origin = "http://evil.example";
  try {
    WsClient c(o);
    FAIL() << "foreign origin accepted";
  } catch (const HandshakeRefused& e) {
    EXPECT_EQ(e.status, 403) << e.what();
  }
  o.origin = "http://127.0.0.1:" + std::to_string(s.port());
  WsClient ok(o);  // same origin (the Host header the client sends)
  ok.close();
}

TEST_F(ServerTest, StreamsHelloThenMessagesDecimatedPerClient) {
  ServerConfig cfg = config();
  cfg.client_queue_frames = 64;  // the burst below must not overflow the queue
  Server s(cfg);
  s.set_hello(R"({"type":"hello"})");
  WsClient every(ws_options(s));
  WsClientOptions o2 = ws_options(s);
  o2.target = "/stream?decimate=3";
  WsClient third(o2);
  EXPECT_EQ(every.read(2000ms).value_or(""), R"({"type":"hello"})");
  EXPECT_EQ(third.read(2000ms).value_or(""), R"({"type":"hello"})");
  while (s.stats().clients < 2) std::this_thread::sleep_for(5ms);
  for (int i = 0; i < 30; ++i) {
    s.publish(std::make_shared<const std::string>(std::to_string(i)), i,
              std::chrono::steady_clock::now());
  }
  for (int i = 0; i < 30; ++i) EXPECT_EQ(every.read(2000ms).value_or("timeout"), std::to_string(i));
  for (int i = 0; i < 30; i += 3) {
    EXPECT_EQ(third.read(2000ms).value_or("timeout"), std::to_string(i));
  }
  EXPECT_EQ(s.stats().write_latency_us.size(), 40u);
}

TEST_F(ServerTest, StreamIsReadOnly) {
  Server s(config());
  WsClient c(ws_options(s));
  c.send(R"({"type":"calibrate"})");
  const std::string reply = c.read(2000ms).value_or("");
  EXPECT_NE(reply.find("\"error\""), std::string::npos) << reply;
  c.send("not json at all");
  EXPECT_NE(c.read(2000ms).value_or("").find("\"error\""), std::string::npos);
  c.send(R"({"type":"subscribe","decimate":2})");
  std::this_thread::sleep_for(100ms);
  for (int i = 0; i < 4; ++i) s.publish(std::make_shared<const std::string>(std::to_string(i)), i);
  EXPECT_EQ(c.read(2000ms).value_or(""), "0");
  EXPECT_EQ(c.read(2000ms).value_or(""), "2");
}

// A viewer that stops reading loses frames; the one that reads gets every one, in order.
TEST_F(ServerTest, StalledViewerDoesNotDelayTheOthers) {
  ServerConfig cfg = config();
  cfg.client_queue_frames = 64;  // slack for a descheduled reader thread
  Server s(cfg);
  WsClient stalled(ws_options(s));
  WsClient reader(ws_options(s));
  while (s.stats().clients < 2) std::this_thread::sleep_for(5ms);
  constexpr int kMessages = 400;
  std::atomic<int> received{0};
  std::atomic<bool> in_order{true};
  std::thread t([&] {
    for (int i = 0; i < kMessages; ++i) {
      auto m = reader.read(5000ms);
      if (!m) break;
      if (m->substr(0, m->find(' ')) != std::to_string(i)) in_order = false;
      ++received;
    }
  });
  const std::string payload(64 * 1024, 'x');  // 400 × 64 KiB fills any socket buffer
  for (int i = 0; i < kMessages; ++i) {
    s.publish(std::make_shared<const std::string>(std::to_string(i) + " " + payload), i);
    std::this_thread::sleep_for(1ms);
  }
  t.join();
  EXPECT_EQ(received.load(), kMessages);
  EXPECT_TRUE(in_order.load());
  EXPECT_GT(s.stats().messages_dropped, 0u) << "the stalled viewer should have lost frames";
}

// /api/: token always; PUT/POST from a browser only from the own origin and as JSON; other
// methods refused; the handler's answer (and its exceptions) as JSON; bodies over 16 KiB refused.
TEST_F(ServerTest, ApiRequestsAreCheckedBeforeTheHandler) {
  ServerConfig cfg = config();
  std::atomic<int> calls{0};
  std::string last_body;
  cfg.api = [&](const ApiRequest& r) -> ApiResponse {
    ++calls;
    last_body = r.body;
    if (r.path == "/api/throw") throw std::runtime_error("boom");
    return {r.method == "GET" ? 200 : 201, "{\"method\":\"" + r.method + "\"}"};
  };
  Server s(cfg);
  const std::string host = "127.0.0.1:" + std::to_string(s.port());
  auto request = [&](const std::string& method, const std::string& target,
                     const std::string& headers, const std::string& body = "") {
    return raw_http_exchange("127.0.0.1", s.port(),
                             method + " " + target + " HTTP/1.1\r\nHost: " + host + "\r\n" +
                                 headers + "Content-Length: " + std::to_string(body.size()) +
                                 "\r\nConnection: close\r\n\r\n" + body,
                             3000ms);
  };
  const std::string auth = std::string("Authorization: Bearer ") + kToken + "\r\n";
  const std::string json = "Content-Type: application/json\r\n";
  EXPECT_EQ(http_status(request("GET", "/api/trials", "")), 401);
  EXPECT_EQ(http_status(request("POST", "/api/control", json, "{}")), 401);
  EXPECT_EQ(calls.load(), 0);
  const std::string got = request("GET", "/api/trials", auth);
  EXPECT_EQ(http_status(got), 200);
  EXPECT_NE(got.find("Content-Type: application/json"), std::string::npos) << got;
  EXPECT_NE(got.find("{\"method\":\"GET\"}"), std::string::npos) << got;
  EXPECT_EQ(http_status(request("POST", "/api/control", auth + json, R"({"a":1})")), 201);
  EXPECT_EQ(last_body, R"({"a":1})");
  EXPECT_EQ(http_status(request("PUT", "/api/plan",
                                auth + "Content-Type: Application/JSON; charset=utf-8\r\n", "{}")),
            201);
  EXPECT_EQ(http_status(request("POST", "/api/control",
                                auth + json + "Origin: http://" + host + "\r\n", "{}")),
            201);
  const int before = calls.load();
  // A page of another site, a form post (no JSON type), odd methods: the handler never runs.
  EXPECT_EQ(http_status(request("POST", "/api/control",
                                auth + json + "Origin: http://evil.example\r\n", "{}")),
            403);
  EXPECT_EQ(http_status(request("POST", "/api/control",
                                auth + "Content-Type: application/x-www-form-urlencoded\r\n",
                                "action=start")),
            415);
  EXPECT_EQ(http_status(request("POST", "/api/control", auth, "{}")), 415);
  EXPECT_EQ(http_status(request("DELETE", "/api/plan", auth)), 405);
  EXPECT_EQ(http_status(request("PATCH", "/api/plan", auth + json, "{}")), 405);
  EXPECT_EQ(http_status(request("POST", "/index.html", auth + json, "{}")), 405);
  const std::string big(20 * 1024, ' ');
  const int too_big = http_status(request("PUT", "/api/plan", auth + json, big));
  EXPECT_TRUE(too_big == 431 || too_big == 413) << too_big;
  EXPECT_EQ(calls.load(), before);
  const std::string failed = request("GET", "/api/throw", auth);
  EXPECT_EQ(http_status(failed), 500);
  EXPECT_NE(failed.find("{\"error\":\"internal error\"}"), std::string::npos) << failed;
  EXPECT_EQ(log().find(kToken), std::string::npos) << "the token must never be logged";
  // Without a handler: 404.
  Server plain(config());
  EXPECT_EQ(
      http_status(raw_http_exchange(
          "127.0.0.1", plain.port(),
          "GET /api/trials HTTP/1.1\r\nHost: x\r\n" + auth + "Connection: close\r\n\r\n", 3000ms)),
      404);
}

// Tokens other than the session's go through ServerConfig::authenticate; the handler sees the
// principal, and only a recognised token is ever set as the cookie.
TEST_F(ServerTest, OtherTokensAuthenticateAsTheirPrincipal) {
  ServerConfig cfg = config();
  cfg.token_principal = {Role::patient, "session", "P01"};
  const std::string therapist = "feedfacefeedfacefeedfacefeedface";
  std::atomic<int> lookups{0};
  cfg.authenticate = [&](std::string_view t) -> std::optional<Principal> {
    ++lookups;
    if (t == therapist) return Principal{Role::therapist, "dr-a", ""};
    return std::nullopt;
  };
  cfg.api = [](const ApiRequest& r) -> ApiResponse {
    return {200, "{\"role\":\"" + std::string(role_name(r.principal.role)) + "\",\"label\":\"" +
                     r.principal.label + "\",\"patient\":\"" + r.principal.patient_code +
                     "\",\"target\":\"" + r.target + "\"}"};
  };
  Server s(cfg);
  const std::string mine = get(s, "/api/who?x=1", std::string("Authorization: Bearer ") + kToken + "\r\n");
  EXPECT_NE(mine.find(R"({"role":"patient","label":"session","patient":"P01","target":"/api/who?x=1"})"),
            std::string::npos)
      << mine;
  EXPECT_EQ(lookups.load(), 0) << "the session's own token needs no lookup";
  const std::string theirs = get(s, "/api/who", "Authorization: Bearer " + therapist + "\r\n");
  EXPECT_NE(theirs.find(R"("role":"therapist","label":"dr-a")"), std::string::npos) << theirs;
  EXPECT_EQ(http_status(get(s, "/api/who?token=" + std::string(32, 'a'))), 401);
  const std::string page = get(s, "/?token=" + therapist);
  EXPECT_EQ(http_status(page), 200);
  EXPECT_NE(page.find("Set-Cookie: armtrack_token=" + therapist), std::string::npos) << page;
  EXPECT_EQ(log().find(therapist), std::string::npos) << "a token must never be logged";
}

// ServerConfig::path_roles: a role-gated path answers 401 without a token, 403 to a lesser role
// (HTML for a page, JSON under /api/), the file to the role; other paths are not affected.
TEST_F(ServerTest, RoleGatedPathsNeedTheirRole) {
  std::ofstream(dir_.path() / "web" / "dashboard.html") << "<!doctype html><title>dash</title>";
  std::ofstream(dir_.path() / "web" / "dashboard.js") << "export {};";
  ServerConfig cfg = config();
  cfg.token_principal = {Role::patient, "session", "P01"};
  const std::string therapist = "feedfacefeedfacefeedfacefeedface";
  const std::string admin = "adadadadadadadadadadadadadadadad";
  cfg.authenticate = [&](std::string_view t) -> std::optional<Principal> {
    if (t == therapist) return Principal{Role::therapist, "dr-a", ""};
    if (t == admin) return Principal{Role::admin, "adm", ""};
    return std::nullopt;
  };
  cfg.path_roles = {{"/dashboard", Role::therapist}, {"/api/admin/", Role::admin}};
  cfg.api = [](const ApiRequest&) -> ApiResponse { return {200, "{\"ok\":true}"}; };
  Server s(cfg);
  const auto bearer = [](const std::string& t) { return "Authorization: Bearer " + t + "\r\n"; };
  EXPECT_EQ(http_status(get(s, "/dashboard.html")), 401);
  const std::string page = get(s, "/dashboard.html", bearer(kToken));
  EXPECT_EQ(http_status(page), 403);
  EXPECT_NE(page.find("text/html"), std::string::npos) << page;
  EXPECT_NE(page.find("This page is for therapists"), std::string::npos) << page;
  EXPECT_EQ(http_status(get(s, "/dashboard.js?token=" + std::string(kToken))), 403);
  EXPECT_EQ(http_status(get(s, "/index.html", bearer(kToken))), 200);  // the patient's own page
  const std::string ok = get(s, "/dashboard.html?token=" + therapist);
  EXPECT_EQ(http_status(ok), 200);
  EXPECT_NE(ok.find("<title>dash</title>"), std::string::npos);
  EXPECT_NE(ok.find("Set-Cookie: armtrack_token=" + therapist), std::string::npos) << ok;
  EXPECT_EQ(http_status(get(s, "/dashboard.js", "Cookie: armtrack_token=" + therapist + "\r\n")),
            200);
  // The strictest matching prefix counts; the API answers JSON.
  const std::string api = get(s, "/api/admin/tokens", bearer(therapist));
  EXPECT_EQ(http_status(api), 403);
  EXPECT_NE(api.find(R"({"error":"/api/admin/tokens needs an admin token)"), std::string::npos)
      << api;
  EXPECT_EQ(http_status(get(s, "/api/admin/tokens", bearer(admin))), 200);
  EXPECT_EQ(http_status(get(s, "/dashboard.html", bearer(admin))), 200);
  EXPECT_EQ(http_status(get(s, "/api/other", bearer(kToken))), 200);
  EXPECT_NE(log().find("/dashboard.html needs a therapist token"), std::string::npos) << log();
}

// An ApiBodyRule widens the body limit and sets the content type of its part of /api/ only,
// and only for a request whose header carries a recognised token; elsewhere 16 KiB of JSON.
TEST_F(ServerTest, BodyRulesAllowLargerBinaryBodiesOnTheirPathOnly) {
  ServerConfig cfg = config();
  cfg.api_bodies = {{"PUT", "/api/blob/", "application/octet-stream", 1u << 20}};
  cfg.api = [](const ApiRequest& r) -> ApiResponse {
    return {200, "{\"bytes\":" + std::to_string(r.body.size()) + "}"};
  };
  Server s(cfg);
  // A refused request is answered after its header: send the whole body only where it is taken.
  const auto put = [&](const std::string& path, const std::string& type, std::size_t n,
                       const std::string& token, bool whole = false) {
    return raw_http_exchange("127.0.0.1", s.port(),
                             "PUT " + path + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                                 token + "\r\nContent-Type: " + type + "\r\nContent-Length: " +
                                 std::to_string(n) + "\r\nConnection: close\r\n\r\n" +
                                 std::string(whole ? n : std::min<std::size_t>(n, 100), '\x01'),
                             5000ms);
  };
  const std::string big = put("/api/blob/x", "application/octet-stream", 500000, kToken, true);
  EXPECT_EQ(http_status(big), 200) << big;
  EXPECT_NE(big.find("{\"bytes\":500000}"), std::string::npos);
  EXPECT_EQ(http_status(put("/api/blob/x", "application/octet-stream", 2u << 20, kToken)), 431);
  EXPECT_EQ(http_status(put("/api/blob/x", "application/json", 100, kToken)), 415)
      << "the rule's type only";
  EXPECT_EQ(http_status(put("/api/plan", "application/octet-stream", 100, kToken)), 415);
  EXPECT_EQ(http_status(put("/api/plan", "application/json", 20000, kToken)), 431)
      << "other routes keep the 16 KiB limit";
  EXPECT_EQ(http_status(put("/api/blob/x", "application/octet-stream", 500000,
                            std::string(32, 'b'))),
            431)
      << "no large body before the token is known";
}

// Events reach every viewer whatever its decimation, are never dropped for a lagging viewer, and
// the retained one is sent to a viewer that connects later, right after the hello.
TEST_F(ServerTest, EventsAreNotDecimatedAndRetainedOnesGreetNewViewers) {
  ServerConfig cfg = config();
  cfg.client_queue_frames = 4;
  Server s(cfg);
  s.set_hello("hello");
  WsClientOptions o = ws_options(s);
  o.target = "/stream?decimate=5";
  WsClient c(o);
  EXPECT_EQ(c.read(2000ms).value_or(""), "hello");
  while (s.stats().clients < 1) std::this_thread::sleep_for(5ms);
  s.publish(std::make_shared<const std::string>("pose 0"), 0);
  s.publish_event(std::make_shared<const std::string>("event a"));
  s.publish(std::make_shared<const std::string>("pose 1"), 1);  // decimated away
  s.publish_event(std::make_shared<const std::string>("geometry 1"), "geometry");
  s.publish_event(std::make_shared<const std::string>("geometry 2"), "geometry");
  // With a queue of 4, "pose 0" may be dropped when the hello is still on the wire (the viewer
  // lags by one message); the events never are, and "pose 1" never comes (decimated).
  std::vector<std::string> got;
  while (got.size() < 4) {
    const auto m = c.read(got.size() < 3 ? 2000ms : 300ms);
    if (!m) break;
    got.push_back(*m);
  }
  if (!got.empty() && got.front() == "pose 0") got.erase(got.begin());
  EXPECT_EQ(got, (std::vector<std::string>{"event a", "geometry 1", "geometry 2"}));
  WsClient late(ws_options(s));
  EXPECT_EQ(late.read(2000ms).value_or(""), "hello");
  EXPECT_EQ(late.read(2000ms).value_or(""), "geometry 2");  // the latest of its key only
}

TEST_F(ServerTest, APortInUseIsAListenError) {
  Server first(config());
  ServerConfig cfg = config();
  cfg.port = first.port();
  EXPECT_THROW(Server second(cfg), ListenError);
}

TEST_F(ServerTest, ServesWssWithAGivenCertificate) {
  const auto key = dir_.path() / "key.pem";
  const auto cert = dir_.path() / "cert.pem";
  const std::string cmd =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
      "-keyout '" +
      key.string() + "' -out '" + cert.string() + "' >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "openssl CLI missing";
  ServerConfig cfg = config();
  cfg.tls_cert = cert;
  cfg.tls_key = key;
  Server s(cfg);
  EXPECT_TRUE(s.tls());
  s.set_hello("hello over TLS");
  WsClientOptions o = ws_options(s);
  o.tls = true;
  o.ca_file = cert;  // the self-signed certificate is its own CA
  WsClient c(o);
  EXPECT_EQ(c.read(3000ms).value_or(""), "hello over TLS");
  // Plain HTTP to the TLS port gets no page.
  EXPECT_EQ(http_status(get(s, std::string("/?token=") + kToken)), 0);
  c.close();
  cfg.tls_key = dir_.path() / "missing.pem";
  EXPECT_THROW(Server bad(cfg), InputError);
}

// Slowloris before the token: one address may hold only a few connections that have not
// shown it, and only for auth_timeout; a viewer from another address is unaffected.
TEST_F(ServerTest, IdleConnectionsWithoutTokenAreLimitedPerAddressAndTimedOut) {
  ServerConfig cfg = config();
  cfg.max_pending_per_address = 4;
  cfg.auth_timeout = 2000ms;
  Server s(cfg);
  std::vector<int> idle;
  for (int i = 0; i < 10; ++i) idle.push_back(idle_connection("127.0.0.2", s.port()));
  int refused = 0;
  for (int fd : idle) refused += closed_by_server(fd, 200ms) ? 1 : 0;
  EXPECT_EQ(refused, 6);
  EXPECT_EQ(s.stats().connections_refused, 6u);
  WsClient viewer(ws_options(s));  // from 127.0.0.1
  while (s.stats().clients < 1) std::this_thread::sleep_for(5ms);
  int timed_out = 0;
  for (int fd : idle) timed_out += closed_by_server(fd, 2500ms) ? 1 : 0;
  EXPECT_EQ(timed_out, 10) << "the 4 admitted idle ones are closed after auth_timeout";
  // Beast closes the socket at the timeout before the handler that logs it runs.
  for (int i = 0; i < 200 && log().find("no complete request within") == std::string::npos; ++i)
    std::this_thread::sleep_for(10ms);
  EXPECT_NE(log().find("no complete request within 2000 ms"), std::string::npos) << log();
  for (int fd : idle) ::close(fd);
  s.publish(std::make_shared<const std::string>("after"), 0);
  EXPECT_EQ(viewer.read(2000ms).value_or(""), "after");
}

// Idle connections from many addresses: the oldest unauthenticated one makes room, so a
// legitimate viewer always gets in.
TEST_F(ServerTest, ManyAddressesCannotLockViewersOut) {
  ServerConfig cfg = config();
  cfg.max_pending = 8;
  cfg.auth_timeout = 10s;
  Server s(cfg);
  std::vector<int> idle;
  for (int i = 0; i < 40; ++i) {
    const std::string src = "127.0.1." + std::to_string(i + 1);
    idle.push_back(idle_connection(src.c_str(), s.port()));
  }
  std::this_thread::sleep_for(100ms);
  s.set_hello("hello");
  WsClient viewer(ws_options(s));
  EXPECT_EQ(viewer.read(2000ms).value_or(""), "hello");
  EXPECT_GE(s.stats().pending_evicted, 32u);
  for (int fd : idle) ::close(fd);
}

TEST_F(ServerTest, TwoHundredViewersAtOnceAreAllAdmitted) {
  ServerConfig cfg = config();
  EXPECT_GE(cfg.max_viewers, 200u);
  Server s(cfg);
  s.set_hello("hello");
  std::vector<std::unique_ptr<WsClient>> viewers;
  for (int i = 0; i < 200; ++i) viewers.push_back(std::make_unique<WsClient>(ws_options(s)));
  for (auto& v : viewers) ASSERT_EQ(v->read(3000ms).value_or(""), "hello");
  while (s.stats().clients < 200) std::this_thread::sleep_for(5ms);
  for (int i = 0; i < 5; ++i) s.publish(std::make_shared<const std::string>(std::to_string(i)), i);
  for (auto& v : viewers) {
    for (int i = 0; i < 5; ++i) ASSERT_EQ(v->read(3000ms).value_or("timeout"), std::to_string(i));
  }
}

TEST_F(ServerTest, ViewersOverTheCapGet503) {
  ServerConfig cfg = config();
  cfg.max_viewers = 3;
  Server s(cfg);
  std::vector<std::unique_ptr<WsClient>> viewers;
  for (int i = 0; i < 3; ++i) viewers.push_back(std::make_unique<WsClient>(ws_options(s)));
  try {
    WsClient fourth(ws_options(s));
    FAIL() << "a fourth viewer was admitted";
  } catch (const HandshakeRefused& e) {
    EXPECT_EQ(e.status, 503) << e.what();
  }
  viewers.pop_back();
  std::this_thread::sleep_for(100ms);
  WsClient again(ws_options(s));  // room again
}

TEST_F(ServerTest, DecimateOutsideOneToThousandIsRefused) {
  Server s(config());
  for (const char* bad : {"0", "1001", "-1", "abc", "5x", "", "99999999999"}) {
    WsClientOptions o = ws_options(s);
    o.target = std::string("/stream?decimate=") + bad;
    try {
      WsClient c(o);
      FAIL() << "decimate=" << bad << " accepted";
    } catch (const HandshakeRefused& e) {
      EXPECT_EQ(e.status, 400) << bad << ": " << e.what();
    }
  }
  WsClientOptions o = ws_options(s);
  o.target = "/stream?decimate=1000";
  WsClient ok(o);
}

// The Origin allow-list comes from the configuration: a request cannot vouch for itself with a
// matching Host header.
TEST_F(ServerTest, OriginAllowListIgnoresTheHostHeader) {
  ServerConfig cfg = config();
  cfg.allowed_origins = {"https://arm.example.org"};
  Server s(cfg);
  auto upgrade = [&](const std::string& host, const std::string& origin) {
    return http_status(raw_http_exchange(
        "127.0.0.1", s.port(),
        "GET /stream HTTP/1.1\r\nHost: " + host +
            "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: "
            "dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\nOrigin: " +
            origin + "\r\nAuthorization: Bearer " + kToken + "\r\n\r\n",
        300ms));
  };
  const std::string port = std::to_string(s.port());
  EXPECT_EQ(upgrade("evil.example", "http://evil.example"), 403);
  EXPECT_EQ(upgrade("evil.example:" + port, "http://evil.example:" + port), 403);
  EXPECT_EQ(upgrade("x", "null"), 403);
  EXPECT_EQ(upgrade("x", "http://127.0.0.1:" + port), 101);
  EXPECT_EQ(upgrade("x", "http://localhost:" + port), 101);
  EXPECT_EQ(upgrade("x", "http://LOCALHOST:" + port), 101);
  EXPECT_EQ(upgrade("x", "https://arm.example.org"), 101);
  EXPECT_EQ(upgrade("x", "http://127.0.0.1:1"), 403) << "another port is another origin";
}

TEST(DefaultAllowedOrigins, LoopbackListenAddressAndDefaultPorts) {
  const auto o = default_allowed_origins("127.0.0.1", 8080, false);
  EXPECT_TRUE(origin_in("http://127.0.0.1:8080", o));
  EXPECT_TRUE(origin_in("http://localhost:8080", o));
  EXPECT_TRUE(origin_in("http://[::1]:8080", o));
  EXPECT_FALSE(origin_in("https://127.0.0.1:8080", o));
  EXPECT_FALSE(origin_in("http://192.168.1.5:8080", o));
  const auto lan = default_allowed_origins("192.168.1.5", 443, true);
  EXPECT_TRUE(origin_in("https://192.168.1.5", lan));
  EXPECT_TRUE(origin_in("https://192.168.1.5:443", lan));
  // A wildcard address: every interface of this machine, loopback among them.
  EXPECT_TRUE(origin_in("http://127.0.0.1:80", default_allowed_origins("0.0.0.0", 80, false)));
}

// A URL with %0a and ESC cannot forge or colour a log line; a flood of bad requests costs a
// bounded number of lines; a path of binary bytes in an API error is escaped (it used to abort
// the server: invalid UTF-8 in the JSON error).
TEST_F(ServerTest, LogLinesAreEscapedAndRateLimited) {
  ServerConfig cfg = config();
  cfg.log_lines_per_second = 5;
  Server s(cfg);
  const std::string r = get(s, std::string("/%0aarmtrack:%20forged%1b[31m%ff?token=") + kToken);
  EXPECT_EQ(http_status(r), 404);
  std::this_thread::sleep_for(50ms);
  std::string l = log();
  EXPECT_EQ(l.find('\x1b'), std::string::npos) << l;
  EXPECT_EQ(l.find("\narmtrack: forged"), std::string::npos) << l;
  EXPECT_NE(l.find("not found: /\\x0aarmtrack: forged\\x1b[31m\\xff"), std::string::npos) << l;
  const std::string api = raw_http_exchange(
      "127.0.0.1", s.port(),
      std::string("DELETE /api/%ff%1b%0a HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer ") +
          kToken + "\r\nConnection: close\r\n\r\n",
      2000ms);
  EXPECT_EQ(http_status(api), 405) << api;
  EXPECT_NE(api.find("\\\\xff"), std::string::npos) << api;  // JSON-escaped backslash
  for (int i = 0; i < 300; ++i) get(s, "/?token=wrong");
  std::this_thread::sleep_for(300ms);
  get(s, "/?token=wrong");
  l = log();
  const auto lines = std::count(l.begin(), l.end(), '\n');
  EXPECT_LT(lines, 150) << "300 refusals must not cost 300 lines";
  EXPECT_NE(l.find("log lines suppressed"), std::string::npos) << l;
  EXPECT_GT(s.stats().log_lines_suppressed, 100u);
  EXPECT_EQ(http_status(get(s, std::string("/?token=") + kToken)), 200);
}

TEST(Printable, EscapesControlBytesAndInvalidUtf8KeepsText) {
  EXPECT_EQ(printable("plain /path?x=1"), "plain /path?x=1");
  EXPECT_EQ(printable("a\nb\rc\x1b[0m\x7f"), "a\\x0ab\\x0dc\\x1b[0m\\x7f");
  EXPECT_EQ(printable("back\\slash"), "back\\\\slash");
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x80\x94"), "caf\xc3\xa9 \xe2\x80\x94");  // é —
  EXPECT_EQ(printable("\xff\xc3"), "\\xff\\xc3");
  EXPECT_EQ(printable("\xc2\x85"), "\\xc2\\x85");  // U+0085 NEL, a C1 control
  EXPECT_EQ(printable(std::string(300, 'a'), 10), "aaaaaaaaaa...(300 bytes)");
}

TEST(ParseDecimate, OnlyDecimalOneToThousand) {
  EXPECT_EQ(parse_decimate("1").value_or(0), 1u);
  EXPECT_EQ(parse_decimate("1000").value_or(0), 1000u);
  for (const char* bad : {"0", "1001", "-3", "+3", " 3", "3 ", "0x10", "", "1e2"})
    EXPECT_FALSE(parse_decimate(bad)) << bad;
}

}  // namespace
}  // namespace armtrack::live
