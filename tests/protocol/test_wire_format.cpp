// Encoder/decoder round trips, the exact bytes of each format, and the device codec's scales.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "armtrack/core/units.hpp"
#include "armtrack/protocol/crc16.hpp"
#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/device_codec.hpp"
#include "armtrack/protocol/encoder.hpp"

using namespace armtrack;
using namespace armtrack::protocol;

namespace {

RawFrame example() {
  RawFrame f;
  f.counter = 513;
  f.sensor_id = 1;
  f.status = 0x4002;
  f.temp = {-12, 0, 2047};
  f.accel = {0, -397, 3965};
  f.gyro = {-4095, 1365, 7};
  f.cable_adc = 3099;
  return f;
}

std::string encode_text(const RawFrame& f, WireFormat w) {
  std::uint8_t buf[kMaxFrameSize];
  const std::size_t n = encode(f, w, buf);
  return std::string(reinterpret_cast<const char*>(buf), n);
}

std::vector<std::uint8_t> encode_bytes(const RawFrame& f, WireFormat w) {
  std::uint8_t buf[kMaxFrameSize];
  const std::size_t n = encode(f, w, buf);
  return {buf, buf + n};
}

}  // namespace

TEST(Crc16, CheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc16_ccitt(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0x29B1);
}

TEST(Encoder, ThesisAsciiText) {
  EXPECT_EQ(encode_text(example(), {Format::kThesis, Encoding::kAscii}),
            "A,16386,-12,0,2047,0,-397,3965,-4095,1365,7,Z\r\n");
}

TEST(Encoder, ArmtrackAsciiTextCarriesCrcOfTheFields) {
  const std::string s = encode_text(example(), {Format::kArmtrack, Encoding::kAscii});
  const std::string body = "1,513,16386,-12,0,2047,0,-397,3965,-4095,1365,7,3099,";
  ASSERT_EQ(s.substr(0, 2 + body.size()), "A," + body);
  char crc[8];
  std::snprintf(crc, sizeof crc, "%04X",
                crc16_ccitt(reinterpret_cast<const std::uint8_t*>(body.data()), body.size()));
  EXPECT_EQ(s, "A," + body + crc + ",Z\r\n");
}

TEST(Encoder, BinaryLayouts) {
  const auto t = encode_bytes(example(), {Format::kThesis, Encoding::kBinary});
  ASSERT_EQ(t.size(), kThesisBinarySize);
  EXPECT_EQ(t.front(), 'A');
  EXPECT_EQ(t.back(), 'Z');
  EXPECT_EQ(t[1], 0x40);  // status big-endian
  EXPECT_EQ(t[2], 0x02);
  EXPECT_EQ(t[3], 0xFF);  // TempX = -12 = 0xFFF4
  EXPECT_EQ(t[4], 0xF4);
  const auto a = encode_bytes(example(), {Format::kArmtrack, Encoding::kBinary});
  ASSERT_EQ(a.size(), kArmtrackBinarySize);
  EXPECT_EQ(a[1], 1);     // sensor id
  EXPECT_EQ(a[2], 0x02);  // counter 513 = 0x0201
  EXPECT_EQ(a[3], 0x01);
  EXPECT_EQ(a[24], 3099 >> 8);
  EXPECT_EQ(a[25], 3099 & 0xFF);
  EXPECT_EQ(crc16_ccitt(a.data() + 1, 25), (a[26] << 8) | a[27]);
  EXPECT_EQ(a.back(), 'Z');
}

TEST(Encoder, TooSmallBufferGivesZero) {
  std::uint8_t buf[10];
  EXPECT_EQ(encode(example(), {Format::kArmtrack, Encoding::kBinary}, buf), 0u);
  EXPECT_EQ(encode(example(), {Format::kThesis, Encoding::kAscii}, buf), 0u);
}

TEST(Decoder, RoundTripEveryFormatByteByByte) {
  for (Format fm : {Format::kThesis, Format::kArmtrack}) {
    for (Encoding en : {Encoding::kAscii, Encoding::kBinary}) {
      const WireFormat w{fm, en};
      std::vector<std::uint8_t> stream;
      std::vector<RawFrame> sent;
      for (int i = 0; i < 50; ++i) {
        RawFrame f = example();
        f.counter = static_cast<std::uint32_t>(65530 + i);  // wraps on the wire
        f.gyro[0] = static_cast<std::int16_t>(i * 100 - 2500);
        if (fm == Format::kThesis) f.sensor_id = 0, f.cable_adc = 0;
        const auto b = encode_bytes(f, w);
        stream.insert(stream.end(), b.begin(), b.end());
        sent.push_back(f);
      }
      Decoder d(w);
      std::vector<RawFrame> got;
      for (std::uint8_t b : stream) d.feed({&b, 1}, got);
      ASSERT_EQ(got.size(), sent.size()) << to_string(fm) << " " << to_string(en);
      for (std::size_t i = 0; i < got.size(); ++i) {
        RawFrame want = sent[i];
        // Thesis frames are numbered on arrival; armtrack counters are unwrapped past 65535.
        if (fm == Format::kThesis) want.counter = static_cast<std::uint32_t>(i);
        EXPECT_EQ(got[i], want) << i;
      }
      EXPECT_EQ(d.stats().lost_frames, 0u);
      EXPECT_EQ(d.stats().bytes_skipped, 0u);
      EXPECT_EQ(got.back().counter, fm == Format::kArmtrack ? 65579u : 49u);
    }
  }
}

