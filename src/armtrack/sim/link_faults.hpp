// Fault injection on the emulated board's serial link (the bytes to the PC): bursts of garbage,
// dropped bytes, a stalled device, a disconnect of the radio link and windows of baud mismatch,
// each every `every_s` seconds; plus the ledger that checks a recording against the emulator's
// frame observer (sent = recorded + lost, every intact frame kept). Time s. See
// docs/acquisition.md, 'Link faults'.
#pragma once

#include <cstdint>
#include <deque>
#include <random>
#include <set>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "armtrack/core/sample.hpp"
#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/device_codec.hpp"
#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::sim {

enum class LinkFault { kGarbageBursts, kDropBytes, kStall, kDisconnect, kBaudMismatch };
/// "garbage-bursts", "drop-bytes", "stall", "disconnect", "baud-mismatch".
const char* to_string(LinkFault f);
/// Parses one of the names above; throws UsageError naming the valid ones.
LinkFault parse_link_fault(const std::string& name);

struct LinkFaultSettings {
  std::vector<LinkFault> faults;   ///< none: the injector passes bytes through untouched
  double every_s = 10.0;           ///< period of each fault; the first at start_s + every_s / 2
  double start_s = 0.0;            ///< no fault before (e.g. let the PC negotiate first)
  std::size_t garbage_bytes = 64;  ///< a burst: 1..garbage_bytes random bytes
  std::size_t drop_bytes = 8;      ///< a drop: 1..drop_bytes consecutive bytes
  double stall_s = 1.5;            ///< the device sends nothing, then what it held at once
  double mismatch_s = 0.3;         ///< bytes garbled as at a wrong bit rate
  std::uint64_t seed = 1;
  bool keep_frame_sets = false;  ///< keep on_wire() and touched() (for a ledger; grows)
};

struct LinkFaultStats {
  std::uint64_t garbage_bursts = 0, bytes_inserted = 0;
  std::uint64_t drops = 0, bytes_deleted = 0;
  std::uint64_t stalls = 0, disconnects = 0, mismatches = 0, bytes_garbled = 0;
  std::uint64_t frames_on_wire = 0;  ///< whole frames in the bytes handed to the injector
  std::uint64_t frames_touched = 0;  ///< of those, frames a fault changed (not intact)
};

/// One line: "N garbage bursts (B bytes), … ; T of W frames on the wire touched".
std::string summary(const LinkFaultStats& s);

/// A frame's identity in a recording: sensor, stream (counts the counter going back, i.e. a
/// restart of the board's counter) and counter.
using FrameKey = std::tuple<int, int, std::uint32_t>;

/// Numbers streams per sensor: a counter lower than that sensor's previous one starts a new one.
class StreamNumbering {
 public:
  FrameKey key(int sensor, std::uint32_t counter);

 private:
  std::uint32_t last_[protocol::kMaxSensors] = {};
  int stream_[protocol::kMaxSensors] = {};
  bool seen_[protocol::kMaxSensors] = {};
};

/// Applies the faults to the byte stream to the PC, on the emulator's thread.
class LinkFaultInjector {
 public:
  explicit LinkFaultInjector(LinkFaultSettings settings);
  bool active() const { return !settings_.faults.empty(); }
  /// True once per period when the radio link should be dropped now (kDisconnect).
  bool disconnect_due(double elapsed_s);
  /// Applies garbage, drops, mismatch and stall to `bytes` (the clean bytes the board's link
  /// would send at `elapsed_s`, in `wire` format); what a stall holds is appended later.
  void process(std::vector<std::uint8_t>& bytes, double elapsed_s, protocol::WireFormat wire);
  const LinkFaultStats& stats() const { return stats_; }
  /// Frames a fault changed, and all frames handed to the link (if keep_frame_sets).
  const std::set<FrameKey>& touched() const { return touched_; }
  const std::set<FrameKey>& on_wire() const { return on_wire_; }

 private:
  bool due(LinkFault f, double elapsed_s, double& next);
  void track_frames(std::span<const std::uint8_t> clean, protocol::WireFormat wire);

  LinkFaultSettings settings_;
  std::mt19937_64 rng_;
  std::uint32_t garble_state_ = 12345;
  double next_garbage_, next_drop_, next_stall_, next_disconnect_, next_mismatch_;
  double stall_until_ = -1, mismatch_until_ = -1;
  std::vector<std::uint8_t> held_;  // bytes a stall holds back
  // Which clean bytes a fault changed: a byte (lo == hi) or the gap between lo and hi = lo + 1.
  std::deque<std::pair<std::uint64_t, std::uint64_t>> marks_;
  std::uint64_t offset_ = 0;  // clean bytes seen so far
  protocol::Decoder decoder_;
  std::vector<protocol::RawFrame> frames_;
  StreamNumbering streams_;
  std::set<FrameKey> touched_, on_wire_;
  LinkFaultStats stats_;
};

/// What the link garbles when the two ends disagree on the bit rate: framing errors, lost and
/// mangled bytes. Deterministic for a given `state`.
void garble(std::vector<std::uint8_t>& bytes, std::uint32_t& state);

/// The emulator's frames against a recording of them.
struct LinkFaultLedger {
  std::uint64_t sent = 0;           ///< frames the board sent (its frame observer)
  std::uint64_t recorded = 0;       ///< samples recorded that match a sent frame exactly
  std::uint64_t not_sent = 0;       ///< recorded samples matching no sent frame (must be 0)
  std::uint64_t lost_between = 0;   ///< sent, not recorded, between two recorded frames
  std::uint64_t lost_at_edges = 0;  ///< sent before the first / after the last recorded frame
  std::uint64_t lost_off_wire = 0;  ///< of lost_between: never on the wire (radio link down)
  /// Of lost_between: on the wire and untouched by any fault — lost by the PC (0 unless it
  /// reconnected and discarded what came while it renegotiated).
  std::uint64_t intact_lost = 0;
  std::uint64_t duplicates = 0;  ///< a frame recorded twice (must be 0)
  /// Sampled by the board but never sent (its UART buffer was full), between two recorded
  /// frames: the decoder counts these as lost too (the counter advanced).
  std::uint64_t dropped_on_board = 0;
  /// Counter values between two recorded frames the board neither sent nor dropped: it was not
  /// streaming (stopped while the PC renegotiated after a reconnect; its counter is its clock
  /// and runs on). The decoder counts these as lost too.
  std::uint64_t not_streamed = 0;
};

/// `sent` from the frame observer (with the device settings in force), `recorded` in order
/// of arrival, `injector` with keep_frame_sets; `dropped` the frames the board could not send
/// (VirtualDevice::on_dropped).
LinkFaultLedger reconcile(
    const std::vector<std::pair<protocol::RawFrame, protocol::DeviceConfig>>& sent,
    const std::vector<ImuSample>& recorded, const LinkFaultInjector& injector,
    const std::vector<protocol::RawFrame>& dropped = {});

}  // namespace armtrack::sim
