#include "armtrack/live/clinic_api.hpp"

#include <cstdlib>
#include <vector>

#include "armtrack/core/error.hpp"
#include "armtrack/train/plan.hpp"
#include "armtrack/train/trial_result.hpp"

namespace armtrack::live {
namespace {

using nlohmann::json;

constexpr std::string_view kPrefix = "/api/clinic/";

ApiResponse error(int status, const std::string& message) {
  return {status, json{{"error", message}}.dump(-1, ' ', false, json::error_handler_t::replace) +
                      "\n"};
}

ApiResponse ok(const json& body) {
  return {200, body.dump(-1, ' ', false, json::error_handler_t::replace) + "\n"};
}

bool reads(const ApiRequest& r) {
  return r.method == "GET" || r.method == "HEAD";
}

std::vector<std::string> split_path(std::string_view rest) {
  std::vector<std::string> parts;
  while (!rest.empty()) {
    const auto slash = rest.find('/');
    parts.emplace_back(rest.substr(0, slash));
    if (slash == std::string_view::npos) break;
    rest.remove_prefix(slash + 1);
  }
  if (!parts.empty() && parts.back().empty()) parts.pop_back();
  return parts;
}

json session_json(const store::SessionRecord& s) {
  return {{"id", s.id},
          {"patient", s.patient},
          {"source", s.source},
          {"status", s.status},
          {"started_at", s.started_at},
          {"ended_at", s.ended_at.empty() ? json(nullptr) : json(s.ended_at)},
          {"plan", json::parse(s.plan_json, nullptr, false)},
          {"seed", s.seed},
          {"workspace_mode", s.workspace_mode},
          {"trials", s.trials},
          {"successes", s.successes}};
}

json plan_json(const store::PrescribedPlan& p) {
  return {{"id", p.id},
          {"plan", json::parse(p.plan_json, nullptr, false)},
          {"author", p.author},
          {"created_at", p.created_at},
          {"taken_by_session", p.taken_by_session ? json(*p.taken_by_session) : json(nullptr)}};
}

/// One request of a clinician, with the store's lock held for its whole answer.
class Handler {
 public:
  Handler(const ClinicApi& api, const ApiRequest& r, store::SessionStore& db)
      : api_(api), r_(r), db_(db) {}

  ApiResponse answer(const std::vector<std::string>& parts) {
    if (parts.size() == 1 && parts[0] == "me")
      return ok({{"label", r_.principal.label},
                 {"role", role_name(r_.principal.role)},
                 {"no_live_session", api_.no_live_session}});
    if (parts.size() == 1 && parts[0] == "patients") {
      if (!reads(r_)) return error(405, "/api/clinic/patients: GET only");
      return patients();
    }
    if (parts.size() == 3 && parts[0] == "patients") {
      const std::string& code = parts[1];
      try {
        store::check_patient_code(code);
      } catch (const UsageError& e) {
        return error(400, e.what());
      }
      if (!db_.find_patient(code)) return error(404, "no patient '" + code + "'");
      if (parts[2] == "progress") return reads(r_) ? progress(code) : get_only();
      if (parts[2] == "sessions") return reads(r_) ? sessions(code) : get_only();
      if (parts[2] == "notes") return notes(code);
      if (parts[2] == "plan") return plan(code);
    }
    if (parts.size() == 3 && parts[0] == "sessions" && parts[2] == "trials")
      return reads(r_) ? trials(parts[1]) : get_only();
    if (parts.size() == 1 && parts[0] == "live") return reads(r_) ? live() : get_only();
    if (parts.size() == 2 && parts[0] == "live" && parts[1] == "instruction") return instruction();
    return error(404, "no API at " + r_.path);
  }

 private:
  ApiResponse get_only() const { return error(405, r_.path + ": GET only"); }

  void audit(const std::string& action, const std::string& patient, const std::string& detail = "") {
    db_.audit({0, "", r_.principal.label, std::string(role_name(r_.principal.role)), action,
               patient, detail});
  }

