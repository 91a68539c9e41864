// The session store's flags, shared by `patient`, `session`, `serve`, `demo` and `train`:
// --db (a file for SQLite, a postgresql:// URL for PostgreSQL; default
// store::default_database_path()) and --patient CODE.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "armtrack/store/session_store.hpp"

namespace armtrack::app {

inline void add_db_option(CLI::App& sub, std::string& db) {
  sub.add_option("--db", db,
                 "Session store: SQLite file, or postgresql://… (default " +
                     store::default_database_path().string() + ")");
}

inline void add_patient_option(CLI::App& sub, std::string& patient, std::string& db,
                               const std::string& what) {
  sub.add_option("--patient", patient,
                 "Pseudonymous patient code (letters, digits, - and _): store " + what +
                     " under this patient in --db");
  add_db_option(sub, db);
}

/// --db's value, or the default database.
inline std::string db_location(const std::string& db) {
  return db.empty() ? store::default_database_path().string() : db;
}

}  // namespace armtrack::app
