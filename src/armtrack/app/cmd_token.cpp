// `armtrack token add|list|revoke`: the access tokens of the session store (docs/access.md) —
// a role (patient, therapist, admin), a unique label, a patient for a patient token. The token
// is printed once, at `add`; the store keeps only its SHA-256.
#include <cstdio>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/store/session_store.hpp"

namespace armtrack::app {
namespace {

struct TokenOptions {
  std::string db;
  std::string role;
  std::string label;
  std::string patient;
};

int run_add(const TokenOptions& o) {
  store::SessionStore db(db_location(o.db));
  if (!o.patient.empty()) store::check_patient_code(o.patient);
  const std::string token = db.add_token(o.role, o.label, o.patient);
  std::printf("%s\n", token.c_str());
  std::fflush(stdout);
  std::fprintf(stderr,
               "armtrack token: %s token '%s'%s added; it is shown this once (the store keeps "
               "only its SHA-256)\n",
               o.role.c_str(), o.label.c_str(),
               o.patient.empty() ? "" : (" of patient " + o.patient).c_str());
  return 0;
}

int run_list(const TokenOptions& o) {
  store::SessionStore db(db_location(o.db));
  std::printf("%-24s %-9s %-16s %-20s %s\n", "label", "role", "patient", "created", "revoked");
  for (const store::AccessToken& t : db.tokens())
    std::printf("%-24s %-9s %-16s %-20s %s\n", t.label.c_str(), t.role.c_str(),
                t.patient.empty() ? "-" : t.patient.c_str(), t.created_at.c_str(),
                t.revoked_at.empty() ? "-" : t.revoked_at.c_str());
  return 0;
}

int run_revoke(const TokenOptions& o) {
  store::SessionStore db(db_location(o.db));
  db.revoke_token(o.label);
  std::printf("token '%s' revoked\n", o.label.c_str());
  return 0;
}

const Registration reg{
    "token", "Access tokens of the session store: add (printed once), list, revoke",
    [](CLI::App& sub) {
      auto o = std::make_shared<TokenOptions>();
      sub.require_subcommand(1);
      add_db_option(sub, o->db);
      sub.footer(
          "Roles: patient (the patient's own system and viewer, one patient), therapist (the "
          "dashboard, every\npatient), admin (a therapist who also manages tokens). See "
          "docs/access.md.");
      auto* add = sub.add_subcommand("add", "Make a token; prints it once on stdout");
      add->add_option("--role", o->role, "patient, therapist or admin")
          ->required()
          ->check(CLI::IsMember({"patient", "therapist", "admin"}));
      add->add_option("--label", o->label,
                      "Unique name of the token for lists and the audit log (letters, digits, "
                      "- _ . @; not a person's name)")
          ->required();
      add->add_option("--patient", o->patient,
                      "The patient a patient token belongs to (required with --role patient)");
      add_db_option(*add, o->db);
      auto* list = sub.add_subcommand("list", "List the tokens (labels and roles, never a token)");
      add_db_option(*list, o->db);
      auto* revoke = sub.add_subcommand("revoke", "Revoke a token (a running server notices within 5 s)");
      revoke->add_option("label", o->label, "Label of the token")->required();
      add_db_option(*revoke, o->db);
      return [o, add, list, revoke] {
        if (add->parsed()) return run_add(*o);
        if (list->parsed()) return run_list(*o);
        if (revoke->parsed()) return run_revoke(*o);
        throw UsageError("give add, list or revoke");
      };
    }};

}  // namespace
}  // namespace armtrack::app