TEST(Decoder, SkipsMenuTextAndCountsCounterGaps) {
  const WireFormat w{Format::kArmtrack, Encoding::kBinary};
  std::vector<std::uint8_t> s;
  const std::string text = "OK start\r\nA,ARMTRACK Z\r\n";
  s.insert(s.end(), text.begin(), text.end());
  for (std::uint32_t c : {10u, 11u, 14u, 15u}) {
    RawFrame f = example();
    f.counter = c;
    const auto b = encode_bytes(f, w);
    s.insert(s.end(), b.begin(), b.end());
  }
  Decoder d(w);
  std::vector<RawFrame> got;
  d.feed(s, got);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(d.stats().lost_frames, 2u);
  EXPECT_EQ(d.stats().bytes_skipped, text.size());
  EXPECT_EQ(d.stats().resyncs, 1u);
}

TEST(Decoder, RejectsOutOfRangeFields) {
  RawFrame bad_temp = example(), bad_status = example();
  bad_temp.temp[0] = 3000;     // not a 12-bit value
  bad_status.status = 0x0100;  // a reserved bit
  for (const RawFrame& f : {bad_temp, bad_status}) {
    for (Encoding en : {Encoding::kAscii, Encoding::kBinary}) {
      Decoder d({Format::kThesis, en});
      std::vector<RawFrame> got;
      d.feed(encode_bytes(f, {Format::kThesis, en}), got);
      d.finish(got);
      EXPECT_TRUE(got.empty());
    }
  }
}

TEST(DeviceCodec, ThesisScalesAndSignConvention) {
  RawFrame f;
  f.counter = 200;
  f.accel = {0, 0, -397};  // §3.4.3: an up axis reads −397 at rest
  f.gyro = {0, 0, 1365};   // §3.4.3: 100 °/s about z reads 1365
  f.temp = {69, 69, 69};   // 69 LSB / 6.88 = 10.03 °C above 25 °C
  f.cable_adc = 11 + 355;  // 10 mm at 35.5 LSB/mm
  DeviceConfig c;
  const ImuSample s = to_imu_sample(f, c, Format::kArmtrack);
  EXPECT_NEAR(s.acc.z(), 397 * 2.522e-3 * units::kStandardGravity, 1e-9);
  EXPECT_NEAR(s.acc.z(), 9.81, 0.01);
  EXPECT_NEAR(units::rad_to_deg(s.gyr.z()), 100.0, 0.01);
  EXPECT_NEAR(s.temp_c, 25.0 + 69 / 6.88, 1e-12);
  EXPECT_NEAR(s.cable_mm, 10.0, 1e-12);
  EXPECT_NEAR(s.t, 200 * 0.01038, 1e-12);
  EXPECT_TRUE(std::isnan(to_imu_sample(f, c, Format::kThesis).cable_mm));
  c.gyro_range = GyroRange::kDps75;
  EXPECT_NEAR(units::rad_to_deg(to_imu_sample(f, c, Format::kArmtrack).gyr.z()), 1365 * 0.01832,
              1e-9);
}

TEST(DeviceCodec, QuantiseAndSaturate) {
  EXPECT_EQ(accel_to_lsb(units::kStandardGravity), -397 + 0);  // round(−396.51) = −397
  EXPECT_EQ(accel_to_lsb(20 * units::kStandardGravity), -3965);
  EXPECT_EQ(gyro_to_lsb(units::deg_to_rad(100), GyroRange::kDps300), 1365);
  EXPECT_EQ(gyro_to_lsb(units::deg_to_rad(500), GyroRange::kDps300), 4095);
  EXPECT_EQ(gyro_to_lsb(units::deg_to_rad(-100), GyroRange::kDps75), -4095);
  EXPECT_EQ(temp_to_lsb(25.0), 0);
  EXPECT_EQ(temp_to_lsb(35.0), 69);
  EXPECT_EQ(temp_to_lsb(1000.0), 2047);
  EXPECT_EQ(cable_to_adc(-5), 0);
  EXPECT_EQ(cable_to_adc(10), 366);
  EXPECT_EQ(cable_to_adc(500), 4095);
}

// Found by fuzz_decoder: a frame only the end of the stream confirms was counted in the stats but
// dropped by finish(); now finish() delivers it, and every counted frame is delivered.
TEST(Decoder, FinishDeliversWhatItCountsInEveryFormat) {
  for (Format fmt : {Format::kThesis, Format::kArmtrack}) {
    for (Encoding en : {Encoding::kAscii, Encoding::kBinary}) {
      const WireFormat wire{fmt, en};
      std::vector<std::uint8_t> stream;
      for (std::uint32_t k = 0; k < 3; ++k) {
        RawFrame f;
        f.counter = k;
        f.temp = {100, 100, 100};
        f.gyro = {static_cast<std::int16_t>(k), 2, 3};
        const auto bytes = encode_bytes(f, wire);
        stream.insert(stream.end(), bytes.begin(), bytes.end());
      }
      Decoder d(wire);
      std::vector<RawFrame> got;
      d.feed(stream, got);
      d.finish(got);
      EXPECT_EQ(got.size(), d.stats().frames) << static_cast<int>(fmt) << static_cast<int>(en);
      EXPECT_EQ(got.size(), 3u) << static_cast<int>(fmt) << static_cast<int>(en);
    }
  }
}
