// The home system's clinic-sync flags, shared by `armtrack sync` and `serve`/`demo --sync-to`:
// the server, its token (flag, file or ARMTRACK_SYNC_TOKEN) and the certificate to trust.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <fstream>
#include <string>

#include "armtrack/core/error.hpp"
#include "armtrack/sync/uploader.hpp"

namespace armtrack::app {

struct SyncFlags {
  std::string to;
  std::string token;
  std::string token_file;
  std::string ca;
};

/// `prefix`: "" for `armtrack sync` (--to, --token …), "sync-" for serve/demo (--sync-to …).
inline void add_sync_options(CLI::App& sub, SyncFlags& f, const std::string& prefix) {
  sub.add_option("--" + (prefix.empty() ? std::string("to") : prefix + "to"), f.to,
                 "Clinic server to upload finished sessions to: https://HOST[:PORT] "
                 "(docs/clinic.md)");
  sub.add_option("--" + prefix + "token", f.token,
                 "This home system's token at the clinic (or --" + prefix +
                     "token-file, or ARMTRACK_SYNC_TOKEN)");
  sub.add_option("--" + prefix + "token-file", f.token_file, "File holding the token");
  sub.add_option("--" + (prefix.empty() ? std::string("ca") : prefix + "ca"), f.ca,
                 "The clinic's certificate (or its CA), PEM, for a self-signed clinic; default: "
                 "the system's CAs. An untrusted certificate is refused");
}

/// The upload options of the flags (UsageError when the token is missing).
inline sync::UploadOptions sync_upload_options(const SyncFlags& f, const std::string& prefix) {
  sync::UploadOptions u;
  u.remote = f.to;
  u.token = f.token;
  if (u.token.empty() && !f.token_file.empty()) {
    std::ifstream in(f.token_file);
    if (!in) throw InputError(f.token_file + ": cannot read the sync token");
    std::getline(in, u.token);
  }
  if (u.token.empty())
    if (const char* t = std::getenv("ARMTRACK_SYNC_TOKEN")) u.token = t;
  if (u.token.empty())
    throw UsageError("--" + prefix + "to needs a token (--" + prefix + "token, --" + prefix +
                     "token-file or ARMTRACK_SYNC_TOKEN)");
  u.ca_file = f.ca;
  return u;
}

}  // namespace armtrack::app
