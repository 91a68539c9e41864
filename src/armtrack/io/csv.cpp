#include "armtrack/io/csv.hpp"

#include <charconv>
#include <cmath>

#include "armtrack/core/error.hpp"

namespace armtrack::io {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string where(const std::filesystem::path& p, std::size_t line) {
  return p.string() + ":" + std::to_string(line) + ": ";
}

}  // namespace

std::optional<std::size_t> CsvTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t CsvTable::index(const std::string& name) const {
  if (auto i = find(name)) return *i;
  throw InputError(source.string() + ":1: missing column '" + name + "'");
}

std::vector<double> CsvTable::column(const std::string& name) const {
  const std::size_t c = index(name);
  std::vector<double> out(rows());
  for (std::size_t r = 0; r < out.size(); ++r) out[r] = at(r, c);
  return out;
}

CsvReader::CsvReader(const std::filesystem::path& path)
    : path_(path), in_(std::make_unique<InputFile>(path, kMaxTableInputBytes)) {
  while (in_->getline(text_)) {
    const std::string_view sv = trim(text_);
    if (sv.empty() || sv.front() == '#') continue;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = sv.find(',', start);
      const std::string_view cell = trim(sv.substr(start, comma - start));
      if (cell.empty())
        throw InputError(where(path, in_->line_number()) + "empty column name in header");
      columns_.emplace_back(cell);
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    return;
  }
  throw InputError(path.string() + ":1: empty file (no header row)");
}

CsvReader::~CsvReader() = default;

std::uint64_t CsvReader::bytes_consumed() const {
  return in_->bytes_consumed();
}

std::uint64_t CsvReader::size() const {
  return in_->size();
}

bool CsvReader::next(std::vector<double>& values) {
  values.clear();
  while (in_->getline(text_)) {
    const std::size_t lineno = in_->line_number();
    std::string_view sv = trim(text_);
    if (sv.empty() || sv.front() == '#') continue;
    std::size_t start = 0;
    std::size_t ncell = 0;
    while (true) {
      const std::size_t comma = sv.find(',', start);
      std::string_view cell = trim(sv.substr(start, comma - start));
      if (ncell >= columns_.size()) {
        throw InputError(where(path_, lineno) + "more cells than the header's " +
                         std::to_string(columns_.size()) + " columns");
      }
      double v = std::nan("");
      if (!cell.empty()) {
        if (cell.front() == '+') cell.remove_prefix(1);
        const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
        if (ec != std::errc() || ptr != cell.data() + cell.size()) {
          throw InputError(where(path_, lineno) + "column '" + columns_[ncell] +
                           "': not a number: '" + std::string(cell.substr(0, 40)) + "'");
        }
      }
      values.push_back(v);
      ++ncell;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (ncell != columns_.size()) {
      throw InputError(where(path_, lineno) + "row has " + std::to_string(ncell) +
                       " cells, header has " + std::to_string(columns_.size()));
    }
    line_ = lineno;
    return true;
  }
  return false;
}

CsvTable read_csv(const std::filesystem::path& path) {
  CsvReader reader(path);
  CsvTable t;
  t.source = path;
  t.columns = reader.columns();
  std::vector<double> row;
  while (reader.next(row)) {
    t.values.insert(t.values.end(), row.begin(), row.end());
    t.line_of_row.push_back(reader.line());
  }
  return t;
}

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& columns)
    : file_(path), width_(columns.size()) {
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i].find_first_of(",\"\r\n") != std::string::npos)
      throw InputError(path.string() + ": column name with a comma, quote or line break");
    if (i) header += ',';
    header += columns[i];
  }
  header += '\n';
  file_.stream() << header;
}

void CsvWriter::row(std::span<const double> values) {
  if (values.size() != width_) {
    throw std::logic_error("CsvWriter::row: " + std::to_string(values.size()) + " values for " +
                           std::to_string(width_) + " columns");
  }
  line_.clear();
  char buf[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    if (std::isnan(values[i])) {
      line_ += "nan";
      continue;
    }
    const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, values[i]);
    line_.append(buf, ec == std::errc() ? ptr : buf);
  }
  line_ += '\n';
  file_.stream() << line_;
  if (!file_.stream()) throw InputError(file_.path().string() + ": write failed (disk full?)");
}

}  // namespace armtrack::io