  ApiResponse patients() {
    json list = json::array();
    for (const store::Patient& p : db_.patients()) {
      const auto sessions = db_.sessions(p.code);
      list.push_back({{"code", p.code},
                      {"side", p.side},
                      {"created_at", p.created_at},
                      {"sessions", sessions.size()},
                      {"last_session_at",
                       sessions.empty() ? json(nullptr) : json(sessions.back().started_at)},
                      {"live", p.code == api_.live_patient}});
    }
    audit("list patients", "", std::to_string(list.size()) + " patients");
    return ok({{"patients", std::move(list)}, {"live_patient", api_.live_patient}});
  }

  ApiResponse progress(const std::string& code) {
    json metrics = json::array();
    for (const auto& m : train::metric_columns()) metrics.push_back(std::string(m.name));
    json rows = json::array();
    for (const store::ProgressRow& p : db_.progress(code)) {
      json means = json::object();
      for (std::size_t i = 0; i < p.metric_means.size(); ++i)
        means[std::string(train::metric_columns()[i].name)] = train::number_or_null(p.metric_means[i]);
      rows.push_back({{"session", p.session},
                      {"started_at", p.started_at},
                      {"exercise", p.exercise},
                      {"trials", p.trials},
                      {"successes", p.successes},
                      {"min_level", p.min_level},
                      {"max_level", p.max_level},
                      {"means", std::move(means)}});
    }
    audit("read progress", code);
    return ok({{"patient", code}, {"metrics", std::move(metrics)}, {"rows", std::move(rows)}});
  }

  ApiResponse sessions(const std::string& code) {
    json list = json::array();
    for (const store::SessionRecord& s : db_.sessions(code)) list.push_back(session_json(s));
    audit("read sessions", code);
    return ok({{"patient", code}, {"sessions", std::move(list)}});
  }

  ApiResponse trials(const std::string& id_text) {
    char* end = nullptr;
    const long long id = std::strtoll(id_text.c_str(), &end, 10);
    if (id_text.empty() || *end != '\0' || id <= 0)
      return error(400, "a session id is a positive number (got '" + id_text.substr(0, 20) + "')");
    store::SessionRecord s;
    try {
      s = db_.session(id);
    } catch (const InputError& e) {
      return error(404, e.what());
    }
    json list = json::array();
    for (const train::TrialResult& t : db_.trials(id)) list.push_back(t.to_json());
    audit("read trials", s.patient, "session " + std::to_string(id));
    return ok({{"session", session_json(s)}, {"trials", std::move(list)}});
  }

  ApiResponse notes(const std::string& code) {
    if (r_.method == "POST") {
      const json body = json::parse(r_.body, nullptr, false);
      if (!body.is_object() || !body.contains("text") || !body["text"].is_string())
        return error(400, r_.path + ": the body must be {\"text\": \"…\"[, \"session\": id]}");
      std::optional<std::int64_t> session;
      if (body.contains("session") && !body["session"].is_null()) {
        if (!body["session"].is_number_integer())
          return error(400, r_.path + ": session: a session id (a number)");
        session = body["session"].get<std::int64_t>();
      }
      std::int64_t id = 0;
      try {
        id = db_.add_note(code, r_.principal.label, body["text"].get<std::string>(), session);
      } catch (const UsageError& e) {
        return error(400, e.what());
      } catch (const InputError& e) {
        return error(404, e.what());
      }
      audit("write note", code, "note " + std::to_string(id));
      return ok({{"ok", true}, {"id", id}});
    }
    if (!reads(r_)) return error(405, r_.path + ": GET, or POST {\"text\": …}");
    json list = json::array();
    for (const store::Note& n : db_.notes(code))
      list.push_back({{"id", n.id},
                      {"session", n.session ? json(*n.session) : json(nullptr)},
                      {"author", n.author},
                      {"created_at", n.created_at},
                      {"text", n.text}});
    audit("read notes", code);
    return ok({{"patient", code}, {"notes", std::move(list)}});
  }

