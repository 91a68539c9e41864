#include "armtrack/core/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace armtrack {
namespace {
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void on_stop_signal(int) { g_interrupted.store(true); }
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking calls return EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void request_interrupt() noexcept {
  g_interrupted.store(true);
}

void clear_interrupt() noexcept {
  g_interrupted.store(false);
}

bool interrupt_requested() noexcept {
  return g_interrupted.load();
}

void throw_if_interrupted(const std::string& what) {
  if (g_interrupted.load()) throw Interrupted("interrupted while " + what);
}

}  // namespace armtrack
