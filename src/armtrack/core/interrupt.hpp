// The process-wide stop request (SIGINT/SIGTERM): one flag, set by the signal handler and
// checked by the input readers and every long-running loop. See docs/design.md, 'Input limits'.
#pragma once

#include <string>

#include "armtrack/core/error.hpp"

namespace armtrack {

/// The stop request arrived while a command was working; exit code 130.
class Interrupted : public InputError {
 public:
  using InputError::InputError;
};

/// Installs SIGINT/SIGTERM handlers that set the flag; without SA_RESTART, so a blocking
/// system call (open of a FIFO, read of a pipe) returns EINTR and its caller sees the flag.
void install_interrupt_handlers();
/// Sets the flag (async-signal-safe; also for tests).
void request_interrupt() noexcept;
/// Clears the flag (tests).
void clear_interrupt() noexcept;
bool interrupt_requested() noexcept;
/// Throws Interrupted("interrupted while <what>") when the flag is set.
void throw_if_interrupted(const std::string& what);

}  // namespace armtrack
