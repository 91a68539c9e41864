// The PostgreSQL backend of store::Database (libpq): `?` placeholders become $1…$n, statements
// are prepared once per connection, parameters go as text (doubles in their shortest exact
// form) and cells come back typed by their column's type.
#include <libpq-fe.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <unordered_map>

#include "armtrack/core/error.hpp"
#include "armtrack/store/database.hpp"

namespace armtrack::store {
namespace {

// Type oids (server/catalog/pg_type_d.h, which libpq-dev does not install).
constexpr Oid kInt8 = 20, kInt2 = 21, kInt4 = 23, kFloat4 = 700, kFloat8 = 701, kNumeric = 1700;

std::string first_line(const char* text) {
  std::string s = text ? text : "";
  if (const auto nl = s.find('\n'); nl != std::string::npos) s.resize(nl);
  return s;
}

/// `?` → `$1`, `$2`, … (the store's SQL has no `?` inside string literals).
std::string numbered(const std::string& sql, int& count) {
  std::string out;
  count = 0;
  for (const char c : sql) {
    if (c == '?') {
      out += '$' + std::to_string(++count);
    } else {
      out += c;
    }
  }
  return out;
}

class PostgresDatabase final : public Database {
 public:
  explicit PostgresDatabase(const std::string& url) : where_(redact_url(url)) {
    conn_ = PQconnectdb(url.c_str());
    if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
      const std::string msg = first_line(conn_ ? PQerrorMessage(conn_) : "out of memory");
      PQfinish(conn_);
      conn_ = nullptr;
      throw InputError(where_ + ": cannot connect (" + msg + ")");
    }
    PQsetNoticeProcessor(conn_, [](void*, const char*) {}, nullptr);
  }
  ~PostgresDatabase() override { PQfinish(conn_); }

  Dialect dialect() const override { return Dialect::kPostgres; }
  const std::string& location() const override { return where_; }

  std::vector<Row> query(const std::string& sql, const std::vector<Value>& params) override {
    const std::string& name = prepare(sql);
    std::vector<std::string> text(params.size());
    std::vector<const char*> values(params.size(), nullptr);
    for (std::size_t i = 0; i < params.size(); ++i) {
      const Value& v = params[i];
      if (const auto* n = std::get_if<std::int64_t>(&v)) {
        text[i] = std::to_string(*n);
      } else if (const auto* d = std::get_if<double>(&v)) {
        if (std::isnan(*d)) continue;
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, *d);
        text[i].assign(buf, r.ptr);
      } else if (const auto* s = std::get_if<std::string>(&v)) {
        text[i] = *s;
      } else {
        continue;
      }
      values[i] = text[i].c_str();
    }
    PGresult* res = PQexecPrepared(conn_, name.c_str(), static_cast<int>(values.size()),
                                   values.data(), nullptr, nullptr, 0);
    return collect(res);
  }

  void execute_script(const std::string& sql) override { collect(PQexec(conn_, sql.c_str())); }
  void begin() override { execute_script("BEGIN"); }
  void commit() override { execute_script("COMMIT"); }
  void rollback() override {
    if (PQtransactionStatus(conn_) != PQTRANS_IDLE) execute_script("ROLLBACK");
  }
  bool has_table(const std::string& name) override {
    return !query("SELECT 1 FROM information_schema.tables WHERE table_schema = current_schema() "
                  "AND table_name = ?",
                  {name})
                .empty();
  }

 private:
  const std::string& prepare(const std::string& sql) {
    if (const auto it = statements_.find(sql); it != statements_.end()) return it->second;
    int count = 0;
    const std::string converted = numbered(sql, count);
    std::string name = "armtrack_" + std::to_string(statements_.size() + 1);
    collect(PQprepare(conn_, name.c_str(), converted.c_str(), count, nullptr));
    return statements_.emplace(sql, std::move(name)).first->second;
  }

  std::vector<Row> collect(PGresult* res) {
    const ExecStatusType status = res ? PQresultStatus(res) : PGRES_FATAL_ERROR;
    if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) {
      std::string msg = first_line(res ? PQresultErrorMessage(res) : PQerrorMessage(conn_));
      if (msg.empty()) msg = first_line(PQerrorMessage(conn_));
      PQclear(res);
      throw InputError(where_ + ": " + msg);
    }
    std::vector<Row> rows;
    const int nrows = PQntuples(res), ncols = PQnfields(res);
    rows.reserve(static_cast<std::size_t>(nrows));
    for (int r = 0; r < nrows; ++r) {
      std::vector<Value> cells;
      cells.reserve(static_cast<std::size_t>(ncols));
      for (int c = 0; c < ncols; ++c) {
        if (PQgetisnull(res, r, c)) {
          cells.emplace_back(std::monostate{});
          continue;
        }
        const char* v = PQgetvalue(res, r, c);
        switch (PQftype(res, c)) {
          case kInt2:
          case kInt4:
          case kInt8:
            cells.emplace_back(static_cast<std::int64_t>(std::strtoll(v, nullptr, 10)));
            break;
          case kFloat4:
          case kFloat8:
          case kNumeric:
            cells.emplace_back(std::strtod(v, nullptr));
            break;
          default:
            cells.emplace_back(std::string(v, static_cast<std::size_t>(PQgetlength(res, r, c))));
        }
      }
      rows.emplace_back(std::move(cells));
    }
    PQclear(res);
    return rows;
  }

  std::string where_;
  PGconn* conn_ = nullptr;
  std::unordered_map<std::string, std::string> statements_;
};

}  // namespace

std::unique_ptr<Database> open_postgres(const std::string& url) {
  return std::make_unique<PostgresDatabase>(url);
}

}  // namespace armtrack::store
