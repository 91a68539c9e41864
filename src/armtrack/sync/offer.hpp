// What a home system offers a clinic server for one finished session (docs/clinic.md, 'Upload
// protocol'): the patient (pseudonymous code, side, arm lengths), the session record, its trials
// and controls, and its raw log's size and SHA-256 — as JSON. No local path leaves the machine.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "armtrack/store/session_store.hpp"

namespace armtrack::sync {

struct Offer {
  store::Patient patient;          ///< code, side, lengths (no device, no file paths)
  store::SessionRecord session;    ///< raw_log empty; calibration: the file's name only
  std::vector<train::TrialResult> trials;
  std::vector<store::SessionControl> controls;
  std::string sha256;              ///< of the raw log, 64 lower-case hex digits
  std::int64_t log_bytes = 0;      ///< the raw log's size
};

/// The offer of a stored session (reads its trials and controls; the log's size from the file).
/// Throws InputError when the raw log is missing or its SHA-256 is not the stored one.
Offer make_offer(store::SessionStore& store, const store::SessionRecord& session,
                 bool check_sha256 = true);

std::string offer_to_json(const Offer& offer);
/// Throws InputError naming what is wrong (a one-line message for the HTTP answer).
Offer offer_from_json(const std::string& text);

/// What identifies the session wherever it is stored: its log's SHA-256, its engine session in
/// that log and its start ("SHA/N/2026-01-01T10:00:00Z").
std::string origin_key(const Offer& offer);

/// True for 64 lower-case hex digits.
bool is_sha256_hex(const std::string& text);

}  // namespace armtrack::sync
