// The session store on both backends — the same typed suite against SQLite (a temporary file)
// and PostgreSQL (a server this binary starts on loopback, postgres_server.hpp): patients,
// sessions, every trial field, batches, rebuild's replace, controls, notes, progress, and the
// schema migrations (applied once, atomic, a newer database refused).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <thread>

#include "armtrack/core/error.hpp"
#include "armtrack/store/schema.hpp"
#include "armtrack/store/session_store.hpp"
#include "postgres_server.hpp"
#include "store_backends.hpp"
#include "testing.hpp"

namespace armtrack {
namespace {

using store::SessionStore;
using testing::TempDir;
using train::TrialResult;

using testing::PostgresBackend;
using testing::SqliteBackend;

template <typename Backend>
class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!Backend::available(why)) GTEST_SKIP() << "PostgreSQL tests skipped: " << why;
    backend_ = std::make_unique<Backend>();
  }
  std::string location() const { return backend_->location(); }
  std::unique_ptr<SessionStore> open() const { return std::make_unique<SessionStore>(location()); }
  static std::int64_t new_session(SessionStore& db, const std::string& patient,
                                  const std::string& started_at = "") {
    store::NewSession s;
    s.patient = patient;
    s.source = "test";
    s.plan_json = R"({"rest_s":2})";
    s.seed = 42;
    s.arm_config_json = "{}";
    s.raw_log = "/tmp/x.atlog";
    s.started_at = started_at;
    return db.begin_session(s);
  }
  std::unique_ptr<Backend> backend_;
};

using Backends = ::testing::Types<SqliteBackend, PostgresBackend>;
TYPED_TEST_SUITE(StoreTest, Backends, testing::BackendNames);

store::Patient patient(const std::string& code) {
  store::Patient p;
  p.code = code;
  return p;
}

/// A trial with every field set (some NaN), values that only an exact round trip keeps.
TrialResult full_trial(int n) {
  TrialResult t;
  t.trial = n;
  t.exercise = train::ExerciseKind::kRangeOfMotion;
  t.level = 3;
  t.movement = train::RomMovement::kElbowFlexion;
  t.start_s = 12.0 + n + 0.1 + 0.2;
  t.end_s = t.start_s + 1.0 / 3.0;
  t.success = n % 2 == 0;
  t.outcome = t.success ? train::Outcome::kSuccess : train::Outcome::kTimeout;
  t.movement_time_s = 2.5e-300;
  t.reach_s = 1.0 / 7.0;
  t.grasp_s = train::kNaN;
  t.transport_s = 0.25;
  t.release_s = 1e300;
  t.path_length_ratio = 1.23456789012345678;
  t.peak_speed_mps = 0.87;
  t.sparc = -1.6;
  t.endpoint_error_m = 0.0123;
  t.aperture_error_mm = train::kNaN;
  t.aperture_overshoot_mm = 0.0;
  t.drops = 2;
  t.rom_deg = 97.5;
  t.blocks_moved = train::kNaN;
  return t;
}

TYPED_TEST(StoreTest, AddsListsAndFindsPatients) {
  auto db = this->open();
  store::Patient p;
  p.code = "P-017_a";
  p.side = "left";
  p.upper_arm_length_m = 0.31;
  p.forearm_length_m = 0.27;
  p.device = "/dev/rfcomm0";
  p.calibration_file = "cal.json";
  db->add_patient(p);
  store::Patient q;
  q.code = "A1";
  db->add_patient(q);
  const auto all = db->patients();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].code, "A1");  // by code
  EXPECT_TRUE(std::isnan(all[0].upper_arm_length_m));
  const auto found = db->find_patient("P-017_a");
  ASSERT_TRUE(found);
  EXPECT_EQ(found->side, "left");
  EXPECT_EQ(found->upper_arm_length_m, 0.31);
  EXPECT_EQ(found->device, "/dev/rfcomm0");
  EXPECT_EQ(found->calibration_file, "cal.json");
  EXPECT_FALSE(found->created_at.empty());
  EXPECT_FALSE(db->find_patient("nobody"));
  try {
    db->add_patient(p);
    FAIL() << "a duplicate code was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "patient 'P-017_a' exists already");
  }
  for (const char* bad : {"", "Anna Smith", "x/y", "p;drop", "é"}) {
    store::Patient b;
    b.code = bad;
    EXPECT_THROW(db->add_patient(b), UsageError) << bad;
  }
  store::Patient side;
  side.code = "S1";
  side.side = "middle";
  EXPECT_THROW(db->add_patient(side), UsageError);
  EXPECT_EQ(db->patients().size(), 2u);
}

