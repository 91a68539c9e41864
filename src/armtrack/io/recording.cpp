#include "armtrack/io/recording.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

#include "armtrack/core/error.hpp"
#include "armtrack/io/imu_csv.hpp"

namespace armtrack::io {

SessionPaths session_paths(const std::filesystem::path& output) {
  std::filesystem::path stem = output;
  const auto ext = output.extension();
  if (ext == ".csv" || ext == ".txt" || ext == ".atlog") stem.replace_extension();
  const auto with = [&](const char* e) {
    std::filesystem::path p = stem;
    p += e;
    return p;
  };
  return {with(".csv"), with(".txt"), with(".atlog")};
}

std::string SessionConfig::to_json() const {
  nlohmann::json j;
  j["format"] = std::string(protocol::to_string(wire.format));
  j["mode"] = std::string(protocol::to_string(wire.encoding));
  j["sample_period_us"] = device.sample_period_us;
  j["gyro_range_dps"] = static_cast<int>(device.gyro_range);
  j["imus"] = imu_count;
  j["segments"] = segments;
  j["port"] = port;
  j["max_rows"] = max_rows;
  return j.dump();
}

bool valid_segment_name(const std::string& name) {
  return name.size() <= 32 && std::all_of(name.begin(), name.end(), [](char ch) {
           return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                  (ch >= '0' && ch <= '9') || ch == '_' || ch == '-';
         });
}

namespace {
// A name for an error message: control and non-ASCII bytes as \xNN.
std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char ch : s) {
    if (ch >= 0x20 && ch < 0x7f) {
      out += static_cast<char>(ch);
    } else {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02X", ch);
      out += buf;
    }
  }
  return out.substr(0, 64);
}

// An integer field of the config record within [lo, hi]. A JSON float is refused, not converted:
// nlohmann's get<int>() of 1e300 is a float-to-int overflow (undefined behaviour; found by
// fuzz_config_json).
std::int64_t integer_field(const nlohmann::json& j, const char* name, std::int64_t lo,
                           std::int64_t hi, const std::string& source) {
  const nlohmann::json& v = j.at(name);
  if (!v.is_number_integer())
    throw InputError(source + ": bad config record: " + name + " must be an integer");
  // Non-negative values are stored unsigned (up to UINT64_MAX): compare before narrowing.
  const bool out =
      v.is_number_unsigned()
          ? v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi) ||
                static_cast<std::int64_t>(v.get<std::uint64_t>()) < lo
          : v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi;
  if (out)
    throw InputError(source + ": bad config record: " + name + " " + v.dump() + " outside " +
                     std::to_string(lo) + ".." + std::to_string(hi));
  return v.is_number_unsigned() ? static_cast<std::int64_t>(v.get<std::uint64_t>())
                                : v.get<std::int64_t>();
}
}  // namespace

SessionConfig SessionConfig::from_json(const std::string& text, const std::string& source) {
  try {
    const auto j = nlohmann::json::parse(text);
    SessionConfig c;
    if (!protocol::parse_format(j.at("format").get<std::string>(), c.wire.format) ||
        !protocol::parse_encoding(j.at("mode").get<std::string>(), c.wire.encoding))
      throw InputError(source + ": bad config record: unknown format or mode");
    // Read signed: a negative period must be an error, not wrap to 4294967295 µs.
    c.device.sample_period_us = static_cast<std::uint32_t>(
        integer_field(j, "sample_period_us", 1, kMaxSamplePeriodUs, source));
    if (!protocol::parse_gyro_range(
            static_cast<int>(integer_field(j, "gyro_range_dps", 0, 100000, source)),
            c.device.gyro_range))
      throw InputError(source + ": bad config record: gyro range");
    c.imu_count = static_cast<int>(integer_field(j, "imus", 1, protocol::kMaxSensors, source));
    c.segments = j.at("segments").get<std::vector<std::string>>();
    c.port = j.value("port", "");
    if (j.contains("max_rows"))
      c.max_rows = static_cast<std::uint64_t>(
          integer_field(j, "max_rows", 0, std::numeric_limits<std::int64_t>::max(), source));
    if (c.imu_count < 1 || c.imu_count > protocol::kMaxSensors ||
        static_cast<int>(c.segments.size()) != c.imu_count)
      throw InputError(source + ": bad config record: imus/segments");
    for (const auto& seg : c.segments)
      if (!valid_segment_name(seg))
        throw InputError(source + ": bad config record: segment name '" + printable(seg) +
                         "' (letters, digits, '_' and '-', at most 32)");
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": bad config record: " + e.what());
  }
}

namespace {
const char* const kThesisColumns =
    "Status\tTempX\tTempY\tTempZ\tAccelX\tAccelY\tAccelZ\tPitch\tRoll\tYaw";

std::vector<std::string> csv_columns(const SessionConfig& c) {
  std::vector<std::string> cols{"t"};
  for (const auto& seg : c.segments)
    for (auto& col : imu_columns(seg, false, true, false)) cols.push_back(col);
  if (c.wire.format == protocol::Format::kArmtrack) cols.push_back("cable_mm");
  cols.push_back("counter");
  for (const auto& seg : c.segments) cols.push_back(seg.empty() ? "status" : seg + ".status");
  return cols;
}
}  // namespace

