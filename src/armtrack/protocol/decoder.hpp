// Streaming frame decoder with resynchronisation and lost-frame counting.
// See docs/protocol.md, 'Decoder'.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::protocol {

struct DecoderStats {
  std::uint64_t bytes = 0;             ///< bytes fed
  std::uint64_t frames = 0;            ///< good frames delivered
  std::uint64_t bytes_skipped = 0;     ///< bytes not part of a good frame
  std::uint64_t resyncs = 0;           ///< stretches of skipped bytes (each a loss of sync)
  std::uint64_t crc_errors = 0;        ///< header, length and footer right but CRC wrong
  std::uint64_t lost_frames = 0;       ///< frames missing between good ones (see header comment)
  std::uint64_t counter_restarts = 0;  ///< counter jumped back (device reset): not counted lost
};

class Decoder {
 public:
  explicit Decoder(WireFormat format = {});

  /// Decodes what `bytes` completes and appends the good frames to `out` (never clears it).
  /// Returns the number of frames appended.
  std::size_t feed(std::span<const std::uint8_t> bytes, std::vector<RawFrame>& out);

  /// End of the stream: appends to `out` the frames only the end confirms (the last one, which no
  /// further sync byte follows) and counts what is left in the buffer (a truncated frame) as
  /// skipped. Returns the number of frames appended.
  std::size_t finish(std::vector<RawFrame>& out);
  /// Forgets buffered bytes and the counter history (e.g. after the device was told to
  /// (re)start streaming); statistics are kept.
  void reset();
  /// Forgets only the buffered bytes: a new stream from a board whose counter may continue
  /// (a reconnect): a forward jump then counts as lost frames, a counter that went back as a
  /// restart. A gap of more than half the 16-bit counter range cannot be told from a restart.
  void discard_buffered();
  /// Forgets only the counter history, so the next frame of each sensor counts no loss.
  void reset_counters();
  /// Switches format; implies reset().
  void set_format(WireFormat format);

  WireFormat format() const { return format_; }
  const DecoderStats& stats() const { return stats_; }

 private:
  // Tries to read one frame at p (n bytes available). Returns its length, 0 if p does not start
  // a good frame, or -1 if more bytes are needed to decide.
  long try_frame(const std::uint8_t* p, std::size_t n, RawFrame& f);
  std::size_t process(bool final, std::vector<RawFrame>& out);
  void deliver(RawFrame& f, std::vector<RawFrame>& out);
  void skip(std::size_t n);
  void end_skip();

  WireFormat format_;
  DecoderStats stats_;
  std::vector<std::uint8_t> buf_;    // unprocessed tail (< kMaxFrameSize after feed) + new bytes
  std::uint64_t skip_run_ = 0;       // bytes skipped since the last good frame
  std::size_t last_frame_size_ = 0;  // for the thesis-format loss estimate
  std::uint32_t next_seq_ = 0;       // thesis-format numbering
  std::array<bool, kMaxSensors> seen_{};
  std::array<std::uint32_t, kMaxSensors> last_counter_{};
};

}  // namespace armtrack::protocol