TYPED_TEST(StoreTest, KeepsEveryTrialFieldExactly) {
  auto db = this->open();
  db->add_patient(patient("P1"));
  const std::int64_t id = this->new_session(*db, "P1");
  std::vector<TrialResult> written;
  for (int n = 1; n <= 4; ++n) {
    written.push_back(full_trial(n));
    db->add_trial(id, written.back());
  }
  written[2].movement.reset();
  written[2].exercise = train::ExerciseKind::kBlocks;
  written[2].outcome = train::Outcome::kAborted;
  db->replace_trials(id, written, "abc123");
  // A second connection sees what the first committed.
  auto again = this->open();
  const auto read = again->trials(id);
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].to_csv_row(), written[i].to_csv_row());
    EXPECT_EQ(read[i].to_json(), written[i].to_json());
    EXPECT_EQ(read[i].reach_s, 1.0 / 7.0);  // bit for bit
    EXPECT_EQ(read[i].movement_time_s, 2.5e-300);
  }
  const store::SessionRecord s = again->session(id);
  EXPECT_EQ(s.patient, "P1");
  EXPECT_EQ(s.status, "running");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.raw_log_sha256, "abc123");
  EXPECT_EQ(s.trials, 4);
  EXPECT_EQ(s.successes, 2);
  EXPECT_TRUE(std::isnan(s.log_from_s));
}

TYPED_TEST(StoreTest, SessionsEndAndListPerPatient) {
  auto db = this->open();
  db->add_patient(patient("P1"));
  db->add_patient(patient("P2"));
  const auto a = this->new_session(*db, "P1", "2026-01-01T10:00:00Z");
  const auto b = this->new_session(*db, "P2", "2026-01-02T10:00:00Z");
  const auto c = this->new_session(*db, "P1", "2026-01-03T10:00:00Z");
  db->set_calibrated_at(a, 11.5);
  db->end_session(a, "complete", 300.25, "feed");
  EXPECT_THROW(db->end_session(b, "exploded", 1.0, ""), UsageError);
  const auto p1 = db->sessions("P1");
  ASSERT_EQ(p1.size(), 2u);
  EXPECT_EQ(p1[0].id, a);
  EXPECT_EQ(p1[1].id, c);
  EXPECT_EQ(p1[0].status, "complete");
  EXPECT_EQ(p1[0].log_to_s, 300.25);
  EXPECT_EQ(p1[0].calibrated_at_s, 11.5);
  EXPECT_EQ(p1[0].raw_log_sha256, "feed");
  EXPECT_FALSE(p1[0].ended_at.empty());
  EXPECT_EQ(db->sessions().size(), 3u);
  EXPECT_THROW(db->sessions("P9"), InputError);
  EXPECT_THROW(db->session(9999), InputError);
  store::NewSession orphan;
  orphan.patient = "P9";
  try {
    db->begin_session(orphan);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no patient 'P9'"), std::string::npos) << e.what();
  }
}

