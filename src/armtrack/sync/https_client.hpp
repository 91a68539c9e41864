// A small blocking HTTPS client (Boost.Beast + OpenSSL inside https_client.cpp) for the home
// system's uploads: one kept-alive connection, reopened after a failure; the server's
// certificate is verified against the system's CAs or a given file, and its name checked.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "armtrack/core/error.hpp"

namespace armtrack::sync {

/// https://HOST[:PORT] (default port 443), parsed; UsageError otherwise.
struct RemoteUrl {
  std::string host;
  std::uint16_t port = 443;
  std::string text() const;  ///< https://host:port (the queue's name for the server)
};
RemoteUrl parse_remote_url(const std::string& url);

/// The link failed (refused, reset, timed out, TLS cut): worth retrying later.
class NetworkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The server's certificate is not trusted or not for this host: not retried.
class CertificateError : public InputError {
 public:
  using InputError::InputError;
};

struct HttpsResponse {
  int status = 0;
  std::string body;
};

struct HttpsClientOptions {
  RemoteUrl remote;
  std::filesystem::path ca_file;  ///< trusted certificates (PEM); empty: the system's
  std::chrono::milliseconds timeout{20000};  ///< connect + handshake, and each request
  /// Polled while waiting; true aborts the request (NetworkError "stopped").
  std::function<bool()> stop;
};

class HttpsClient {
 public:
  /// Throws InputError when the CA file cannot be read.
  explicit HttpsClient(HttpsClientOptions options);
  ~HttpsClient();
  HttpsClient(const HttpsClient&) = delete;
  HttpsClient& operator=(const HttpsClient&) = delete;

  /// One request with "Authorization: Bearer TOKEN"; connects first if needed. Throws
  /// NetworkError or CertificateError; any HTTP status is returned.
  HttpsResponse request(const std::string& method, const std::string& target,
                        const std::string& token, const std::string& body = {},
                        const std::string& content_type = {});
  /// Connections opened so far (the first one included).
  int connections() const;
  void disconnect();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armtrack::sync
