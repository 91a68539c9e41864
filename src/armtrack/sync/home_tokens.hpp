// The clinic server's home-system tokens until the store's access tokens serve it: a file of
// "CODE TOKEN" lines (a patient's pseudonymous code, then its home system's token of at least 16
// characters; '#' starts a comment). Kept in memory as SHA-256 digests; the lookup is what
// live::ServerConfig::authenticate wants (docs/clinic.md, 'Tokens').
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string_view>

#include "armtrack/live/principal.hpp"

namespace armtrack::sync {

using Authenticate = std::function<std::optional<live::Principal>(std::string_view token)>;

/// Reads the file; throws InputError naming the line that is wrong.
Authenticate read_home_tokens(const std::filesystem::path& path);

}  // namespace armtrack::sync
