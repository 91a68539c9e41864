// bench_store: the session store at scale (issue 14's target: 1000 patients × 100 sessions × 50
// trials) on SQLite and on PostgreSQL — bulk insert rate (one transaction per session, as a
// finished session arrives), the live path's per-trial commit latency, the progress query of one
// patient (p50/p99 over random patients), and the database size per trial. PostgreSQL: a
// durable (fsync on) server this program starts on loopback, or --pg-url. Results:
// bench/README.md.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "armtrack/store/session_store.hpp"
#include "store/postgres_server.hpp"

namespace {

using namespace armtrack;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// CPU time of this thread, s (SQLite's work is in it; PostgreSQL's is in the server).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, p * (v.size() - 1) + 0.5))];
}

/// A session of `patient` as the benchmark stores them.
store::NewSession bench_session(const std::string& patient, const std::string& plan,
                                const std::string& raw_log) {
  store::NewSession ns;
  ns.patient = patient;
  ns.source = "bench";
  ns.plan_json = plan;
  ns.arm_config_json = "{}";
  ns.raw_log = raw_log;
  return ns;
}

/// A plausible trial: the exercise's metrics set, the others NaN (as the engine leaves them).
train::TrialResult synthetic_trial(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  train::TrialResult t;
  t.trial = n;
  t.exercise = static_cast<train::ExerciseKind>(n % train::kExerciseKindCount);
  t.level = 1 + static_cast<int>(u(rng) * 5);
  t.start_s = 20.0 + 6.0 * n;
  t.end_s = t.start_s + 1.0 + 4.0 * u(rng);
  t.success = u(rng) < 0.8;
  t.outcome = t.success ? train::Outcome::kSuccess : train::Outcome::kTimeout;
  t.movement_time_s = t.end_s - t.start_s;
  t.reach_s = 0.6 * t.movement_time_s;
  t.peak_speed_mps = 0.3 + u(rng);
  t.sparc = -1.5 - u(rng);
  t.path_length_ratio = 1.0 + u(rng);
  switch (t.exercise) {
    case train::ExerciseKind::kReach:
      t.endpoint_error_m = 0.02 * u(rng);
      break;
    case train::ExerciseKind::kOpenToWidth:
      t.aperture_error_mm = 10.0 * (u(rng) - 0.5);
      t.aperture_overshoot_mm = 5.0 * u(rng);
      break;
    case train::ExerciseKind::kGraspAndPlace:
      t.grasp_s = 0.5 * u(rng);
      t.transport_s = u(rng);
      t.release_s = 0.3 * u(rng);
      t.endpoint_error_m = 0.03 * u(rng);
      t.drops = u(rng) < 0.1 ? 1 : 0;
      break;
    case train::ExerciseKind::kBlocks:
      t.blocks_moved = std::floor(10 * u(rng));
      t.drops = std::floor(2 * u(rng));
      break;
    case train::ExerciseKind::kRangeOfMotion:
      t.movement = train::RomMovement::kElbowFlexion;
      t.rom_deg = 60 + 60 * u(rng);
      break;
  }
  return t;
}

struct Scale {
  int patients = 1000;
  int sessions = 100;
  int trials = 50;
  int queries = 200;
  int live_trials = 300;
  int durable_sessions = 200;  ///< sessions stored one transaction each (a finished upload)
};

std::uintmax_t sqlite_bytes(const std::string& path) {
  std::uintmax_t total = 0;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::error_code ec;
    const auto n = std::filesystem::file_size(path + suffix, ec);
    if (!ec) total += n;
  }
  return total;
}