TYPED_TEST(StoreTest, BatchesOfTrialsAndTheirReplacement) {
  auto db = this->open();
  db->add_patient(patient("P1"));
  const auto id = this->new_session(*db, "P1");
  std::vector<TrialResult> many;
  for (int n = 1; n <= 250; ++n) many.push_back(full_trial(n));  // more than one INSERT's worth
  db->add_trials(id, many);
  EXPECT_EQ(db->trials(id).size(), 250u);
  // A trial number twice: the whole batch is refused, nothing of it stays.
  EXPECT_THROW(db->add_trials(id, {full_trial(251), full_trial(1)}), InputError);
  EXPECT_EQ(db->trials(id).size(), 250u);
  ASSERT_EQ(db->progress("P1").size(), 1u);  // all range of motion
  EXPECT_EQ(db->progress("P1")[0].trials, 250);
  db->replace_trials(id, {full_trial(7)}, "");
  ASSERT_EQ(db->trials(id).size(), 1u);
  EXPECT_EQ(db->trials(id)[0].trial, 7);
  // The summary the progress query reads follows the trials.
  const auto progress = db->progress("P1");
  ASSERT_EQ(progress.size(), 1u);
  EXPECT_EQ(progress[0].trials, 1);
  EXPECT_EQ(progress[0].successes, 0);  // trial 7: odd, a timeout
  db->replace_trials(id, {}, "");
  EXPECT_TRUE(db->progress("P1").empty());
}

TYPED_TEST(StoreTest, ControlsAndNotes) {
  auto db = this->open();
  db->add_patient(patient("P1"));
  db->add_patient(patient("P2"));
  const auto id = this->new_session(*db, "P1");
  const auto other = this->new_session(*db, "P2");
  db->add_control(id, {train::kNaN, "pause"});
  db->add_control(id, {12.5, "resume"});
  db->add_control(id, {20.0, "next"});
  const auto controls = db->controls(id);
  ASSERT_EQ(controls.size(), 3u);
  EXPECT_TRUE(std::isnan(controls[0].after_s));
  EXPECT_EQ(controls[1].after_s, 12.5);
  EXPECT_EQ(controls[2].action, "next");
  db->add_note("P1", "dr-k", "good elbow range today", id);
  db->add_note("P1", "dr-k", "increase reach level");
  EXPECT_THROW(db->add_note("P1", "dr-k", "wrong patient", other), InputError);
  EXPECT_THROW(db->add_note("P1", "dr-k", ""), UsageError);
  EXPECT_THROW(db->add_note("P9", "dr-k", "x"), InputError);
  const auto notes = db->notes("P1");
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0].session, id);
  EXPECT_EQ(notes[0].text, "good elbow range today");
  EXPECT_FALSE(notes[1].session);
  EXPECT_TRUE(db->notes("P2").empty());
}

TYPED_TEST(StoreTest, ProgressPerSessionAndExercise) {
  auto db = this->open();
  db->add_patient(patient("P1"));
  db->add_patient(patient("P2"));
  const auto s1 = this->new_session(*db, "P1", "2026-01-01T10:00:00Z");
  const auto s2 = this->new_session(*db, "P1", "2026-01-02T10:00:00Z");
  const auto noise = this->new_session(*db, "P2", "2026-01-01T11:00:00Z");
  auto trial = [](int n, train::ExerciseKind kind, int level, bool ok, double time_s) {
    TrialResult t;
    t.trial = n;
    t.exercise = kind;
    t.level = level;
    t.success = ok;
    t.outcome = ok ? train::Outcome::kSuccess : train::Outcome::kTimeout;
    t.movement_time_s = time_s;
    return t;
  };
  using K = train::ExerciseKind;
  db->add_trials(s1, {trial(1, K::kReach, 1, true, 2.0), trial(2, K::kReach, 2, false, 4.0),
                      trial(3, K::kOpenToWidth, 1, true, train::kNaN)});
  db->add_trials(s2, {trial(1, K::kReach, 2, true, 1.5)});
  db->add_trials(noise, {trial(1, K::kReach, 5, true, 9.0)});
  const auto rows = db->progress("P1");
  ASSERT_EQ(rows.size(), 3u);
  const auto& cols = train::metric_columns();
  const auto mt = static_cast<std::size_t>(
      std::find_if(cols.begin(), cols.end(),
                   [](const auto& c) { return c.name == "movement_time_s"; }) -
      cols.begin());
  EXPECT_EQ(rows[0].session, s1);
  EXPECT_EQ(rows[0].exercise, "open_to_width");
  EXPECT_EQ(rows[0].trials, 1);
  EXPECT_TRUE(std::isnan(rows[0].metric_means[mt]));  // no trial had it
  EXPECT_EQ(rows[1].exercise, "reach");
  EXPECT_EQ(rows[1].trials, 2);
  EXPECT_EQ(rows[1].successes, 1);
  EXPECT_EQ(rows[1].min_level, 1);
  EXPECT_EQ(rows[1].max_level, 2);
  EXPECT_DOUBLE_EQ(rows[1].metric_means[mt], 3.0);
  EXPECT_EQ(rows[2].session, s2);
  EXPECT_DOUBLE_EQ(rows[2].metric_means[mt], 1.5);
  EXPECT_THROW(db->progress("P9"), InputError);
}

