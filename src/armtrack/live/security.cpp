#include "armtrack/live/security.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <openssl/crypto.h>
#include <openssl/rand.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <set>
#include <stdexcept>
#include <vector>

namespace armtrack::live {

std::string random_token(int bytes) {
  std::vector<unsigned char> raw(static_cast<std::size_t>(bytes));
  if (RAND_bytes(raw.data(), bytes) != 1) throw std::runtime_error("no random bytes from OpenSSL");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(raw.size() * 2);
  for (unsigned char b : raw) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 0xf]);
  }
  return out;
}

bool secrets_equal(std::string_view a, std::string_view b) {
  // The length of a token is not secret (it is fixed); only its content is.
  if (a.size() != b.size()) return false;
  return CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

bool is_loopback_address(std::string_view address) {
  if (address == "localhost" || address == "::1" || address == "[::1]") return true;
  return address.substr(0, 4) == "127.";
}

std::optional<std::string> percent_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex(text[i + 1]);
      const int lo = hex(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+') {
      c = ' ';
    }
    if (c == '\0') return std::nullopt;
    out.push_back(c);
  }
  return out;
}

std::optional<std::string> query_parameter(std::string_view target, std::string_view name) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    std::string_view pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == name) {
      return eq == std::string_view::npos ? std::string() : percent_decode(pair.substr(eq + 1));
    }
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return std::nullopt;
}

std::optional<std::string> cookie_value(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const auto semi = header.find(';');
    std::string_view item = header.substr(0, semi);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    const auto eq = item.find('=');
    if (eq != std::string_view::npos && item.substr(0, eq) == name) {
      return std::string(item.substr(eq + 1));
    }
    if (semi == std::string_view::npos) break;
    header = header.substr(semi + 1);
  }
  return std::nullopt;
}

std::optional<std::string> safe_request_path(std::string_view target) {
  std::string_view raw = target.substr(0, target.find_first_of("?#"));
  auto path = percent_decode(raw);
  if (!path || path->empty() || path->front() != '/') return std::nullopt;
  if (path->find('\\') != std::string::npos) return std::nullopt;
  std::size_t start = 1;
  while (start <= path->size()) {
    const auto end = path->find('/', start);
    const std::string_view seg = std::string_view(*path).substr(
        start, end == std::string::npos ? std::string::npos : end - start);
    if (seg == ".." || seg == ".") return std::nullopt;
    if (seg.empty() && end != std::string::npos) return std::nullopt;  // "//"
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return path;
}

namespace {

/// Length of the well-formed UTF-8 sequence of a printable code point (≥ U+00A0) at `p`, or 0.
std::size_t printable_utf8_length(const unsigned char* p, std::size_t left) {
  const unsigned char c = p[0];
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xbf;  // range of the second byte
  if (c >= 0xc2 && c <= 0xdf) {
    n = 2;
    if (c == 0xc2) lo = 0xa0;  // U+0080..U+009F are C1 control codes
  } else if (c >= 0xe0 && c <= 0xef) {
    n = 3;
    if (c == 0xe0) lo = 0xa0;  // overlong
    if (c == 0xed) hi = 0x9f;  // surrogates
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4;
    if (c == 0xf0) lo = 0x90;
    if (c == 0xf4) hi = 0x8f;
  } else {
    return 0;
  }
  if (left < n || p[1] < lo || p[1] > hi) return 0;
  for (std::size_t i = 2; i < n; ++i) {
    if (p[i] < 0x80 || p[i] > 0xbf) return 0;
  }
  return n;
}

}  // namespace

std::string printable(std::string_view text, std::size_t max_bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  const std::size_t shown = std::min(text.size(), max_bytes);
  out.reserve(shown + 16);
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  for (std::size_t i = 0; i < shown; ++i) {
    const unsigned char c = bytes[i];
    if (c == '\\') {
      out += "\\\\";
    } else if (c >= 0x20 && c < 0x7f) {
      out.push_back(static_cast<char>(c));
    } else if (const std::size_t n = c >= 0x80 ? printable_utf8_length(bytes + i, shown - i) : 0) {
      out.append(text.substr(i, n));
      i += n - 1;
    } else {
      out += "\\x";
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 0xf]);
    }
  }
  if (shown < text.size()) out += "...(" + std::to_string(text.size()) + " bytes)";
  return out;
}

