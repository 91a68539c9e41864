// Groups the frames of several IMUs by the device's sample counter into multi-segment samples
// (incomplete when a frame was lost). See docs/protocol.md, 'armtrack format'.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "armtrack/core/sample.hpp"
#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::protocol {

/// The samples of one sample counter, one slot per IMU (empty: that IMU's frame was lost).
struct CounterGroup {
  std::uint32_t counter = 0;
  std::size_t slots = 0;
  std::array<std::optional<ImuSample>, kMaxSensors> samples;

  bool complete() const;
  /// The sample of the lowest filled slot (a closed group has at least one).
  const ImuSample& first() const;
};

class CounterGrouper {
 public:
  /// `slots`: IMUs per counter, 1..kMaxSensors.
  explicit CounterGrouper(std::size_t slots);

  /// Puts `sample` into `slot` (< slots). Returns the group this closes: the pending one if
  /// `sample` has another counter (then incomplete), or the group `sample` completes.
  /// A second sample for a filled slot of the same counter replaces it (counted in duplicates()).
  std::optional<CounterGroup> add(std::size_t slot, const ImuSample& sample);
  /// Closes the pending group, if any (at the end of a stream).
  std::optional<CounterGroup> flush();

  std::size_t slots() const { return pending_.slots; }
  std::uint64_t duplicates() const { return duplicates_; }

 private:
  bool empty() const;

  CounterGroup pending_;
  std::uint64_t duplicates_ = 0;
};

}  // namespace armtrack::protocol
