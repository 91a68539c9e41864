// Small security helpers of the live servers: random tokens, constant-time comparison, the
// checks on request targets. No Beast here, so unit tests and commands include it freely.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace armtrack::live {

/// `bytes` random bytes from OpenSSL's CSPRNG as lowercase hex (2·bytes characters).
std::string random_token(int bytes = 16);

/// Compares two secrets in time independent of where they differ.
bool secrets_equal(std::string_view a, std::string_view b);

/// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_address(std::string_view address);

/// Value of query parameter `name` in a request target ("/x?a=1&token=ab"), percent-decoded.
std::optional<std::string> query_parameter(std::string_view target, std::string_view name);

/// Value of cookie `name` in a Cookie header ("a=1; armtrack_token=ab").
std::optional<std::string> cookie_value(std::string_view header, std::string_view name);

/// Percent-decodes `text`; empty optional when an escape is malformed or decodes to NUL.
std::optional<std::string> percent_decode(std::string_view text);

/// The path part of a request target, percent-decoded and checked: it must start with '/',
/// contain no "..", no backslash and no empty/"." segment tricks. Empty when refused.
std::optional<std::string> safe_request_path(std::string_view target);

/// `text` made safe for a log line or an error message: printable ASCII and well-formed UTF-8
/// of printable code points stay (a backslash is doubled), every other byte — control bytes,
/// ESC, CR/LF, DEL, C1 controls, invalid UTF-8, binary — becomes \xNN; at most `max_bytes` of
/// the input are shown, then "...(N bytes)".
std::string printable(std::string_view text, std::size_t max_bytes = 200);

/// The `decimate` of a stream request: an integer 1..1000 written in decimal, else empty.
std::optional<unsigned> parse_decimate(std::string_view text);

/// Origins (scheme://host[:port], lowercase) a page of this server is served from: the
/// loopback names (127.0.0.1, localhost, [::1]), the listen address, and — for a wildcard
/// listen address (0.0.0.0, ::) — every local interface address and the host name. Built from
/// the configuration, never from a request's Host header. Default ports are also listed
/// without the port (a browser omits :80 for http and :443 for https).
std::vector<std::string> default_allowed_origins(const std::string& listen_address,
                                                 std::uint16_t port, bool tls);

/// True when `origin` (as a browser sends it) is in `allowed` (ASCII case-insensitive).
bool origin_in(std::string_view origin, const std::vector<std::string>& allowed);

/// A log that cannot be flooded or forged: each line goes through printable() and a token
/// bucket (`burst` lines at once, `per_second` on average); lines over the rate are counted
/// and reported as one "N log lines suppressed" line with the next one that passes.
/// Thread-safe.
class RateLimitedLog {
 public:
  using Sink = std::function<void(const std::string&)>;
  RateLimitedLog(Sink sink = {}, double per_second = 20, double burst = 50);
  void operator()(std::string_view line);
  /// Lines suppressed so far (all time).
  std::uint64_t suppressed() const;

 private:
  Sink sink_;
  double per_second_, burst_;
  mutable std::mutex mutex_;
  double tokens_;
  std::chrono::steady_clock::time_point last_;
  std::uint64_t pending_suppressed_ = 0, total_suppressed_ = 0;
};

}  // namespace armtrack::live
