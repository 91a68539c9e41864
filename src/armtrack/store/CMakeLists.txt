# The session store (docs/store.md): patients, sessions, trials and notes in SQLite (embedded
# default) or PostgreSQL (a clinic server), one schema and one interface. Above train/ and io/,
# below live/ (whose dashboard API and token checks read it) and app/ (which records sessions
# through live/training_observer.hpp).
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
armtrack_module(store armtrack::train armtrack::io armtrack::core SQLite::SQLite3 PkgConfig::LIBPQ
  OpenSSL::Crypto nlohmann_json::nlohmann_json)
