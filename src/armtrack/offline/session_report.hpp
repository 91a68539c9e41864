// A one-page printable HTML report of a stored session (`armtrack session export --format html`):
// patient code, date, plan, per-exercise metrics, inline SVG plots of the trial metrics and of the
// elbow angle over time, therapist notes. Self-contained: no script, no external resource.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "armtrack/live/replay_api.hpp"
#include "armtrack/store/session_store.hpp"

namespace armtrack::offline {

struct SessionReportInput {
  store::SessionRecord session;
  std::vector<train::TrialResult> trials;
  std::vector<store::Note> notes;  ///< the patient's notes; those of other sessions are left out
  /// The replayed poses for the elbow plot; empty with the reason in `replay_error`.
  std::shared_ptr<const live::SessionReplay> replay;
  std::string replay_error;
};

std::string session_report_html(const SessionReportInput& in);

}  // namespace armtrack::offline