SessionWriter::SessionWriter(const SessionPaths& paths, const SessionConfig& config)
    : config_(config), grouper_(static_cast<std::size_t>(config.imu_count)) {
  csv_ = std::make_unique<CsvWriter>(paths.csv, csv_columns(config));
  txt_ = std::make_unique<AtomicFile>(paths.txt);
  auto& t = txt_->stream();
  if (config.wire.format == protocol::Format::kArmtrack) {
    t << "Sample\tSensor\t" << kThesisColumns << "\tCable\n";
  } else {
    t << kThesisColumns << "\n";
  }
}

SessionWriter::~SessionWriter() = default;

void SessionWriter::add(const ImuSample& s, const protocol::RawFrame& f) {
  auto& t = txt_->stream();
  if (config_.wire.format == protocol::Format::kArmtrack)
    t << f.counter << '\t' << int(f.sensor_id) << '\t';
  t << f.status;
  for (auto v : f.temp) t << '\t' << v;
  for (auto v : f.accel) t << '\t' << v;
  for (auto v : f.gyro) t << '\t' << v;
  if (config_.wire.format == protocol::Format::kArmtrack) t << '\t' << f.cable_adc;
  t << '\n';
  if (!t) throw InputError(txt_->path().string() + ": write failed (disk full?)");

  if (s.sensor_id >= grouper_.slots()) return;
  if (auto group = grouper_.add(s.sensor_id, s)) write_row(*group);
}

void SessionWriter::write_row(const protocol::CounterGroup& group) {
  row_.clear();
  const ImuSample& any = group.first();
  row_.push_back(any.t);
  ImuSample missing;
  missing.gyr.setConstant(kNaN);
  missing.acc.setConstant(kNaN);
  for (std::size_t i = 0; i < group.slots; ++i)
    append_imu_values(row_, group.samples[i] ? *group.samples[i] : missing, false, true, false);
  if (config_.wire.format == protocol::Format::kArmtrack) row_.push_back(any.cable_mm);
  row_.push_back(static_cast<double>(group.counter));
  for (std::size_t i = 0; i < group.slots; ++i)
    row_.push_back(group.samples[i] ? group.samples[i]->status : kNaN);
  csv_->row(row_);
  ++rows_;
}

void SessionWriter::commit() {
  if (auto group = grouper_.flush()) write_row(*group);
  csv_->commit();
  txt_->commit();
}

SessionDecoder::SessionDecoder(SessionPaths paths, std::uint64_t max_rows)
    : paths_(std::move(paths)), max_rows_(max_rows) {}

SessionDecoder::~SessionDecoder() = default;

void SessionDecoder::config(const SessionConfig& c) {
  if (c.max_rows > 0) max_rows_ = std::min(max_rows_, c.max_rows);
  if (!writer_) {
    config_ = c;
    writer_ = std::make_unique<SessionWriter>(paths_, c);
    decoder_.set_format(c.wire);
    return;
  }
  if (!(c.wire == config_->wire) || c.imu_count != config_->imu_count)
    throw InputError(c.port + ": the board's format changed within one session");
  config_->device = c.device;
}

void SessionDecoder::stream_start() {
  decoder_.discard_buffered();  // as io::Acquisition does: a continuing counter's gap is lost
}

void SessionDecoder::bytes(std::span<const std::uint8_t> b) {
  if (!writer_) return;
  frames_.clear();
  decoder_.feed(b, frames_);
  for (const auto& f : frames_) {
    if (static_cast<int>(f.sensor_id) >= config_->imu_count) continue;
    // A new counter of sensor 0 starts a row; stop at the limit.
    if (!last_counter_ || *last_counter_ != f.counter) {
      if (rows_.load() >= max_rows_) return;
      last_counter_ = f.counter;
      rows_.fetch_add(1);
    }
    writer_->add(protocol::to_imu_sample(f, config_->device, config_->wire.format), f);
  }
}

void SessionDecoder::commit() {
  if (!writer_) throw InputError(paths_.log.string() + ": no data: the log has no config record");
  writer_->commit();
}

LogReadResult decode_raw_log(const std::filesystem::path& log, SessionDecoder& session) {
  return read_raw_log(log, [&](const LogRecord& rec) {
    switch (rec.type) {
      case LogRecordType::kConfig:
        if (!rec.payload.empty())
          session.config(SessionConfig::from_json(
              std::string(rec.payload.begin(), rec.payload.end()), log.string()));
        break;
      case LogRecordType::kStreamStart:
        session.stream_start();
        break;
      case LogRecordType::kSerial:
        session.bytes(rec.payload);
        break;
    }
  });
}

}  // namespace armtrack::io