TYPED_TEST(StoreTest, TokensAreKeptOnlyAsTheirHash) {
  auto db = this->open();
  db->add_patient(patient("P1"));
  const std::string t = db->add_token("therapist", "dr-k");
  const std::string p = db->add_token("patient", "home-P1", "P1");
  EXPECT_EQ(t.size(), 48u);
  EXPECT_NE(t, p);
  // Nothing in the table is the token; its SHA-256 is.
  const auto rows = db->database().query("SELECT token_sha256 FROM access_tokens ORDER BY id");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].text(0), store::sha256_hex(t));
  EXPECT_EQ(db->database().query("SELECT COUNT(*) FROM access_tokens WHERE token_sha256 = ? OR "
                                 "label = ? OR created_at = ?",
                                 {t, t, t})[0]
                .integer(0),
            0);
  const auto found = db->find_token(p);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->role, "patient");
  EXPECT_EQ(found->label, "home-P1");
  EXPECT_EQ(found->patient, "P1");
  EXPECT_EQ(db->find_token(t)->patient, "");
  EXPECT_FALSE(db->find_token(t + "x"));
  EXPECT_FALSE(db->find_token(""));
  // Bad input: one clear error each, nothing stored.
  EXPECT_THROW(db->add_token("therapist", "dr-k"), InputError);    // label in use
  EXPECT_THROW(db->add_token("patient", "home-P9", "P9"), InputError);  // unknown patient
  EXPECT_THROW(db->add_token("patient", "home-x"), UsageError);    // no patient
  EXPECT_THROW(db->add_token("admin", "adm", "P1"), UsageError);   // a clinician has none
  EXPECT_THROW(db->add_token("doctor", "x"), UsageError);
  EXPECT_THROW(db->add_token("admin", "has space"), UsageError);
  EXPECT_EQ(db->tokens().size(), 2u);
  // Revoked: no longer found, still listed, the label not reusable.
  db->revoke_token("dr-k");
  EXPECT_FALSE(db->find_token(t));
  EXPECT_THROW(db->revoke_token("dr-k"), InputError);
  EXPECT_THROW(db->revoke_token("nobody"), InputError);
  const auto all = db->tokens();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_FALSE(all[0].revoked_at.empty());
  EXPECT_TRUE(all[1].revoked_at.empty());
  EXPECT_THROW(db->add_token("therapist", "dr-k"), InputError);
}

