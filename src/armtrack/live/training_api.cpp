#include "armtrack/live/training_api.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "armtrack/core/error.hpp"
#include "armtrack/live/live_training.hpp"

namespace armtrack::live {

namespace {

using nlohmann::json;

ApiResponse error(int status, const std::string& message) {
  return {status, json{{"error", message}}.dump() + "\n"};
}

ApiResponse ok(const json& body) {
  return {200, body.dump() + "\n"};
}

bool reads(const ApiRequest& r) {
  return r.method == "GET" || r.method == "HEAD";
}

std::string known_actions() {
  std::string list;
  for (std::string_view a : LiveTraining::actions()) list += std::string(a) + ", ";
  return list + "recalibrate";
}

ApiResponse control(const TrainingApi& api, const ApiRequest& r) {
  if (r.method != "POST") return error(405, "/api/control: use POST {\"action\": ...}");
  const json body = json::parse(r.body, nullptr, /*allow_exceptions=*/false);
  if (body.is_discarded() || !body.is_object())
    return error(400, "/api/control: the body must be a JSON object {\"action\": ...}");
  for (const auto& [key, value] : body.items())
    if (key != "action") return error(400, "/api/control: " + key + ": unknown key");
  const auto a = body.find("action");
  if (a == body.end() || !a->is_string())
    return error(400, "/api/control: action: missing (one of " + known_actions() + ")");
  const std::string action = a->get<std::string>();
  if (action == "recalibrate") {
    if (!api.recalibrate || !api.recalibrate())
      return error(503, "/api/control: recalibrate: the tracker is not running yet");
    return ok({{"ok", true}, {"action", action}});
  }
  const auto& names = LiveTraining::actions();
  if (std::find(names.begin(), names.end(), action) == names.end())
    return error(400, "/api/control: action: unknown action \"" + action.substr(0, 40) +
                          "\" (known: " + known_actions() + ")");
  if (!api.training) return error(409, "/api/control: " + action + ": training is off");
  const LiveTraining::ControlResult result = api.training->control(action);
  if (!result.ok) return error(409, "/api/control: " + action + ": " + result.error);
  return ok({{"ok", true}, {"action", action}});
}

ApiResponse plan(const TrainingApi& api, const ApiRequest& r) {
  if (reads(r)) return ok(api.training->next_plan_json());
  if (r.method != "PUT" && r.method != "POST")
    return error(405, "/api/plan: GET, or PUT/POST a plan");
  try {
    api.training->set_next_plan(r.body);
  } catch (const InputError& e) {
    return error(400, e.what());
  }
  return ok({{"ok", true}, {"applies", "next start"}, {"plan", api.training->next_plan_json()}});
}

}  // namespace

ApiResponse handle_training_api(const TrainingApi& api, const ApiRequest& r) {
  if (r.path == "/api/control") return control(api, r);
  if (r.path != "/api/trials" && r.path != "/api/plan") return error(404, "no API at " + r.path);
  if (!api.training) return error(404, r.path + ": training is off (--no-training)");
  if (r.path == "/api/plan") return plan(api, r);
  if (!reads(r)) return error(405, "/api/trials: GET only");
  return ok(api.training->trials_json());
}

}  // namespace armtrack::live
