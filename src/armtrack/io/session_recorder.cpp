#include "armtrack/io/session_recorder.hpp"

#include <string>

#include "armtrack/core/error.hpp"

namespace armtrack::io {

SessionRecorder::SessionRecorder(const AcquisitionSettings& settings, const SessionPaths& paths,
                                 const SessionConfig& config, std::uint64_t max_rows)
    : paths_(paths), acquisition_(settings), tap_(paths, config, max_rows) {
  tap_.attach(acquisition_);
}

SessionRecorder::~SessionRecorder() {
  acquisition_.stop();  // no callback may reach the tap once it is gone
}

void SessionRecorder::start() {
  try {
    acquisition_.start();
  } catch (...) {
    tap_.discard();
    throw;
  }
}

bool SessionRecorder::done() const {
  return tap_.full() || tap_.failed() || acquisition_.state() == LinkState::kFailed;
}

void SessionRecorder::stop() {
  acquisition_.stop();
  tap_.close();
}

void SessionRecorder::finish() {
  if (tap_.failed()) {
    throw InputError(tap_.error() + "; recording stopped (" + std::to_string(tap_.rows()) +
                     " samples kept in " + paths_.log.string() +
                     "; `armtrack convert` turns it into CSV)");
  }
  if (acquisition_.state() == LinkState::kFailed && !tap_.full()) {
    throw InputError(acquisition_.error() + " (" + std::to_string(tap_.rows()) +
                     " samples kept in " + paths_.log.string() +
                     "; `armtrack convert` turns it into CSV)");
  }
  tap_.commit();
}

}  // namespace armtrack::io
