// ServerConfig::authenticate over the session store's access tokens (docs/access.md): the
// token's SHA-256 looked up in access_tokens, the answer cached for a few seconds (a revoked
// token stops working within that time). Thread-safe; the cache holds hashes, never tokens.
#pragma once

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "armtrack/live/principal.hpp"
#include "armtrack/store/shared_store.hpp"

namespace armtrack::live {

class StoreAuthenticator {
 public:
  using Clock = std::chrono::steady_clock;
  explicit StoreAuthenticator(std::shared_ptr<store::SharedStore> store,
                              std::chrono::milliseconds cache_for = std::chrono::seconds(5));

  /// The principal of a valid token; nullopt for an unknown or revoked one (or when the store
  /// cannot be read: refused, never let through).
  std::optional<Principal> operator()(std::string_view token);

  /// Lookups that reached the database (tests).
  std::size_t lookups() const;

 private:
  struct Entry {
    std::optional<Principal> who;
    Clock::time_point until;
  };
  std::shared_ptr<store::SharedStore> store_;
  std::chrono::milliseconds cache_for_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Entry> cache_;  ///< by the token's SHA-256
  std::size_t lookups_ = 0;
};

}  // namespace armtrack::live
