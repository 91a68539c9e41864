// The two session-store backends as GoogleTest type parameters: SQLite on a temporary file,
// PostgreSQL on a fresh schema of this process's server (postgres_server.hpp; skipped with the
// reason where it cannot start). Used by the store's suite and by clinic sync's.
#pragma once

#include <string>

#include "postgres_server.hpp"
#include "testing.hpp"

namespace armtrack::testing {

struct SqliteBackend {
  static constexpr const char* kName = "SQLite";
  TempDir dir;
  std::string location() const { return (dir / "store.db").string(); }
  static bool available(std::string&) { return true; }
};

struct PostgresBackend {
  static constexpr const char* kName = "PostgreSQL";
  std::string url = PostgresServer::get()->fresh_url();
  std::string location() const { return url; }
  static bool available(std::string& why) {
    if (PostgresServer::get()) return true;
    why = PostgresServer::reason();
    return false;
  }
};

/// Names the typed tests' instances "SQLite" and "PostgreSQL".
struct BackendNames {
  template <typename T>
  static std::string GetName(int) {
    return T::kName;
  }
};

}  // namespace armtrack::testing
