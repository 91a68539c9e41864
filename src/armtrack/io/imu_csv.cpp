#include "armtrack/io/imu_csv.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "armtrack/core/error.hpp"
#include "armtrack/core/physical_ranges.hpp"

namespace armtrack::io {
namespace {

std::string prefixed(const std::string& segment, const char* name) {
  return segment.empty() ? std::string(name) : segment + "." + name;
}

}  // namespace

std::vector<std::string> imu_segments(const CsvTable& table) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& c : table.columns) {
    if (c == "gx") {
      if (seen.insert("").second) out.emplace_back("");
    } else if (c.size() > 3 && c.ends_with(".gx")) {
      const std::string seg = c.substr(0, c.size() - 3);
      if (seen.insert(seg).second) out.push_back(seg);
    }
  }
  return out;
}

std::vector<std::string> imu_columns(const std::string& segment, bool mag, bool temp, bool cable) {
  std::vector<std::string> cols;
  for (const char* n : {"gx", "gy", "gz", "ax", "ay", "az"}) cols.push_back(prefixed(segment, n));
  if (mag) {
    for (const char* n : {"mx", "my", "mz"}) cols.push_back(prefixed(segment, n));
  }
  if (temp) cols.push_back(prefixed(segment, "temp"));
  if (cable) cols.push_back(prefixed(segment, "cable_mm"));
  return cols;
}

void append_imu_values(std::vector<double>& row, const ImuSample& s, bool mag, bool temp, bool cable) {
  for (int i = 0; i < 3; ++i) row.push_back(s.gyr[i]);
  for (int i = 0; i < 3; ++i) row.push_back(s.acc[i]);
  if (mag) {
    for (int i = 0; i < 3; ++i) row.push_back(s.mag[i]);
  }
  if (temp) row.push_back(s.temp_c);
  if (cable) row.push_back(s.cable_mm);
}

namespace {

/// Where one IMU's values are in the rows of a table with `header`'s columns.
struct ImuLayout {
  std::size_t t = 0;
  std::size_t g[3] = {}, a[3] = {};
  std::optional<std::size_t> mx, my, mz, temp, cable;
};

/// Resolves the columns of `segment` (throws InputError for a missing one) and sets the
/// recording's has_* flags.
ImuLayout imu_layout(const CsvTable& header, const std::string& segment, ImuRecording& rec) {
  rec.segment = segment;
  auto col = [&](const char* name) { return header.find(prefixed(segment, name)); };
  const auto t_col = col("t") ? col("t") : header.find("t");
  if (!t_col) throw InputError(header.source.string() + ":1: missing column 't'");
  ImuLayout L;
  L.t = *t_col;
  const char* gn[3] = {"gx", "gy", "gz"};
  const char* an[3] = {"ax", "ay", "az"};
  for (int i = 0; i < 3; ++i) {
    L.g[i] = header.index(prefixed(segment, gn[i]));
    L.a[i] = header.index(prefixed(segment, an[i]));
  }
  L.mx = col("mx");
  L.my = col("my");
  L.mz = col("mz");
  rec.has_mag = L.mx && L.my && L.mz;
  L.temp = col("temp");
  rec.has_temp = L.temp.has_value();
  L.cable = col("cable_mm") ? col("cable_mm") : header.find("cable_mm");
  rec.has_cable = L.cable.has_value();
  return L;
}

/// Appends the sample of one row (`row`: the table's values of file line `line`); throws
/// InputError for a non-finite value or a time that does not increase after `prev_t`.
void append_imu_row(ImuRecording& rec, const ImuLayout& L, const CsvTable& header,
                    const double* row, std::size_t line, double& prev_t) {
  ImuSample& s = rec.samples.emplace_back();
  const auto fail = [&](const std::string& what) {
    throw InputError(header.source.string() + ":" + std::to_string(line) + ": " + what);
  };
  s.counter = static_cast<std::uint32_t>(rec.samples.size() - 1);
  s.t = row[L.t];
  if (!std::isfinite(s.t)) fail("time 't' is not a finite number");
  if (s.t <= prev_t) fail("time 't' does not increase");
  prev_t = s.t;
  const std::string where = header.source.string() + ":" + std::to_string(line);
  for (int i = 0; i < 3; ++i) {
    s.gyr[i] = row[L.g[i]];
    s.acc[i] = row[L.a[i]];
    if (!std::isfinite(s.gyr[i])) fail("column '" + header.columns[L.g[i]] + "' is not finite");
    if (!std::isfinite(s.acc[i])) fail("column '" + header.columns[L.a[i]] + "' is not finite");
    ranges::check(s.gyr[i], ranges::kGyroRadS, where, "column '" + header.columns[L.g[i]] + "'");
    ranges::check(s.acc[i], ranges::kAccelMS2, where, "column '" + header.columns[L.a[i]] + "'");
  }
  // Optional columns: an empty cell (NaN) is a missing value; anything else must be physical.
  const auto optional = [&](std::size_t col, const ranges::Range& r) {
    const double v = row[col];
    if (!std::isnan(v)) ranges::check(v, r, where, "column '" + header.columns[col] + "'");
    return v;
  };
  if (rec.has_mag) {
    s.mag = {optional(*L.mx, ranges::kMagUT), optional(*L.my, ranges::kMagUT),
             optional(*L.mz, ranges::kMagUT)};
  }
  if (L.temp) s.temp_c = optional(*L.temp, ranges::kTemperatureC);
  if (L.cable) s.cable_mm = optional(*L.cable, ranges::kCableMm);
}

/// Sample rate from the median time step.
void set_rate_from_median_step(ImuRecording& rec) {
  const std::size_t n = rec.samples.size();
  if (n < 2) return;
  std::vector<double> dt(n - 1);
  for (std::size_t r = 1; r < n; ++r) dt[r - 1] = rec.samples[r].t - rec.samples[r - 1].t;
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  rec.rate_hz = 1.0 / dt[dt.size() / 2];
}

}  // namespace

