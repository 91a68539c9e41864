// `armtrack session rebuild`: a stored session's trials recreated from its raw log, the source of
// truth — a live run's .atlog through the live replay path (live::replay_raw_log, the same pose
// chain) and the exercise engine with the session's plan, seed, pose window and the patient's
// controls; an offline session's IMU CSV through offline::rescore. See docs/store.md.
#pragma once

#include <vector>

#include "armtrack/store/session_store.hpp"
#include "armtrack/train/trial_result.hpp"

namespace armtrack::app {

struct RebuiltSession {
  std::vector<train::TrialResult> trials;
  std::string sha256;  ///< of the raw log as read
};

/// Throws InputError when the raw log is missing, its SHA-256 differs from the stored one, or it
/// cannot be replayed.
RebuiltSession rebuild_session(const store::SessionRecord& session,
                               const std::vector<store::SessionControl>& controls);

}  // namespace armtrack::app
