// The little a session store needs from an SQL database — statements with `?` parameters, rows of
// typed cells, transactions — with one backend per engine (SQLite, PostgreSQL). The SQL is
// written once; what the dialects do differently is named by Dialect (schema.cpp uses it).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace armtrack::store {

enum class Dialect : std::uint8_t { kSqlite, kPostgres };

/// A parameter or a cell: NULL, integer, double or text. A NaN double is bound as NULL.
using Value = std::variant<std::monostate, std::int64_t, double, std::string>;

/// One result row. Reading a NULL cell: std::nullopt from the opt_ getters, NaN from real().
class Row {
 public:
  explicit Row(std::vector<Value> cells) : cells_(std::move(cells)) {}
  std::size_t size() const { return cells_.size(); }
  bool is_null(std::size_t i) const;
  std::int64_t integer(std::size_t i) const;  ///< 0 for NULL
  double real(std::size_t i) const;           ///< NaN for NULL
  std::string text(std::size_t i) const;      ///< "" for NULL
  std::optional<std::string> opt_text(std::size_t i) const;

 private:
  std::vector<Value> cells_;
};

/// A connection. Every method throws InputError with one line on failure (the database's own
/// message, prefixed with where the database is).
class Database {
 public:
  virtual ~Database() = default;
  virtual Dialect dialect() const = 0;
  /// Where it is, for messages: the file, or the PostgreSQL URL without a password.
  virtual const std::string& location() const = 0;
  /// Runs one statement (`?` placeholders); returns its rows (none for most writes).
  virtual std::vector<Row> query(const std::string& sql, const std::vector<Value>& params = {}) = 0;
  /// Runs a script of statements without parameters (schema migrations).
  virtual void execute_script(const std::string& sql) = 0;
  /// Begins a write transaction (SQLite: takes the write lock now, BEGIN IMMEDIATE).
  virtual void begin() = 0;
  virtual void commit() = 0;
  virtual void rollback() = 0;
  /// Whether a table of this name exists.
  virtual bool has_table(const std::string& name) = 0;

  void exec(const std::string& sql, const std::vector<Value>& params = {}) { query(sql, params); }

 private:
  friend class Transaction;
  int transaction_depth_ = 0;  ///< open Transactions (only the outermost begins and commits)
};

/// begin() in the constructor; rollback() unless commit() was called. Nested Transactions join
/// the outermost one: only it commits (a bulk import wraps many store writes in one); an inner one
/// that ends without commit() (an exception on its way out) leaves the outer to roll back.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

/// Opens SQLite at a file path (created with its folder if missing; WAL) — or PostgreSQL for a
/// `postgresql://` / `postgres://` URL (libpq's connection URI).
std::unique_ptr<Database> open_database(const std::string& location);
std::unique_ptr<Database> open_sqlite(const std::string& path);
std::unique_ptr<Database> open_postgres(const std::string& url);

/// `postgresql://user:secret@host/db` → `postgresql://user@host/db` (for messages and logs).
std::string redact_url(const std::string& url);

}  // namespace armtrack::store
