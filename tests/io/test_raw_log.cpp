// The crash-safe raw log and the session files written from it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "armtrack/core/error.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/raw_log.hpp"
#include "armtrack/io/recording.hpp"
#include "armtrack/protocol/encoder.hpp"
#include "testing.hpp"

using namespace armtrack;

namespace {

std::vector<std::uint8_t> frames(std::uint32_t first, int n) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < n; ++i) {
    protocol::RawFrame f;
    f.counter = first + static_cast<std::uint32_t>(i);
    f.accel = {0, 0, -397};
    f.gyro = {static_cast<std::int16_t>(i), 0, 0};
    f.cable_adc = 3099;
    std::uint8_t b[protocol::kMaxFrameSize];
    const std::size_t len = protocol::encode(f, {}, b);
    out.insert(out.end(), b, b + len);
  }
  return out;
}

io::SessionConfig config() {
  io::SessionConfig c;
  c.segments = {""};
  c.port = "/dev/test";
  return c;
}

std::vector<io::LogRecord> read_all(const std::filesystem::path& p, io::LogReadResult* res,
                                    std::vector<std::vector<std::uint8_t>>* payloads) {
  std::vector<io::LogRecord> recs;
  *res = io::read_raw_log(p, [&](const io::LogRecord& r) {
    recs.push_back(r);
    payloads->emplace_back(r.payload.begin(), r.payload.end());
  });
  return recs;
}

}  // namespace