void run(const std::string& backend, const std::string& location, const Scale& sc) {
  std::printf("== %s: %d patients x %d sessions x %d trials = %lld trials\n", backend.c_str(),
              sc.patients, sc.sessions, sc.trials,
              static_cast<long long>(sc.patients) * sc.sessions * sc.trials);
  std::fflush(stdout);
  store::SessionStore db(location);
  std::mt19937_64 rng(1);
  const std::string plan = R"({"rest_s":2,"exercises":[{"exercise":"reach","level":1,"repetitions":50}]})";
  std::vector<train::TrialResult> trials(static_cast<std::size_t>(sc.trials));
  long long inserted = 0;
  const auto t0 = Clock::now();
  auto last_report = t0;
  // The bulk import: one transaction per patient (its whole history, as a clinic importing a
  // home system's backlog would); the store's writes join it (nested Transactions).
  for (int p = 0; p < sc.patients; ++p) {
    store::Transaction tx(db.database());
    store::Patient pt;
    char code[16];
    std::snprintf(code, sizeof code, "P%04d", p);
    pt.code = code;
    pt.upper_arm_length_m = 0.3;
    pt.forearm_length_m = 0.27;
    db.add_patient(pt);
    for (int s = 0; s < sc.sessions; ++s) {
      store::NewSession ns =
          bench_session(pt.code, plan, "/var/lib/armtrack/sessions/20260101T000000Z-abcdef.atlog");
      ns.seed = static_cast<std::uint64_t>(s + 1);
      char when[32];
      std::snprintf(when, sizeof when, "2026-%02d-%02dT%02d:00:00Z", 1 + s / 28 % 12, 1 + s % 28,
                    p % 24);
      ns.started_at = when;
      const std::int64_t id = db.begin_session(ns);
      for (int t = 0; t < sc.trials; ++t) trials[static_cast<std::size_t>(t)] = synthetic_trial(t + 1, rng);
      db.add_trials(id, trials);
      db.end_session(id, "complete", 600.0,
                     "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef");
      inserted += sc.trials;
    }
    tx.commit();
    if (seconds_since(last_report) > 30) {
      last_report = Clock::now();
      std::printf("   %d patients, %lld trials, %.0f trials/s\n", p + 1, inserted,
                  inserted / seconds_since(t0));
      std::fflush(stdout);
    }
  }
  const double insert_s = seconds_since(t0);
  std::printf("bulk insert: %lld trials in %.1f s = %.0f trials/s (%.0f sessions/s; one "
              "transaction per patient)\n",
              inserted, insert_s, inserted / insert_s,
              static_cast<double>(sc.patients) * sc.sessions / insert_s);

  // A finished session as it arrives: begin, its trials, end — each store call its own durable
  // transaction, as `armtrack train --patient` writes it.
  {
    const auto d0 = Clock::now();
    for (int s = 0; s < sc.durable_sessions; ++s) {
      const std::int64_t id = db.begin_session(bench_session("P0000", plan, "upload.atlog"));
      for (int t = 0; t < sc.trials; ++t) trials[static_cast<std::size_t>(t)] = synthetic_trial(t + 1, rng);
      db.add_trials(id, trials);
      db.end_session(id, "complete", 600.0, "");
    }
    const double d = seconds_since(d0);
    std::printf("session by session: %d sessions in %.1f s = %.1f ms a session, %.0f trials/s\n",
                sc.durable_sessions, d, 1e3 * d / sc.durable_sessions,
                sc.durable_sessions * sc.trials / d);
  }

  // The live path: one trial, one commit.
  {
    const std::int64_t id = db.begin_session(bench_session("P0000", plan, "live.atlog"));
    std::vector<double> ms;
    for (int t = 0; t < sc.live_trials; ++t) {
      const auto tr = synthetic_trial(t + 1, rng);
      const auto q0 = Clock::now();
      db.add_trial(id, tr);
      ms.push_back(1e3 * seconds_since(q0));
    }
    std::printf("live per-trial commit: p50 %.2f ms, p99 %.2f ms (%d trials)\n", percentile(ms, 0.5),
                percentile(ms, 0.99), sc.live_trials);
  }

  // The progress of one patient: every session × exercise with every metric's mean.
  std::vector<double> ms, cpu_ms;
  std::uniform_int_distribution<int> pick(0, sc.patients - 1);
  std::size_t rows = 0;
  for (int i = 0; i < sc.queries; ++i) {
    char code[16];
    std::snprintf(code, sizeof code, "P%04d", pick(rng));
    const auto q0 = Clock::now();
    const double c0 = thread_cpu_s();
    rows = db.progress(code).size();
    cpu_ms.push_back(1e3 * (thread_cpu_s() - c0));
    ms.push_back(1e3 * seconds_since(q0));
  }
  std::printf("progress query (one patient, %zu rows): p50 %.2f ms, p99 %.2f ms, max %.2f ms (%d "
              "random patients); this thread's CPU p50 %.2f ms, p99 %.2f ms\n",
              rows, percentile(ms, 0.5), percentile(ms, 0.99), *std::max_element(ms.begin(), ms.end()),
              sc.queries, percentile(cpu_ms, 0.5), percentile(cpu_ms, 0.99));

  std::uintmax_t bytes = 0;
  if (db.database().dialect() == store::Dialect::kSqlite) {
    db.database().execute_script("PRAGMA wal_checkpoint(TRUNCATE)");
    bytes = sqlite_bytes(location);
  } else {
    // The store's tables with their indexes and TOAST (not the empty database's catalogue).
    bytes = static_cast<std::uintmax_t>(
        db.database()
            .query("SELECT SUM(pg_total_relation_size(c.oid)) FROM pg_class c JOIN pg_namespace n "
                   "ON n.oid = c.relnamespace WHERE n.nspname = current_schema() AND c.relkind = 'r'")[0]
            .integer(0));
  }
  std::printf("size: %.1f MB = %.0f bytes per trial (with sessions, patients, indexes)\n",
              bytes / 1e6, static_cast<double>(bytes) / std::max<long long>(1, inserted));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"bench_store: session store insert rate, progress-query latency and size"};
  Scale sc;
  std::string backends = "sqlite,postgres";
  std::string dir = std::filesystem::temp_directory_path().string();
  std::string pg_url;
  cli.add_option("--patients", sc.patients)->capture_default_str();
  cli.add_option("--sessions", sc.sessions, "per patient")->capture_default_str();
  cli.add_option("--trials", sc.trials, "per session")->capture_default_str();
  cli.add_option("--queries", sc.queries, "progress queries timed")->capture_default_str();
  cli.add_option("--durable-sessions", sc.durable_sessions,
                 "sessions stored one store call (transaction) at a time")
      ->capture_default_str();
  cli.add_option("--backends", backends, "sqlite, postgres or both")->capture_default_str();
  cli.add_option("--dir", dir, "Folder of the SQLite file")->capture_default_str();
  cli.add_option("--pg-url", pg_url, "An existing PostgreSQL database (default: start one)");
  CLI11_PARSE(cli, argc, argv);
  try {
    if (backends.find("sqlite") != std::string::npos) {
      const std::string path = (std::filesystem::path(dir) / "bench_store.db").string();
      for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
      run("SQLite", path, sc);
      for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
    }
    if (backends.find("postgres") != std::string::npos) {
      std::unique_ptr<testing::PostgresServer> server;
      if (pg_url.empty()) {
        std::string why;
        server = testing::PostgresServer::start_new(/*durable=*/true, why);
        if (!server) {
          std::printf("PostgreSQL skipped: %s\n", why.c_str());
          return 0;
        }
        pg_url = server->fresh_url();
      }
      run("PostgreSQL", pg_url, sc);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_store: %s\n", e.what());
    return 1;
  }
  return 0;
}
