// A throw-away PostgreSQL server for the store's tests: initdb into a temporary folder and
// pg_ctl start on a free loopback port (as the `postgres` user when the tests run as root),
// one per test process, stopped at exit. Each test gets its own schema (fresh_url()).
// Unavailable (with the reason) where PostgreSQL's server binaries are not installed.
#pragma once

#include <netinet/in.h>
#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "armtrack/store/database.hpp"
#include "testing.hpp"

namespace armtrack::testing {

class PostgresServer {
 public:
  /// The server of this process, started on first use; nullptr (see unavailable_reason()) when
  /// it cannot be started.
  static PostgresServer* get() {
    static std::unique_ptr<PostgresServer> server = start_new(false, reason());
    return server.get();
  }
  /// A server of its own; `durable`: fsync on (a benchmark), else off (tests). nullptr and the
  /// reason in `why` when it cannot be started.
  static std::unique_ptr<PostgresServer> start_new(bool durable, std::string& why) {
    auto s = std::unique_ptr<PostgresServer>(new PostgresServer);
    s->durable_ = durable;
    if (!s->start()) {
      why = s->error_;
      s.reset();
    }
    return s;
  }
  static std::string& reason() {
    static std::string r;
    return r;
  }

  ~PostgresServer() {
    run_command(as_owner("'" + (bin_ / "pg_ctl").string() + "' -D '" + data_.string() +
                         "' -m immediate -w stop"));
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }

  /// A URL whose search_path is a new, empty schema (a fresh database for one test).
  std::string fresh_url() {
    const std::string schema = "t" + std::to_string(++schemas_);
    auto db = store::open_postgres(base_url());
    db->exec("CREATE SCHEMA " + schema);
    return base_url() + "?options=-csearch_path%3D" + schema;
  }
  std::string base_url() const {
    return "postgresql://armtrack@127.0.0.1:" + std::to_string(port_) + "/armtrack";
  }
  /// The server binaries' folder (initdb, pg_ctl, postgres).
  const std::filesystem::path& bin() const { return bin_; }

 private:
  PostgresServer() = default;

  static std::filesystem::path find_bin() {
    std::vector<std::filesystem::path> found;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/usr/lib/postgresql", ec))
      if (std::filesystem::exists(e.path() / "bin" / "initdb")) found.push_back(e.path() / "bin");
    if (found.empty()) return {};
    std::sort(found.begin(), found.end());
    return found.back();
  }

  static int free_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    socklen_t len = sizeof a;
    int port = 0;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
      port = ntohs(a.sin_port);
    ::close(fd);
    return port;
  }

  std::string as_owner(const std::string& cmd) const {
    return ::geteuid() == 0 ? "runuser -u postgres -- " + cmd : cmd;
  }

  bool start() {
    bin_ = find_bin();
    if (bin_.empty()) {
      error_ = "PostgreSQL is not installed (no /usr/lib/postgresql/*/bin/initdb; scripts/setup "
               "installs it)";
      return false;
    }
    std::string tmpl = (std::filesystem::temp_directory_path() / "armtrack-pg-XXXXXX").string();
    root_ = ::mkdtemp(tmpl.data());
    data_ = root_ / "data";
    if (::geteuid() == 0) {
      const passwd* pw = ::getpwnam("postgres");
      if (!pw) {
        error_ = "running as root and there is no 'postgres' user to run the server as";
        return false;
      }
      if (::chown(root_.c_str(), pw->pw_uid, pw->pw_gid) != 0) {
        error_ = "cannot hand " + root_.string() + " to the postgres user";
        return false;
      }
    }
    const auto init = run_command(as_owner("'" + (bin_ / "initdb").string() + "' -D '" +
                                           data_.string() +
                                           "' -U armtrack --auth=trust -E UTF8 --no-sync"));
    if (init.exit_code != 0) {
      error_ = "initdb failed: " + init.output;
      return false;
    }
    for (int attempt = 0; attempt < 3; ++attempt) {
      port_ = free_port();
      // Durability is not what the tests check: fsync off keeps them quick.
      const std::string fast =
          durable_ ? "" : " -c fsync=off -c synchronous_commit=off -c full_page_writes=off";
      const auto r = run_command(as_owner(
          "'" + (bin_ / "pg_ctl").string() + "' -D '" + data_.string() + "' -l '" +
          (root_ / "server.log").string() + "' -w -t 60 -o \"-p " + std::to_string(port_) +
          " -k '" + root_.string() + "' -c listen_addresses=127.0.0.1" + fast + "\" start"));
      if (r.exit_code == 0) {
        const auto c = run_command(as_owner("'" + (bin_ / "createdb").string() + "' -h 127.0.0.1 -p " +
                                            std::to_string(port_) + " -U armtrack armtrack"));
        if (c.exit_code != 0) {
          error_ = "createdb failed: " + c.output;
          return false;
        }
        return true;
      }
      error_ = "pg_ctl start failed: " + r.output;
    }
    return false;
  }

  std::filesystem::path bin_, root_, data_;
  int port_ = 0;
  bool durable_ = false;
  std::atomic<int> schemas_{0};
  std::string error_;
};

}  // namespace armtrack::testing
