// Property tests: long streams with random corruption. Every intact frame must come out, in
// order and bit-exact; every damaged frame must be counted; nothing else may come out.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/encoder.hpp"

using namespace armtrack::protocol;

namespace {

enum class Damage { kFlip, kDelete, kTruncate };

struct Corrupted {
  std::vector<std::uint8_t> bytes;
  std::vector<RawFrame> intact;  // what must come out, in order
  std::size_t damaged = 0;
};

RawFrame random_frame(std::mt19937_64& rng, std::uint32_t counter, bool armtrack) {
  std::uniform_int_distribution<int> inertial(-8192, 8191), temp(-2048, 2047), adc(0, 4095),
      status(0, 0xFFFF), id(0, 3);
  RawFrame f;
  f.counter = counter;
  f.status = static_cast<std::uint16_t>(status(rng) & status::kValidMask);
  for (auto& v : f.temp) v = static_cast<std::int16_t>(temp(rng));
  for (auto& v : f.accel) v = static_cast<std::int16_t>(inertial(rng));
  for (auto& v : f.gyro) v = static_cast<std::int16_t>(inertial(rng));
  if (armtrack) {
    f.sensor_id = 0;
    f.cable_adc = static_cast<std::uint16_t>(adc(rng));
  }
  (void)id;
  return f;
}

// `allowed`: the kinds of damage the format can detect; garbage is inserted between frames.
Corrupted make_stream(WireFormat w, std::size_t frames, double p_damage, double p_garbage,
                      const std::vector<Damage>& allowed, bool garbage_with_header,
                      std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> byte(0, 255);
  Corrupted c;
  const bool armtrack = w.format == Format::kArmtrack;
  for (std::size_t i = 0; i < frames; ++i) {
    // Counters start near the 16-bit wrap so unwrapping is exercised.
    const RawFrame f = random_frame(rng, static_cast<std::uint32_t>(65000 + i), armtrack);
    std::uint8_t buf[kMaxFrameSize];
    const std::size_t n = encode(f, w, buf);
    std::vector<std::uint8_t> b(buf, buf + n);
    const bool last = i + 1 == frames;  // the last frame stays intact (loss needs a successor)
    if (!last && u(rng) < p_damage) {
      const Damage d = allowed[static_cast<std::size_t>(rng() % allowed.size())];
      if (d == Damage::kFlip) {
        const std::size_t k = rng() % b.size();
        b[k] = static_cast<std::uint8_t>(b[k] ^ (1u << (rng() % 8)));
      } else if (d == Damage::kDelete) {
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(rng() % b.size()));
      } else {
        b.resize(2 + rng() % (b.size() - 2));  // (a lone "A" could restore a next header)
      }
      ++c.damaged;
    } else {
      RawFrame want = f;
      c.intact.push_back(want);
    }
    c.bytes.insert(c.bytes.end(), b.begin(), b.end());
    if (u(rng) < p_garbage) {
      const int len = 1 + static_cast<int>(rng() % 40);
      for (int k = 0; k < len; ++k) {
        auto g = static_cast<std::uint8_t>(byte(rng));
        // (Garbage ending in a header byte could legitimately restore the header of a next
        // frame whose own header was damaged; keep the bookkeeping of the test unambiguous.)
        if ((!garbage_with_header || k + 1 == len) && g == kHeader) g = '?';
        c.bytes.push_back(g);
      }
    }
  }
  return c;
}

std::vector<RawFrame> decode_in_random_chunks(Decoder& d, const std::vector<std::uint8_t>& s,
                                              std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<RawFrame> out;
  for (std::size_t p = 0; p < s.size();) {
    const std::size_t n = std::min<std::size_t>(s.size() - p, rng() % 97);
    d.feed({s.data() + p, n}, out);
    p += n;
  }
  d.finish(out);
  return out;
}

void expect_exact(const Corrupted& c, const std::vector<RawFrame>& got, bool thesis) {
  for (std::size_t i = 0; i < std::min(got.size(), c.intact.size()); ++i)
    ASSERT_EQ(got[i].counter, c.intact[i].counter) << "first difference at frame " << i;
  ASSERT_EQ(got.size(), c.intact.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    RawFrame want = c.intact[i];
    if (thesis) want.counter = static_cast<std::uint32_t>(i);
    ASSERT_EQ(got[i], want) << "frame " << i;
  }
}

