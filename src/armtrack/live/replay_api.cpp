#include "armtrack/live/replay_api.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

#include "armtrack/live/security.hpp"

namespace armtrack::live {

std::size_t SessionReplay::index_at(double s) const {
  if (frames.empty()) return 0;
  const double t = t0() + s;
  const auto after = std::upper_bound(frames.begin(), frames.end(), t,
                                      [](double x, const LiveFrame& f) { return x < f.pose.t; });
  if (after == frames.begin()) return 0;
  return static_cast<std::size_t>(after - frames.begin()) - 1;
}

std::string SessionReplay::frame_json(std::size_t index) const {
  return encode_pose_message(frames.at(index), {});
}

namespace {

using nlohmann::json;

constexpr std::string_view kPrefix = "/api/replay/";

ApiResponse answer(int status, const json& body) {
  return {status, body.dump(-1, ' ', false, json::error_handler_t::replace) + "\n"};
}
ApiResponse error(int status, const std::string& message) {
  return answer(status, json{{"error", message}});
}

std::optional<std::int64_t> parse_id(std::string_view text) {
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc{} || end != text.data() + text.size() || id <= 0) return std::nullopt;
  return id;
}

/// A time query parameter, s; `fallback` when absent; nullopt when not a finite number.
std::optional<double> time_parameter(const ApiRequest& r, std::string_view name, double fallback) {
  const auto text = query_parameter(r.target, name);
  if (!text) return fallback;
  double v = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
  if (ec != std::errc{} || end != text->data() + text->size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

json summary(const SessionReplay& r) {
  return {{"session", r.session},
          {"patient", r.patient},
          {"started_at", r.started_at},
          {"status", "ready"},
          {"rate_hz", r.rate_hz},
          {"imu_count", r.imu_count},
          {"frames", r.frames.size()},
          {"t0_s", r.t0()},
          {"duration_s", r.duration_s()},
          {"max_window_s", kMaxReplayWindowS},
          {"frame", "body: origin shoulder centre, x right, y forward, z up (m)"},
          {"workspace", r.workspace},
          {"segments",
           {{"upper_arm", {{"length_m", r.upper_arm_length_m}}},
            {"forearm", {{"length_m", r.forearm_length_m}}}}}};
}

/// The frames with replay time in [from, to] (the window at most kMaxReplayWindowS).
ApiResponse window(const SessionReplay& r, const ApiRequest& req) {
  const auto from = time_parameter(req, "from", 0.0);
  const auto to = time_parameter(req, "to", from ? *from + 10.0 : 0.0);
  if (!from || !to || *to < *from)
    return error(400, "/api/replay/" + std::to_string(r.session) +
                          "/frames: from and to must be numbers (s of replay time), from <= to");
  const double end = std::min(*to, *from + kMaxReplayWindowS);
  std::string body = "{\"session\":" + std::to_string(r.session) + ",\"from_s\":" +
                     json(*from).dump() + ",\"to_s\":" + json(end).dump() +
                     ",\"t0_s\":" + json(r.t0()).dump() + ",\"frames\":[";
  const double t_from = r.t0() + *from;
  const double t_to = r.t0() + end;
  auto it = std::lower_bound(r.frames.begin(), r.frames.end(), t_from,
                             [](const LiveFrame& f, double t) { return f.pose.t < t; });
  bool first = true;
  for (; it != r.frames.end() && it->pose.t <= t_to; ++it) {
    if (!first) body += ',';
    first = false;
    body += encode_pose_message(*it, {});
  }
  body += "]}\n";
  return {200, std::move(body)};
}

}  // namespace

ApiRoute replay_route(ReplaySource source) {
  return [source = std::move(source)](const ApiRequest& req) -> std::optional<ApiResponse> {
    if (!req.path.starts_with(kPrefix)) return std::nullopt;
    std::string_view rest = std::string_view(req.path).substr(kPrefix.size());
    bool frames = false;
    if (const auto slash = rest.find('/'); slash != std::string_view::npos) {
      if (rest.substr(slash) != "/frames") return error(404, "no API at " + req.path);
      frames = true;
      rest = rest.substr(0, slash);
    }
    const auto id = parse_id(rest);
    if (!id) return error(400, req.path + ": the session id must be a positive integer");
    if (req.method != "GET" && req.method != "HEAD")
      return error(405, "/api/replay: GET only");
    try {
      // A patient sees their own sessions only; an unknown session is 403 to them too (no way
      // to probe which ids exist).
      const bool clinician = is_clinician(req.principal.role);
      const auto owner = source.patient_of(*id);
      if (!clinician && (!owner || req.principal.patient_code.empty() ||
                         *owner != req.principal.patient_code))
        return error(403, "session " + std::to_string(*id) + ": not yours to replay");
      if (!owner) return error(404, "no session " + std::to_string(*id));
      const auto replay = source.find(*id);
      if (!replay)
        return answer(202, {{"session", *id},
                            {"status", "preparing"},
                            {"detail", "the replay is being computed from the raw log; ask again"}});
      return frames ? window(*replay, req) : answer(200, summary(*replay));
    } catch (const ReplayError& e) {
      return error(e.status(), e.what());
    } catch (const InputError& e) {
      return error(503, e.what());
    }
  };
}

}  // namespace armtrack::live
