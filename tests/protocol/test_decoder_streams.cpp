// A new stream on the same decoder (a reconnect): discard_buffered() keeps the counter history,
// so frames missed while the link was down count as lost, and a counter that went back counts
// as a restart; reset() forgets both.
#include <gtest/gtest.h>

#include <vector>

#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/encoder.hpp"

using namespace armtrack::protocol;

namespace {

const WireFormat kBinary{Format::kArmtrack, Encoding::kBinary};

std::vector<std::uint8_t> frames(std::uint32_t first, std::uint32_t last) {
  std::vector<std::uint8_t> out;
  for (std::uint32_t c = first; c <= last; ++c) {
    RawFrame f;
    f.counter = c;
    std::uint8_t buf[kMaxFrameSize];
    const std::size_t n = encode(f, kBinary, buf);
    out.insert(out.end(), buf, buf + n);
  }
  return out;
}

std::size_t feed(Decoder& d, const std::vector<std::uint8_t>& bytes) {
  std::vector<RawFrame> out;
  return d.feed(bytes, out);
}

}  // namespace

TEST(DecoderStreams, ACounterThatContinuesAfterAReconnectCountsTheGapLost) {
  Decoder d(kBinary);
  auto first = frames(1, 100);
  first.resize(first.size() - 7);  // the link dropped inside frame 100
  EXPECT_EQ(feed(d, first), 99u);
  d.discard_buffered();
  EXPECT_EQ(feed(d, frames(151, 200)), 50u);
  EXPECT_EQ(d.stats().lost_frames, 51u);  // 100..150
  EXPECT_EQ(d.stats().counter_restarts, 0u);
}

TEST(DecoderStreams, ACounterThatWentBackAfterAReconnectIsARestartNotALoss) {
  Decoder d(kBinary);
  EXPECT_EQ(feed(d, frames(1, 500)), 500u);
  d.discard_buffered();
  EXPECT_EQ(feed(d, frames(1, 50)), 50u);
  EXPECT_EQ(d.stats().lost_frames, 0u);
  EXPECT_EQ(d.stats().counter_restarts, 1u);
}

TEST(DecoderStreams, ResetForgetsTheCounterHistory) {
  Decoder d(kBinary);
  EXPECT_EQ(feed(d, frames(1, 100)), 100u);
  d.reset();
  EXPECT_EQ(feed(d, frames(151, 200)), 50u);
  EXPECT_EQ(d.stats().lost_frames, 0u);
}
