#include "armtrack/sync/background_sync.hpp"

#include <exception>

namespace armtrack::sync {

BackgroundSync::BackgroundSync(std::string db, UploadOptions options)
    : db_(std::move(db)), options_(std::move(options)) {
  auto outer_stop = options_.stop;
  options_.stop = [this, outer_stop] {
    std::lock_guard lock(mutex_);
    return stop_ || (outer_stop && outer_stop());
  };
  thread_ = std::thread([this] { loop(); });
}

BackgroundSync::~BackgroundSync() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void BackgroundSync::kick() {
  {
    std::lock_guard lock(mutex_);
    ++kicks_;
  }
  cv_.notify_all();
}

void BackgroundSync::loop() {
  while (true) {
    std::uint64_t asked = 0;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || kicks_ > passes_; });
      if (stop_) return;
      asked = kicks_;
    }
    SyncReport report;
    try {
      store::SessionStore home(db_);
      report = sync_sessions(home, options_);
    } catch (const std::exception& e) {
      report.error = e.what();
      if (options_.log) options_.log(e.what());
    }
    {
      std::lock_guard lock(mutex_);
      last_ = report;
      passes_ = asked;
    }
    cv_.notify_all();
  }
}

SyncReport BackgroundSync::finish(std::chrono::milliseconds wait) {
  std::uint64_t target = 0;
  {
    std::lock_guard lock(mutex_);
    target = ++kicks_;
  }
  cv_.notify_all();
  {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, wait, [&] { return passes_ >= target; });
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  return last_;
}

}  // namespace armtrack::sync
