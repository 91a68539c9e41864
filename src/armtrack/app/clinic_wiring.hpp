// The store side of a live run for one patient (`serve`/`demo --patient`, docs/access.md): the
// session token is the patient's, the store's access tokens authenticate, /dashboard* needs a
// therapist, /api/clinic/ answers from the store and the run's training, and the patient's
// newest untaken prescribed plan is the first session's unless --plan was given.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "armtrack/app/store_recorder.hpp"
#include "armtrack/live/live_session.hpp"
#include "armtrack/store/shared_store.hpp"

namespace armtrack::app {

struct ClinicWiring {
  std::shared_ptr<store::SharedStore> store;  ///< the I/O thread's connection
  /// The run's training once started (the dashboard's live panel); null before.
  std::shared_ptr<std::atomic<live::LiveTraining*>> training;
  /// The prescribed plan the first session plays (picked up, not given by --plan).
  std::optional<store::PrescribedPlan> plan;
  /// For the start line: "plan 3 prescribed by dr-k on …", or empty.
  std::string plan_note() const;
};

/// Completes `settings` for `patient` (server auth, gate, clinic API; the prescribed plan unless
/// `plan_given`) and tells `recorder` which prescribed plan to mark taken. Throws InputError for
/// a prescribed plan that no longer parses.
ClinicWiring wire_clinic(live::LiveSessionSettings& settings, const std::string& db,
                         const std::string& patient, bool plan_given, StoreRecorder& recorder);

}  // namespace armtrack::app