TEST(RawLog, RoundTripAndCutAnywhere) {
  armtrack::testing::TempDir dir;
  const auto path = dir / "s.atlog";
  {
    io::RawLogWriter w(path);
    w.config(config().to_json());
    w.stream_start(5);
    for (int i = 0; i < 20; ++i) w.serial(frames(static_cast<std::uint32_t>(i * 3), 3), 1000u * i);
  }
  io::LogReadResult res;
  std::vector<std::vector<std::uint8_t>> payloads;
  auto recs = read_all(path, &res, &payloads);
  EXPECT_TRUE(res.tail_error.empty()) << res.tail_error;
  ASSERT_EQ(recs.size(), 23u);  // empty config + config + start + 20 serial
  EXPECT_EQ(recs[2].type, io::LogRecordType::kStreamStart);
  EXPECT_EQ(recs[2].host_ns, 5u);
  EXPECT_EQ(recs[22].host_ns, 19000u);
  EXPECT_EQ(payloads[22], frames(57, 3));

  // A crash can cut the file at any byte: everything before the cut still reads.
  const auto size = std::filesystem::file_size(path);
  std::uint64_t last_records = 0;
  for (std::uintmax_t cut = 8; cut < size; cut += 7) {
    const auto cut_path = dir / "cut.atlog";
    std::filesystem::copy_file(path, cut_path, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(cut_path, cut);
    io::LogReadResult r;
    std::vector<std::vector<std::uint8_t>> p;
    read_all(cut_path, &r, &p);
    EXPECT_GE(r.records, last_records);
    last_records = r.records;
    if (r.valid_bytes != cut) {
      EXPECT_NE(r.tail_error.find("truncated"), std::string::npos) << r.tail_error;
      EXPECT_NE(r.tail_error.find("offset " + std::to_string(r.valid_bytes)), std::string::npos);
    }
  }
}

TEST(RawLog, CorruptRecordIsReportedWithItsOffset) {
  armtrack::testing::TempDir dir;
  const auto path = dir / "s.atlog";
  {
    io::RawLogWriter w(path);
    for (int i = 0; i < 5; ++i) w.serial(frames(0, 2), 0);
  }
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x55');
  }
  io::LogReadResult res;
  std::vector<std::vector<std::uint8_t>> p;
  read_all(path, &res, &p);
  // The damaged record is skipped, the reader resynchronises on the next one.
  EXPECT_TRUE(res.tail_error.empty()) << res.tail_error;
  EXPECT_NE(res.damage.find("CRC mismatch"), std::string::npos) << res.damage;
  EXPECT_NE(res.damage.find(path.string() + ": offset "), std::string::npos);
  EXPECT_EQ(res.damaged_regions, 1u);
  EXPECT_EQ(res.records, 5u);  // of 6 (the empty config + 5 serial)
  // Not a log at all: one clear error.
  std::ofstream(dir / "x.atlog") << "hello";
  try {
    io::read_raw_log(dir / "x.atlog", [](const io::LogRecord&) {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not an armtrack raw log"), std::string::npos);
  }
}

TEST(SessionDecoder, WritesCsvAndThesisTextWithALimit) {
  armtrack::testing::TempDir dir;
  const auto paths = io::session_paths(dir / "rec.csv");
  EXPECT_EQ(paths.csv, dir / "rec.csv");
  EXPECT_EQ(paths.txt, dir / "rec.txt");
  EXPECT_EQ(paths.log, dir / "rec.atlog");
  io::SessionDecoder s(paths, 25);
  s.config(config());
  s.stream_start();
  const auto bytes = frames(100, 30);
  s.bytes(std::span(bytes).first(100));
  s.bytes(std::span(bytes).subspan(100));
  EXPECT_EQ(s.rows(), 25u);
  EXPECT_FALSE(std::filesystem::exists(paths.csv));  // nothing until commit
  s.commit();
  const auto csv = io::read_csv(paths.csv);
  ASSERT_EQ(csv.rows(), 25u);
  EXPECT_EQ(csv.columns, (std::vector<std::string>{"t", "gx", "gy", "gz", "ax", "ay", "az", "temp",
                                                   "cable_mm", "counter", "status"}));
  EXPECT_DOUBLE_EQ(csv.at(0, 0), 100 * 0.01038);
  EXPECT_NEAR(csv.at(0, csv.index("az")), 9.81, 0.01);
  EXPECT_DOUBLE_EQ(csv.at(24, csv.index("counter")), 124);
  std::ifstream txt(paths.txt);
  std::string header, row;
  std::getline(txt, header);
  std::getline(txt, row);
  EXPECT_EQ(header,
            "Sample\tSensor\tStatus\tTempX\tTempY\tTempZ\tAccelX\tAccelY\tAccelZ\tPitch\tRoll\tYaw"
            "\tCable");
  EXPECT_EQ(row, "100\t0\t0\t0\t0\t0\t0\t0\t-397\t0\t0\t0\t3099");
}

TEST(SessionWriter, TwoImusOneRowPerCounterAndALostFrameLeftEmpty) {
  armtrack::testing::TempDir dir;
  const auto paths = io::session_paths(dir / "two");
  io::SessionConfig c = config();
  c.imu_count = 2;
  c.segments = {"upper_arm", "forearm"};
  io::SessionWriter w(paths, c);
  const auto add = [&](std::uint32_t counter, std::uint8_t sensor) {
    protocol::RawFrame f;
    f.counter = static_cast<std::uint16_t>(counter);
    f.sensor_id = sensor;
    ImuSample s;
    s.counter = counter;
    s.sensor_id = sensor;
    s.t = counter * 0.01;
    s.gyr.setConstant(sensor + 1.0);
    w.add(s, f);
  };
  add(1, 0);
  add(1, 1);
  EXPECT_EQ(w.rows(), 1u);  // complete: written at once
  add(2, 0);                // counter 2 of the forearm is lost
  add(3, 0);
  EXPECT_EQ(w.rows(), 2u);
  add(3, 1);
  add(4, 1);  // the last counter, upper arm lost, closed by commit()
  w.commit();
  const auto csv = io::read_csv(paths.csv);
  ASSERT_EQ(csv.rows(), 4u);
  const auto counter = csv.index("counter"), up = csv.index("upper_arm.gx"),
             fore = csv.index("forearm.gx");
  EXPECT_DOUBLE_EQ(csv.at(1, counter), 2);
  EXPECT_DOUBLE_EQ(csv.at(1, up), 1.0);
  EXPECT_TRUE(std::isnan(csv.at(1, fore)));
  EXPECT_DOUBLE_EQ(csv.at(2, fore), 2.0);
  EXPECT_DOUBLE_EQ(csv.at(3, counter), 4);
  EXPECT_DOUBLE_EQ(csv.at(3, 0), 0.04);  // t of the sample that came
  EXPECT_TRUE(std::isnan(csv.at(3, up)));
}

namespace {

// A log like `record` writes for 5 s: the config, stream start, then 482 frames, one serial
// record each. Returns each record's file offset.
std::vector<std::size_t> write_482_sample_log(const std::filesystem::path& path) {
  {
    io::RawLogWriter w(path);
    w.config(config().to_json());
    w.stream_start(0);
    for (std::uint32_t i = 0; i < 482; ++i) w.serial(frames(i, 1), 1000u * i);
  }
  std::vector<std::size_t> offsets;
  std::size_t p = 8;
  io::read_raw_log(path, [&](const io::LogRecord& r) {
    offsets.push_back(p);
    p += 9 + r.payload.size() + (r.type == io::LogRecordType::kConfig ? 0 : 8);
  });
  return offsets;
}

std::uint64_t samples_in(const std::filesystem::path& log, io::LogReadResult* res) {
  io::SessionDecoder s(io::session_paths(log.parent_path() / "out"));
  *res = io::decode_raw_log(log, s);
  return s.rows();
}

}  // namespace

// The probe's case (issue 15): one flipped bit in the length field of sample record 100 of a
// 482-sample log. Whether the length grows past the end of the file (it read as a cut-off tail:
// 97 samples kept), grows within it or shrinks (CRC mismatch), the reader skips exactly that record
// and keeps the other 481 samples, and reports the skipped bytes.
TEST(RawLog, FlippedLengthBitSkipsOnlyThatRecord) {
  armtrack::testing::TempDir dir;
  const auto clean = dir / "clean.atlog";
  const auto offsets = write_482_sample_log(clean);
  ASSERT_EQ(offsets.size(), 3u + 482u);  // empty config, config, start, samples
  io::LogReadResult ok;
  ASSERT_EQ(samples_in(clean, &ok), 482u);
  const std::size_t rec = offsets[3 + 100];
  const std::size_t rec_size = offsets[3 + 101] - rec;
  for (int bit : {2, 9, 17, 22, 30}) {  // length bits: small, larger, past the file, > 16 MiB
    SCOPED_TRACE("bit " + std::to_string(bit));
    const auto bad = dir / "bad.atlog";
    std::filesystem::copy_file(clean, bad, std::filesystem::copy_options::overwrite_existing);
    {
      std::fstream f(bad, std::ios::in | std::ios::out | std::ios::binary);
      f.seekg(static_cast<std::streamoff>(rec + static_cast<std::size_t>(bit / 8)));
      const char c = static_cast<char>(f.get() ^ (1 << (bit % 8)));
      f.seekp(static_cast<std::streamoff>(rec + static_cast<std::size_t>(bit / 8)));
      f.put(c);
    }
    io::LogReadResult res;
    EXPECT_EQ(samples_in(bad, &res), 481u) << res.damage << res.tail_error;
    EXPECT_TRUE(res.tail_error.empty()) << res.tail_error;
    EXPECT_EQ(res.records, ok.records - 1);
    EXPECT_EQ(res.damaged_regions, 1u);
    EXPECT_EQ(res.skipped_bytes, rec_size);
    EXPECT_NE(res.damage.find("offset " + std::to_string(rec) + ": "), std::string::npos)
        << res.damage;
    EXPECT_NE(res.damage.find("skipped " + std::to_string(rec_size) + " bytes"),
              std::string::npos)
        << res.damage;
  }
  // A genuine cut inside the last record is still a cut-off tail, not damage.
  const auto cut = dir / "cut.atlog";
  std::filesystem::copy_file(clean, cut);
  std::filesystem::resize_file(cut, std::filesystem::file_size(clean) - 3);
  io::LogReadResult res;
  EXPECT_EQ(samples_in(cut, &res), 481u);
  EXPECT_EQ(res.damaged_regions, 0u);
  EXPECT_NE(res.tail_error.find("truncated"), std::string::npos) << res.tail_error;
}