std::optional<unsigned> parse_decimate(std::string_view text) {
  unsigned v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  if (v < 1 || v > 1000) return std::nullopt;
  return v;
}

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) {
    return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  });
  return out;
}

/// "host" as it appears in an origin: an IPv6 address in brackets.
std::string origin_host(const std::string& host) {
  if (host.find(':') != std::string::npos && host.front() != '[') return "[" + host + "]";
  return host;
}

}  // namespace

std::vector<std::string> default_allowed_origins(const std::string& listen_address,
                                                 std::uint16_t port, bool tls) {
  std::set<std::string> hosts{"127.0.0.1", "localhost", "[::1]"};
  const std::string listen = lower(listen_address);
  const bool wildcard = listen.empty() || listen == "0.0.0.0" || listen == "::" || listen == "[::]";
  if (!wildcard) hosts.insert(origin_host(listen));
  if (wildcard) {
    ifaddrs* list = nullptr;
    if (::getifaddrs(&list) == 0) {
      for (ifaddrs* a = list; a; a = a->ifa_next) {
        if (!a->ifa_addr || !(a->ifa_flags & IFF_UP)) continue;
        char buf[INET6_ADDRSTRLEN] = {};
        if (a->ifa_addr->sa_family == AF_INET) {
          const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
          if (::inet_ntop(AF_INET, &in->sin_addr, buf, sizeof buf)) hosts.insert(buf);
        } else if (a->ifa_addr->sa_family == AF_INET6 && listen != "0.0.0.0") {
          const auto* in6 = reinterpret_cast<const sockaddr_in6*>(a->ifa_addr);
          if (IN6_IS_ADDR_LINKLOCAL(&in6->sin6_addr)) continue;  // needs a zone: no browser use
          if (::inet_ntop(AF_INET6, &in6->sin6_addr, buf, sizeof buf))
            hosts.insert("[" + lower(buf) + "]");
        }
      }
      ::freeifaddrs(list);
    }
    char name[256] = {};
    if (::gethostname(name, sizeof name - 1) == 0 && name[0]) {
      hosts.insert(lower(name));
      if (std::string_view(name).find('.') == std::string_view::npos)
        hosts.insert(lower(name) + ".local");
    }
  }
  const std::string scheme = tls ? "https://" : "http://";
  const bool default_port = (tls && port == 443) || (!tls && port == 80);
  std::vector<std::string> out;
  for (const auto& h : hosts) {
    out.push_back(scheme + h + ":" + std::to_string(port));
    if (default_port) out.push_back(scheme + h);
  }
  return out;
}

bool origin_in(std::string_view origin, const std::vector<std::string>& allowed) {
  const std::string o = lower(origin);
  for (const auto& a : allowed) {
    if (o == lower(a)) return true;
  }
  return false;
}

RateLimitedLog::RateLimitedLog(Sink sink, double per_second, double burst)
    : sink_(std::move(sink)),
      per_second_(per_second),
      burst_(burst),
      tokens_(burst),
      last_(std::chrono::steady_clock::now()) {}

void RateLimitedLog::operator()(std::string_view line) {
  if (!sink_) return;
  std::string out;
  {
    std::lock_guard lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    tokens_ = std::min(burst_, tokens_ + per_second_ * std::chrono::duration<double>(now - last_).count());
    last_ = now;
    if (tokens_ < 1.0) {
      ++pending_suppressed_;
      ++total_suppressed_;
      return;
    }
    tokens_ -= 1.0;
    if (pending_suppressed_ > 0) {
      out = "(" + std::to_string(pending_suppressed_) + " log lines suppressed) ";
      pending_suppressed_ = 0;
    }
    out += printable(line, 400);
  }
  sink_(out);
}

std::uint64_t RateLimitedLog::suppressed() const {
  std::lock_guard lock(mutex_);
  return total_suppressed_;
}

}  // namespace armtrack::live