TYPED_TEST(StoreTest, AuditLogNewestFirstPerPatient) {
  auto db = this->open();
  db->audit({0, "", "dr-k", "therapist", "read patients", "", ""});
  db->audit({0, "", "dr-k", "therapist", "read progress", "P1", ""});
  db->audit({0, "", "adm", "admin", "read notes", "P2", "3 notes"});
  const auto all = db->audit_log();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].action, "read notes");
  EXPECT_EQ(all[0].detail, "3 notes");
  EXPECT_EQ(all[0].actor_role, "admin");
  EXPECT_FALSE(all[0].at.empty());
  EXPECT_EQ(all[2].patient, "");
  const auto p1 = db->audit_log("P1");
  ASSERT_EQ(p1.size(), 1u);
  EXPECT_EQ(p1[0].actor_label, "dr-k");
  EXPECT_EQ(db->audit_log(std::nullopt, 2).size(), 2u);
}

TYPED_TEST(StoreTest, PrescribedPlansAreTakenOnce) {
  auto db = this->open();
  db->add_patient(patient("P1"));
  db->add_patient(patient("P2"));
  EXPECT_FALSE(db->pending_plan("P1"));
  const auto a = db->prescribe_plan("P1", R"({"exercises":[{"exercise":"reach"}]})", "dr-k");
  const auto b = db->prescribe_plan("P1", R"({"exercises":[{"exercise":"grasp_and_move"}]})", "dr-k");
  db->prescribe_plan("P2", R"({"exercises":[]})", "dr-k");
  EXPECT_THROW(db->prescribe_plan("P9", "{}", "dr-k"), InputError);
  auto pending = db->pending_plan("P1");
  ASSERT_TRUE(pending);
  EXPECT_EQ(pending->id, b);  // the newest
  EXPECT_EQ(pending->patient, "P1");
  EXPECT_EQ(pending->author, "dr-k");
  const auto s = this->new_session(*db, "P1");
  db->take_plan(b, s);
  EXPECT_THROW(db->take_plan(b, s), InputError);
  EXPECT_THROW(db->take_plan(9999, s), InputError);
  pending = db->pending_plan("P1");
  ASSERT_TRUE(pending);
  EXPECT_EQ(pending->id, a);  // the older one is still untaken
  const auto plans = db->prescribed_plans("P1");
  ASSERT_EQ(plans.size(), 2u);
  EXPECT_EQ(plans[0].taken_by_session, s);
  EXPECT_FALSE(plans[1].taken_by_session);
  EXPECT_THROW(db->pending_plan("P9"), InputError);
}

TYPED_TEST(StoreTest, Version2ComesOnTopOfAVersion1Database) {
  {
    auto db = store::open_database(this->location());
    std::vector<store::Migration> v1{store::schema_migrations().front()};
    ASSERT_EQ(store::migrate(*db, v1), 1);
    db->exec("INSERT INTO patients (code, side, created_at) VALUES ('OLD', 'left', 'then')");
    EXPECT_FALSE(db->has_table("access_tokens"));
  }
  auto db = this->open();
  EXPECT_GE(store::schema_version(db->database()), 2);
  EXPECT_TRUE(db->find_patient("OLD"));
  EXPECT_FALSE(db->add_token("patient", "home-OLD", "OLD").empty());
}

TYPED_TEST(StoreTest, MigrationsRunOnceAndRefuseANewerDatabase) {
  {
    auto db = this->open();
    EXPECT_EQ(store::schema_version(db->database()), store::latest_schema_version());
    db->add_patient(patient("P1"));
  }
  {
    auto db = this->open();  // up to date: nothing applied again, the data is there
    EXPECT_EQ(db->database().query("SELECT COUNT(*) FROM schema_version")[0].integer(0),
              store::latest_schema_version());
    EXPECT_TRUE(db->find_patient("P1"));
    db->database().exec("INSERT INTO schema_version (version, applied_at) VALUES (?, 'later')",
                        {std::int64_t{99}});
  }
  try {
    this->open();
    FAIL() << "a newer database was opened";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99 is newer than this armtrack knows (" +
                                         std::to_string(store::latest_schema_version()) + ")"),
              std::string::npos)
        << e.what();
  }
}

