// The therapist dashboard's API (docs/access.md, "Dashboard API"): /api/clinic/… over a session
// store — patients, progress, sessions and trials, notes, the prescribed plan, and the live
// session of this server (status, instruction to the patient). Independent of LiveSession, so a
// clinic server can mount it; clinicians only (403 otherwise); every read of a patient's data
// is written to the audit log.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "armtrack/live/server.hpp"
#include "armtrack/store/shared_store.hpp"

namespace armtrack::live {

/// Longest instruction a therapist can send, characters (bytes of UTF-8).
inline constexpr std::size_t kMaxInstructionChars = 200;

struct ClinicApi {
  std::shared_ptr<store::SharedStore> store;
  /// The patient of this server's live session; empty when there is none (a clinic server).
  std::string live_patient;
  /// Why this server has no live session at all (the clinic server: "no live session on the
  /// clinic server"), said by `me` and `live` for the dashboard's live panel; empty on a
  /// patient's server.
  std::string no_live_session;
  /// The live session's training as a therapist follows it (LiveTraining::live_json); nullopt
  /// while none runs.
  std::function<std::optional<nlohmann::json>()> live_status;
  /// Shows `text` from `from` (a token label) in the patient's view; false while none runs.
  std::function<bool(const std::string& text, const std::string& from)> instruct;
};

/// The route: answers paths under /api/clinic/ and leaves every other path to the next route.
ApiRoute clinic_api_route(ClinicApi api);

}  // namespace armtrack::live
