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
  EXPECT_NE(res.tail_error.find("CRC mismatch"), std::string::npos) << res.tail_error;
  EXPECT_NE(res.tail_error.find(path.string() + ": offset "), std::string::npos);
  EXPECT_LT(res.records, 6u);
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