ImuRecording imu_from_table(const CsvTable& table, const std::string& segment) {
  ImuRecording rec;
  const ImuLayout L = imu_layout(table, segment, rec);
  const std::size_t n = table.rows();
  rec.samples.reserve(n);
  double prev_t = -INFINITY;
  for (std::size_t r = 0; r < n; ++r) {
    append_imu_row(rec, L, table, &table.values[r * table.columns.size()], table.line_of_row[r],
                   prev_t);
  }
  set_rate_from_median_step(rec);
  return rec;
}

ImuRecording read_imu_csv(const std::filesystem::path& path, const std::string& segment) {
  // Row by row into the samples: no table of the whole file in between.
  CsvReader reader(path);
  CsvTable header;
  header.source = path;
  header.columns = reader.columns();
  std::string seg = segment;
  if (seg.empty()) {
    const auto segs = imu_segments(header);
    if (segs.empty()) throw InputError(path.string() + ":1: no IMU columns (expected gx,gy,gz,ax,ay,az)");
    seg = segs.front();
  }
  ImuRecording rec;
  const ImuLayout L = imu_layout(header, seg, rec);
  std::vector<double> row;
  double prev_t = -INFINITY;
  const std::uint64_t header_bytes = reader.bytes_consumed();
  constexpr std::size_t kSizingRows = 1024;
  while (reader.next(row)) {
    append_imu_row(rec, L, header, row.data(), reader.line(), prev_t);
    if (rec.samples.size() == kSizingRows && reader.size() > 0) {
      // Size the storage once from the rows' length so far (no doubling of a huge vector).
      const double per_row =
          static_cast<double>(reader.bytes_consumed() - header_bytes) / kSizingRows;
      const double expected = static_cast<double>(reader.size() - header_bytes) / per_row;
      rec.samples.reserve(static_cast<std::size_t>(expected * 1.05) + kSizingRows);
    }
  }
  set_rate_from_median_step(rec);
  return rec;
}

void write_imu_csv(const std::filesystem::path& path, const ImuRecording& rec) {
  std::vector<std::string> cols{"t"};
  for (auto& c : imu_columns(rec.segment, rec.has_mag, rec.has_temp, rec.has_cable)) cols.push_back(c);
  CsvWriter w(path, cols);
  std::vector<double> row;
  for (const auto& s : rec.samples) {
    row.clear();
    row.push_back(s.t);
    append_imu_values(row, s, rec.has_mag, rec.has_temp, rec.has_cable);
    w.row(row);
  }
  w.commit();
}

}  // namespace armtrack::io
