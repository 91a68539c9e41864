// Numeric CSV tables with one header row of named columns (design.md: extra columns allowed
// anywhere). Lines starting with '#' are comments. Empty cells read as NaN.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "armtrack/core/input_file.hpp"
#include "armtrack/io/atomic_file.hpp"

namespace armtrack::io {

struct CsvTable {
  std::filesystem::path source;      ///< file it was read from (for error messages)
  std::vector<std::string> columns;  ///< header names, trimmed
  std::vector<double> values;        ///< row-major, rows() × columns.size()
  std::vector<std::size_t> line_of_row;  ///< 1-based file line of each row

  std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
  /// Index of a column, or nullopt.
  std::optional<std::size_t> find(const std::string& name) const;
  /// Index of a column; throws InputError naming the file and the missing column.
  std::size_t index(const std::string& name) const;
  double at(std::size_t row, std::size_t col) const { return values[row * columns.size() + col]; }
  std::vector<double> column(const std::string& name) const;
};

/// Reads a numeric CSV row by row in bounded memory (chunked, at most kMaxTableInputBytes and
/// kMaxLineBytes a line, core/input_file.hpp; the stop request is honoured). Throws InputError
/// "FILE:LINE: what" on a malformed cell, a row of the wrong width, an empty file or a missing
/// header.
class CsvReader {
 public:
  /// Opens the file and reads up to its header row.
  explicit CsvReader(const std::filesystem::path& path);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;
  /// The header, trimmed.
  const std::vector<std::string>& columns() const { return columns_; }
  /// The next row's values (columns().size() of them, NaN for empty cells); false at the end.
  bool next(std::vector<double>& values);
  /// 1-based file line of the latest row.
  std::size_t line() const { return line_; }
  /// Bytes read so far and the file's size (0 for a stream), to size the caller's storage.
  std::uint64_t bytes_consumed() const;
  std::uint64_t size() const;

 private:
  std::filesystem::path path_;
  std::unique_ptr<InputFile> in_;
  std::vector<std::string> columns_;
  std::string text_;
  std::size_t line_ = 0;
};

/// Reads a whole numeric CSV into a table (CsvReader's checks).
CsvTable read_csv(const std::filesystem::path& path);

/// Writes a numeric CSV atomically. Values are printed in the shortest form that reads back exactly.
class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& columns);
  void row(std::span<const double> values);
  void row(std::initializer_list<double> values) { row(std::span<const double>(values.begin(), values.size())); }
  /// Finishes the file (rename into place). Without commit() nothing appears at `path`.
  void commit() { file_.commit(); }
  std::size_t width() const { return width_; }

 private:
  AtomicFile file_;
  std::size_t width_;
  std::string line_;
};

/// Shortest round-trip text of a double ("nan" for NaN).
std::string format_double(double v);

}  // namespace armtrack::io
