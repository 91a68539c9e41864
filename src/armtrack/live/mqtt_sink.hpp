// MQTT publishing (libmosquitto) to an existing broker; topics carry only the random session id.
// See docs/streaming.md, 'MQTT'.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>

#include "armtrack/live/pipeline.hpp"

struct mosquitto;

namespace armtrack::live {

struct MqttSettings {
  std::string host = "127.0.0.1";
  std::uint16_t port = 1883;  ///< 8883 is usual with TLS
  std::string prefix = "armtrack";
  std::string session_id;  ///< random id; required
  std::string client_id;   ///< empty → "armtrack-<session>"
  std::string username;    ///< empty → anonymous
  std::string password;
  std::filesystem::path ca_file;    ///< set → TLS, broker certificate verified against it
  std::filesystem::path cert_file;  ///< client certificate (optional, with key_file)
  std::filesystem::path key_file;
  bool tls_insecure = false;  ///< skip the host-name check (test brokers only)
  unsigned decimate = 1;      ///< publish every n-th frame
  int keepalive_s = 30;
  /// Status message content (the hello message of the session) published retained on connect.
  std::string status_json = "{}";
};

class MqttSink final : public FrameSink {
 public:
  /// Starts connecting in the background (the broker may come up later; libmosquitto
  /// reconnects). Throws UsageError for unusable settings (TLS files missing, …).
  explicit MqttSink(MqttSettings settings);
  ~MqttSink() override;  ///< publishes status offline, disconnects
  void publish(const LiveFrame& frame, const std::shared_ptr<const std::string>& json) override;

  std::string pose_topic() const;
  std::string status_topic() const;
  bool connected() const { return connected_; }
  std::uint64_t published() const { return published_; }
  std::uint64_t failed() const { return failed_; }

  // Called from libmosquitto's thread.
  void on_connect(int rc);
  void on_disconnect(int rc);

 private:
  MqttSettings settings_;
  ::mosquitto* mosq_ = nullptr;
  std::atomic<bool> connected_{false};
  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> failed_{0};
};

}  // namespace armtrack::live
