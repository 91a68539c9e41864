// The therapist's side of a server over a session store (docs/access.md): the store's access
// tokens authenticate, /dashboard* needs a therapist, /api/clinic/ and /api/replay/ answer from
// the store. Mounted by a live run for one patient (`serve`/`demo --patient`: the session token
// is the patient's, the dashboard follows the run's training, the patient's newest untaken
// prescribed plan is the first session's unless --plan was given) and by `clinic serve` (no
// live session).
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/app/store_recorder.hpp"
#include "armtrack/live/clinic_api.hpp"
#include "armtrack/live/live_session.hpp"
#include "armtrack/offline/session_replay.hpp"
#include "armtrack/store/shared_store.hpp"

namespace armtrack::app {

struct TherapistSide {
  std::shared_ptr<store::SharedStore> store;  ///< the I/O thread's connection
  std::shared_ptr<offline::SessionReplayCache> replays;  ///< behind /api/replay/
};

/// Sets `server`'s authenticator (the store's access tokens) and the /dashboard gate, and adds
/// the dashboard API (`api`, its store filled in) and the replay API to `routes`.
TherapistSide mount_therapist_side(live::ServerConfig& server, std::vector<live::ApiRoute>& routes,
                                   const std::string& db, live::ClinicApi api);

struct ClinicWiring {
  TherapistSide side;
  /// The run's training once started (the dashboard's live panel); null before.
  std::shared_ptr<std::atomic<live::LiveTraining*>> training;
  /// The prescribed plan the first session plays (picked up, not given by --plan).
  std::optional<store::PrescribedPlan> plan;
  /// For the start line: "plan 3 prescribed by dr-k on …", or empty.
  std::string plan_note() const;
};

/// Completes `settings` for `patient` (the therapist's side with the run's live session; the
/// prescribed plan unless `plan_given`) and tells `recorder` which prescribed plan to mark taken.
/// Throws InputError for a prescribed plan that no longer parses.
ClinicWiring wire_clinic(live::LiveSessionSettings& settings, const std::string& db,
                         const std::string& patient, bool plan_given, StoreRecorder& recorder);

}  // namespace armtrack::app