TYPED_TEST(StoreTest, AFailingMigrationChangesNothing) {
  { this->open(); }
  auto db = store::open_database(this->location());
  std::vector<store::Migration> migrations = store::schema_migrations();
  const int v = store::latest_schema_version();
  migrations.push_back({v + 1, "CREATE TABLE later_a (hash TEXT PRIMARY KEY);"
                               "INSERT INTO no_such_table VALUES (1);"});
  EXPECT_THROW(store::migrate(*db, migrations), InputError);
  EXPECT_EQ(store::schema_version(*db), v);
  EXPECT_FALSE(db->has_table("later_a"));
  // A good one applies.
  migrations.back().sql =
      "CREATE TABLE later_a (hash TEXT PRIMARY KEY, role TEXT NOT NULL); "
      "CREATE TABLE later_b (id {id}, at TEXT NOT NULL, who TEXT NOT NULL);";
  EXPECT_EQ(store::migrate(*db, migrations), v + 1);
  EXPECT_TRUE(db->has_table("later_a"));
  EXPECT_TRUE(db->has_table("later_b"));
}

TYPED_TEST(StoreTest, RefusesADatabaseThatIsNotArmtracks) {
  {
    auto db = store::open_database(this->location());
    db->execute_script("CREATE TABLE something_else (a INTEGER)");
  }
  try {
    this->open();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not an armtrack database"), std::string::npos)
        << e.what();
  }
}

// SQLite only: the file's own failure modes.

TEST(SqliteStore, UsesWalAndOneFileInANewFolder) {
  TempDir dir;
  const auto path = dir / "a/b/armtrack.db";
  SessionStore db(path.string());
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_EQ(db.database().query("PRAGMA journal_mode")[0].text(0), "wal");
}

TEST(SqliteStore, ACorruptFileGivesOneLine) {
  TempDir dir;
  const auto path = dir / "bad.db";
  std::ofstream(path) << std::string(4096, 'x');
  try {
    SessionStore db(path.string());
    FAIL();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos);
    EXPECT_NE(msg.find("bad.db: not an armtrack database or damaged"), std::string::npos) << msg;
  }
}

TEST(SqliteStore, ALockedDatabaseGivesOneLine) {
  TempDir dir;
  const auto path = (dir / "locked.db").string();
  { SessionStore db(path); }
  auto holder = store::open_sqlite(path);
  holder->begin();  // the write lock, held
  holder->exec("INSERT INTO patients (code, side, created_at) VALUES ('H', 'left', 'now')");
  ::setenv("ARMTRACK_DB_BUSY_TIMEOUT_MS", "100", 1);
  SessionStore db(path);
  EXPECT_EQ(db.patients().size(), 0u);  // readers go on (WAL)
  try {
    db.add_patient(patient("P1"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the database is locked by another program"),
              std::string::npos)
        << e.what();
  }
  ::unsetenv("ARMTRACK_DB_BUSY_TIMEOUT_MS");
  holder->rollback();
  db.add_patient(patient("P1"));
  EXPECT_EQ(db.patients().size(), 1u);
}

TEST(StoreCode, PatientCodesAndDefaults) {
  EXPECT_NO_THROW(store::check_patient_code("ABC-12_x"));
  EXPECT_THROW(store::check_patient_code(std::string(65, 'a')), UsageError);
  EXPECT_EQ(store::redact_url("postgresql://u:secret@h:5/db"), "postgresql://u@h:5/db");
  EXPECT_EQ(store::redact_url("postgresql://u@h/db"), "postgresql://u@h/db");
  ::setenv("XDG_DATA_HOME", "/x/data", 1);
  EXPECT_EQ(store::default_database_path(), "/x/data/armtrack/armtrack.db");
  ::unsetenv("XDG_DATA_HOME");
}

TEST(StoreCode, FileSha256) {
  TempDir dir;
  std::ofstream(dir / "f") << "abc";
  EXPECT_EQ(store::file_sha256(dir / "f"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_THROW(store::file_sha256(dir / "missing"), InputError);
}

}  // namespace
}  // namespace armtrack
