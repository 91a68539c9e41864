// A SessionStore connection shared by the threads of one server (the I/O thread's token checks
// and dashboard API, say): every use holds its lock. A writer on another thread (a session's
// recorder) opens its own connection; the database serialises the two.
#pragma once

#include <mutex>
#include <string>
#include <utility>

#include "armtrack/store/session_store.hpp"

namespace armtrack::store {

class SharedStore {
 public:
  /// Opens its own connection (SessionStore(location); throws as that does).
  explicit SharedStore(const std::string& location) : store_(location) {}

  /// Runs f(SessionStore&) with the lock held; returns what f returns.
  template <typename F>
  decltype(auto) with(F&& f) {
    std::lock_guard lock(mutex_);
    return std::forward<F>(f)(store_);
  }

 private:
  std::mutex mutex_;
  SessionStore store_;
};

}  // namespace armtrack::store
