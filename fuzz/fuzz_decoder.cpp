// Fuzz target: the streaming frame decoder (docs/protocol.md), every format and encoding.
// Byte 0 chooses the wire format, byte 1 the chunk size the stream is fed in; the rest is the
// stream. Checks the decoder's accounting and that every frame it delivers re-encodes to bytes
// it decodes to the same frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/encoder.hpp"

using namespace armtrack::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const WireFormat wire{(data[0] & 1) ? Format::kThesis : Format::kArmtrack,
                        (data[0] & 2) ? Encoding::kAscii : Encoding::kBinary};
  const std::size_t chunk = 1 + data[1] % 64;
  const std::span<const std::uint8_t> stream(data + 2, size - 2);

  Decoder decoder(wire);
  std::vector<RawFrame> frames;
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    decoder.feed(stream.subspan(at, std::min(chunk, stream.size() - at)), frames);
  }
  decoder.finish(frames);
  const DecoderStats& st = decoder.stats();
  if (st.frames != frames.size() || st.bytes != stream.size() || st.bytes_skipped > st.bytes)
    std::abort();

  // Round trip: what was delivered re-encodes and decodes to itself (counters aside: the
  // decoder unwraps and renumbers them).
  Decoder again(wire);
  std::vector<RawFrame> back;
  std::vector<std::uint8_t> bytes(kMaxFrameSize);
  for (const RawFrame& f : frames) {
    const std::size_t n = encode(f, wire, bytes);
    if (n == 0) std::abort();
    const std::size_t before = back.size();
    again.feed(std::span<const std::uint8_t>(bytes.data(), n), back);
    if (back.size() != before + 1) std::abort();
    RawFrame a = f, b = back.back();
    a.counter = b.counter = 0;
    if (!(a == b)) std::abort();
  }
  return 0;
}
