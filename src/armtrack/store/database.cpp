#include "armtrack/store/database.hpp"

#include <cmath>
#include <exception>

namespace armtrack::store {

bool Row::is_null(std::size_t i) const {
  return std::holds_alternative<std::monostate>(cells_.at(i));
}

std::int64_t Row::integer(std::size_t i) const {
  const Value& v = cells_.at(i);
  if (const auto* n = std::get_if<std::int64_t>(&v)) return *n;
  if (const auto* d = std::get_if<double>(&v)) return static_cast<std::int64_t>(std::llround(*d));
  if (const auto* s = std::get_if<std::string>(&v)) return std::stoll(*s);
  return 0;
}

double Row::real(std::size_t i) const {
  const Value& v = cells_.at(i);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* n = std::get_if<std::int64_t>(&v)) return static_cast<double>(*n);
  if (const auto* s = std::get_if<std::string>(&v)) return std::stod(*s);
  return std::nan("");
}

std::string Row::text(std::size_t i) const {
  return opt_text(i).value_or("");
}

std::optional<std::string> Row::opt_text(std::size_t i) const {
  const Value& v = cells_.at(i);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* n = std::get_if<std::int64_t>(&v)) return std::to_string(*n);
  if (const auto* d = std::get_if<double>(&v)) return std::to_string(*d);
  return std::nullopt;
}

Transaction::Transaction(Database& db) : db_(db) {
  if (db_.transaction_depth_ == 0) db_.begin();
  ++db_.transaction_depth_;
}

Transaction::~Transaction() {
  if (done_) return;
  if (--db_.transaction_depth_ > 0) return;  // the outer one rolls back
  try {
    db_.rollback();
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): already failing
  }
}

void Transaction::commit() {
  if (db_.transaction_depth_ == 1) db_.commit();
  --db_.transaction_depth_;
  done_ = true;
}

std::unique_ptr<Database> open_database(const std::string& location) {
  if (location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0)
    return open_postgres(location);
  return open_sqlite(location);
}

std::string redact_url(const std::string& url) {
  const auto scheme = url.find("://");
  if (scheme == std::string::npos) return url;
  const auto at = url.find('@', scheme + 3);
  if (at == std::string::npos) return url;
  const auto colon = url.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return url;
  return url.substr(0, colon) + url.substr(at);
}

}  // namespace armtrack::store
