// The store's schema as numbered migrations, applied in one transaction each time a database is
// opened; `schema_version` records what was applied. One SQL text for both dialects, with the
// few differences as {placeholders} (docs/store.md, "Schema" and "Migrations").
#pragma once

#include <string>
#include <vector>

#include "armtrack/store/database.hpp"

namespace armtrack::store {

struct Migration {
  int version = 0;  ///< 1, 2, … in order
  std::string sql;  ///< statements; {id}, {without_rowid} are replaced per dialect
};

/// The migrations this armtrack knows, oldest first.
const std::vector<Migration>& schema_migrations();
/// schema_migrations().back().version.
int latest_schema_version();

/// The migration's SQL for `dialect` (placeholders replaced).
std::string migration_sql(const Migration& m, Dialect dialect);

/// Brings the database to the newest of `migrations` in one transaction (nothing changes if one
/// fails). Throws InputError when the database's version is newer than the newest migration, or
/// when it has tables but no schema_version (not an armtrack database). Returns the version.
int migrate(Database& db, const std::vector<Migration>& migrations = schema_migrations());

/// The version recorded in the database (0: none).
int schema_version(Database& db);

}  // namespace armtrack::store
