#include "armtrack/protocol/counter_grouper.hpp"

#include <stdexcept>
#include <utility>

namespace armtrack::protocol {

bool CounterGroup::complete() const {
  for (std::size_t i = 0; i < slots; ++i)
    if (!samples[i]) return false;
  return true;
}

const ImuSample& CounterGroup::first() const {
  for (std::size_t i = 0; i < slots; ++i)
    if (samples[i]) return *samples[i];
  throw std::logic_error("CounterGroup::first() of an empty group");
}

CounterGrouper::CounterGrouper(std::size_t slots) {
  if (slots < 1 || slots > static_cast<std::size_t>(kMaxSensors))
    throw std::invalid_argument("CounterGrouper: slots must be 1..4");
  pending_.slots = slots;
}

bool CounterGrouper::empty() const {
  for (std::size_t i = 0; i < pending_.slots; ++i)
    if (pending_.samples[i]) return false;
  return true;
}

std::optional<CounterGroup> CounterGrouper::flush() {
  if (empty()) return std::nullopt;
  CounterGroup closed = pending_;
  for (auto& s : pending_.samples) s.reset();
  return closed;
}

std::optional<CounterGroup> CounterGrouper::add(std::size_t slot, const ImuSample& sample) {
  if (slot >= pending_.slots) throw std::out_of_range("CounterGrouper: slot out of range");
  std::optional<CounterGroup> closed;
  if (!empty() && pending_.counter != sample.counter) closed = flush();
  if (pending_.samples[slot]) ++duplicates_;
  pending_.counter = sample.counter;
  pending_.samples[slot] = sample;
  if (!closed && pending_.complete()) closed = flush();
  return closed;
}

}  // namespace armtrack::protocol
