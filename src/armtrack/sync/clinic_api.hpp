// The clinic server's upload API (docs/clinic.md, 'Upload protocol'): an ApiRoute of
// live::Server under /api/sync/. A home system offers a finished session (sync/offer.hpp); the
// server answers "stored" (it has it, or has its raw log and stores it now) or "upload from byte
// N"; the raw log then arrives in chunks, is verified against its SHA-256 and kept as
// DATA_DIR/logs/CODE/SHA.atlog (names are pseudonymous codes and hashes only). The home system
// also fetches the newest plan a therapist prescribed here and acknowledges it ('Plans from the
// clinic').
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/live/server.hpp"
#include "armtrack/store/session_store.hpp"

namespace armtrack::sync {

/// The most bytes a log chunk (PUT) may have, and an offer (POST) may have.
inline constexpr std::size_t kMaxChunkBytes = 4u << 20;
inline constexpr std::size_t kMaxOfferBytes = 8u << 20;
/// The largest raw log accepted (a day of four IMUs at the full link rate is about 1 GB).
inline constexpr std::int64_t kMaxLogBytes = std::int64_t{16} << 30;

struct ClinicSyncConfig {
  store::SessionStore* store = nullptr;  ///< used only from the server's I/O thread
  std::filesystem::path data_dir;        ///< logs/ and incoming/ go here
  std::function<void(const std::string&)> log;  ///< one line per stored session / refusal
};

class ClinicSync {
 public:
  /// Creates DATA_DIR/logs and DATA_DIR/incoming; throws InputError when it cannot.
  explicit ClinicSync(ClinicSyncConfig config);

  /// The route: an answer for paths under /api/sync/, empty for others.
  std::optional<live::ApiResponse> operator()(const live::ApiRequest& request);

  /// The body rules live::ServerConfig::api_bodies needs for this route (octet-stream chunks up
  /// to kMaxChunkBytes, JSON offers up to kMaxOfferBytes).
  static std::vector<live::ApiBodyRule> body_rules();

  /// Where a patient's verified log is kept, and its partial upload.
  std::filesystem::path log_path(const std::string& code, const std::string& sha256,
                                 store::LogFormat format) const;
  std::filesystem::path partial_path(const std::string& code, const std::string& sha256) const;

 private:
  live::ApiResponse offer(const std::string& code, const live::ApiRequest& request);
  live::ApiResponse next_plan(const std::string& code);
  live::ApiResponse plan_delivered(const std::string& code, const live::ApiRequest& req);
  live::ApiResponse log_status(const std::string& code, const std::string& sha256);
  live::ApiResponse put_chunk(const std::string& code, const std::string& sha256,
                              const live::ApiRequest& request);
  std::optional<std::filesystem::path> complete_log(const std::string& code,
                                                    const std::string& sha256) const;

  ClinicSyncConfig cfg_;
};

}  // namespace armtrack::sync