// Thesis format: frames are numbered on arrival, so compare values. Every decoded frame must be
// one of the intact ones, in order (none wrong); a good frame right before damage may be given
// up (the decoder accepts a frame found while out of sync only if the next header follows).
void expect_subsequence(const Corrupted& c, const std::vector<RawFrame>& got) {
  std::size_t j = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    RawFrame g = got[i];
    while (j < c.intact.size()) {
      RawFrame want = c.intact[j++];
      want.counter = g.counter;
      if (want == g) break;
      ASSERT_LT(j, c.intact.size()) << "decoded frame " << i << " is not an intact frame";
    }
  }
  EXPECT_GE(static_cast<double>(got.size()), 0.995 * static_cast<double>(c.intact.size()));
}

}  // namespace

// The armtrack format detects everything: bit flips anywhere, deletions, truncation, garbage
// that contains header bytes.
TEST(DecoderProperty, ArmtrackBinaryAnyCorruption) {
  const WireFormat w{Format::kArmtrack, Encoding::kBinary};
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Corrupted c = make_stream(
        w, 20000, 0.05, 0.02, {Damage::kFlip, Damage::kDelete, Damage::kTruncate}, true, seed);
    Decoder d(w);
    const auto got = decode_in_random_chunks(d, c.bytes, seed);
    expect_exact(c, got, false);
    EXPECT_EQ(d.stats().lost_frames, c.damaged);
    EXPECT_EQ(d.stats().counter_restarts, 0u);
    EXPECT_EQ(got.back().counter, 65000u + 20000u - 1u);
  }
}

TEST(DecoderProperty, ArmtrackAsciiAnyCorruption) {
  const WireFormat w{Format::kArmtrack, Encoding::kAscii};
  for (std::uint64_t seed = 11; seed <= 13; ++seed) {
    const Corrupted c = make_stream(
        w, 10000, 0.05, 0.02, {Damage::kFlip, Damage::kDelete, Damage::kTruncate}, true, seed);
    Decoder d(w);
    const auto got = decode_in_random_chunks(d, c.bytes, seed);
    expect_exact(c, got, false);
    EXPECT_EQ(d.stats().lost_frames, c.damaged);
  }
}

// The thesis format has no CRC: a flipped bit inside a value (or, in ASCII, a dropped digit)
// is undetectable by design. What it must survive: truncated frames, garbage between frames,
// and (binary) dropped bytes — without ever emitting a wrong frame. Lost frames are an
// estimate from the skipped bytes.
TEST(DecoderProperty, ThesisBinaryDetectableCorruption) {
  const WireFormat w{Format::kThesis, Encoding::kBinary};
  for (std::uint64_t seed = 21; seed <= 23; ++seed) {
    const Corrupted c =
        make_stream(w, 20000, 0.05, 0.0, {Damage::kDelete, Damage::kTruncate}, false, seed);
    Decoder d(w);
    const auto got = decode_in_random_chunks(d, c.bytes, seed);
    expect_subsequence(c, got);
    EXPECT_NEAR(static_cast<double>(d.stats().lost_frames), static_cast<double>(c.damaged),
                0.2 * static_cast<double>(c.damaged));
  }
}

TEST(DecoderProperty, ThesisAsciiTruncationAndGarbage) {
  const WireFormat w{Format::kThesis, Encoding::kAscii};
  for (std::uint64_t seed = 31; seed <= 33; ++seed) {
    const Corrupted c = make_stream(w, 10000, 0.05, 0.02, {Damage::kTruncate}, false, seed);
    Decoder d(w);
    const auto got = decode_in_random_chunks(d, c.bytes, seed);
    expect_subsequence(c, got);
    EXPECT_GE(d.stats().resyncs, c.damaged);
  }
}

// Pure noise must never produce a frame of the CRC-protected format, and must not crash or
// read out of bounds (the test runs under the sanitizers when built with them).
TEST(DecoderProperty, RandomNoiseYieldsNoArmtrackFrames) {
  std::mt19937_64 rng(99);
  std::vector<std::uint8_t> noise(2'000'000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  for (Encoding en : {Encoding::kBinary, Encoding::kAscii}) {
    Decoder d({Format::kArmtrack, en});
    const auto got = decode_in_random_chunks(d, noise, 5);
    EXPECT_TRUE(got.empty());
    EXPECT_EQ(d.stats().bytes_skipped, noise.size());
  }
}
