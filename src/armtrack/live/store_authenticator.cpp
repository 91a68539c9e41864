#include "armtrack/live/store_authenticator.hpp"

#include <exception>

namespace armtrack::live {

namespace {
/// Most cached answers; past it the cache starts again (a flood of wrong tokens cannot grow it).
constexpr std::size_t kMaxCached = 1024;
}  // namespace

StoreAuthenticator::StoreAuthenticator(std::shared_ptr<store::SharedStore> store,
                                       std::chrono::milliseconds cache_for)
    : store_(std::move(store)), cache_for_(cache_for) {}

std::optional<Principal> StoreAuthenticator::operator()(std::string_view token) {
  if (token.empty()) return std::nullopt;
  const std::string hash = store::sha256_hex(token);
  const auto now = Clock::now();
  {
    std::lock_guard lock(mutex_);
    if (const auto it = cache_.find(hash); it != cache_.end() && it->second.until > now)
      return it->second.who;
  }
  std::optional<Principal> who;
  try {
    const auto found =
        store_->with([&](store::SessionStore& db) { return db.find_token(token); });
    if (found) {
      if (const auto role = role_from_name(found->role))
        who = Principal{*role, found->label, found->patient};
    }
  } catch (const std::exception&) {
    return std::nullopt;  // not cached: the next request asks again
  }
  std::lock_guard lock(mutex_);
  ++lookups_;
  if (cache_.size() >= kMaxCached) cache_.clear();
  cache_[hash] = {who, now + cache_for_};
  return who;
}

std::size_t StoreAuthenticator::lookups() const {
  std::lock_guard lock(mutex_);
  return lookups_;
}

}  // namespace armtrack::live
