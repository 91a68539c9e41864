// Who sent a request to the live server (docs/streaming.md, 'Security model'): the role of the
// token shown, the token's label, and for a patient's token the patient's pseudonymous code.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace armtrack::live {

/// patient: the patient's own system and viewer; therapist: the dashboard, every patient;
/// admin: a therapist who also manages tokens.
enum class Role { patient, therapist, admin };

struct Principal {
  Role role = Role::patient;
  std::string label;         ///< the token's label, for logs and the audit log (never the token)
  std::string patient_code;  ///< for a patient token: the patient it belongs to; may be empty
};

inline std::string_view role_name(Role r) {
  switch (r) {
    case Role::patient: return "patient";
    case Role::therapist: return "therapist";
    case Role::admin: return "admin";
  }
  return "patient";
}

inline std::optional<Role> role_from_name(std::string_view name) {
  if (name == "patient") return Role::patient;
  if (name == "therapist") return Role::therapist;
  if (name == "admin") return Role::admin;
  return std::nullopt;
}

/// patient < therapist < admin: whether `have` may do what `need` may.
inline bool role_at_least(Role have, Role need) {
  return static_cast<int>(have) >= static_cast<int>(need);
}

/// True for the therapist and admin roles (the dashboard, other patients' data).
inline bool is_clinician(Role r) { return r == Role::therapist || r == Role::admin; }

}  // namespace armtrack::live
