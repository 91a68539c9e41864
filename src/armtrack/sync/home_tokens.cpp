#include "armtrack/sync/home_tokens.hpp"

#include <openssl/evp.h>

#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "armtrack/core/error.hpp"
#include "armtrack/store/session_store.hpp"

namespace armtrack::sync {
namespace {

std::string digest(std::string_view token) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(token.data(), token.size(), md, &len, EVP_sha256(), nullptr);
  return std::string(reinterpret_cast<const char*>(md), len);
}

}  // namespace

Authenticate read_home_tokens(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot read the home tokens");
  auto tokens = std::make_shared<std::map<std::string, live::Principal>>();
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string code, token, extra;
    if (!(words >> code)) continue;
    const std::string where = path.string() + ":" + std::to_string(n) + ": ";
    if (!(words >> token) || (words >> extra))
      throw InputError(where + "a line is CODE TOKEN");
    try {
      store::check_patient_code(code);
    } catch (const std::exception& e) {
      throw InputError(where + e.what());
    }
    if (token.size() < 16) throw InputError(where + "a token has at least 16 characters");
    if (!tokens->emplace(digest(token), live::Principal{live::Role::patient, "home-" + code, code})
             .second)
      throw InputError(where + "this token is given twice");
  }
  if (tokens->empty()) throw InputError(path.string() + ": no home tokens in it");
  return [tokens](std::string_view token) -> std::optional<live::Principal> {
    const auto it = tokens->find(digest(token));
    if (it == tokens->end()) return std::nullopt;
    return it->second;
  };
}

}  // namespace armtrack::sync