  ApiResponse plan(const std::string& code) {
    if (r_.method == "PUT" || r_.method == "POST") {
      std::string text;
      try {
        // The same parser and checks as --plan and /api/plan; stored as plan_to_json writes it.
        text = train::plan_to_json(train::parse_plan(r_.body, "plan")).dump();
      } catch (const InputError& e) {
        return error(400, e.what());
      }
      const std::int64_t id = db_.prescribe_plan(code, text, r_.principal.label);
      audit("write plan", code, "plan " + std::to_string(id));
      return ok({{"ok", true}, {"id", id}, {"plan", json::parse(text)},
                 {"applies", "the patient's next session"}});
    }
    if (!reads(r_)) return error(405, r_.path + ": GET, or PUT a plan");
    const auto pending = db_.pending_plan(code);
    const auto all = db_.sessions(code);
    audit("read plan", code);
    return ok({{"patient", code},
               {"pending", pending ? plan_json(*pending) : json(nullptr)},
               {"last_played", all.empty() ? json(nullptr)
                                           : json::parse(all.back().plan_json, nullptr, false)},
               {"default", train::plan_to_json(train::default_plan())}});
  }

  ApiResponse live() {
    std::optional<json> status;
    if (!api_.live_patient.empty() && api_.live_status) status = api_.live_status();
    if (!api_.live_patient.empty()) audit("read live", api_.live_patient);
    json out = {{"patient", api_.live_patient.empty() ? json(nullptr) : json(api_.live_patient)},
                {"running", status.has_value()}};
    if (status) out["training"] = std::move(*status);
    if (!api_.no_live_session.empty()) out["note"] = api_.no_live_session;
    return ok(out);
  }

  ApiResponse instruction() {
    if (r_.method != "POST") return error(405, r_.path + ": POST {\"text\": …}");
    const json body = json::parse(r_.body, nullptr, false);
    if (!body.is_object() || !body.contains("text") || !body["text"].is_string())
      return error(400, r_.path + ": the body must be {\"text\": \"…\"}");
    std::string text = body["text"].get<std::string>();
    while (!text.empty() && (text.back() == ' ' || text.back() == '\n')) text.pop_back();
    while (!text.empty() && (text.front() == ' ' || text.front() == '\n')) text.erase(0, 1);
    if (text.empty()) return error(400, r_.path + ": the instruction is empty");
    if (text.size() > kMaxInstructionChars)
      return error(400, r_.path + ": at most " + std::to_string(kMaxInstructionChars) +
                            " characters (got " + std::to_string(text.size()) + ")");
    for (const unsigned char c : text)
      if (c < 0x20) return error(400, r_.path + ": one line of text, no control characters");
    if (api_.live_patient.empty() || !api_.instruct || !api_.instruct(text, r_.principal.label))
      return error(409, r_.path + ": " +
                            (api_.no_live_session.empty() ? "no live session on this server"
                                                          : api_.no_live_session));
    audit("send instruction", api_.live_patient, text);
    return ok({{"ok", true}, {"text", text}});
  }

  const ClinicApi& api_;
  const ApiRequest& r_;
  store::SessionStore& db_;
};

}  // namespace

ApiRoute clinic_api_route(ClinicApi api) {
  return [api = std::move(api)](const ApiRequest& r) -> std::optional<ApiResponse> {
    if (!r.path.starts_with(kPrefix) && r.path != "/api/clinic") return std::nullopt;
    if (!is_clinician(r.principal.role))
      return error(403, "/api/clinic/ is for therapists (this token is a " +
                            std::string(role_name(r.principal.role)) + "'s)");
    const auto parts = split_path(r.path.size() > kPrefix.size()
                                      ? std::string_view(r.path).substr(kPrefix.size())
                                      : std::string_view());
    try {
      return api.store->with(
          [&](store::SessionStore& db) { return Handler(api, r, db).answer(parts); });
    } catch (const InputError& e) {
      return error(503, std::string("session store: ") + e.what());
    }
  };
}

}  // namespace armtrack::live
