#include "armtrack/app/clinic_wiring.hpp"

#include "armtrack/live/replay_api.hpp"
#include "armtrack/live/store_authenticator.hpp"
#include "armtrack/train/plan.hpp"

namespace armtrack::app {

TherapistSide mount_therapist_side(live::ServerConfig& server, std::vector<live::ApiRoute>& routes,
                                   const std::string& db, live::ClinicApi api) {
  TherapistSide side;
  side.store = std::make_shared<store::SharedStore>(db);
  side.replays = std::make_shared<offline::SessionReplayCache>(db);
  server.authenticate = [auth = std::make_shared<live::StoreAuthenticator>(side.store)](
                            std::string_view token) { return (*auth)(token); };
  server.path_roles.push_back({"/dashboard", live::Role::therapist});
  api.store = side.store;
  routes.push_back(live::clinic_api_route(std::move(api)));
  routes.push_back(live::replay_route(side.replays->source()));
  return side;
}

std::string ClinicWiring::plan_note() const {
  if (!plan) return "";
  return "plan " + std::to_string(plan->id) + " prescribed by " + plan->author + " on " +
         plan->created_at;
}

ClinicWiring wire_clinic(live::LiveSessionSettings& settings, const std::string& db,
                         const std::string& patient, bool plan_given, StoreRecorder& recorder) {
  ClinicWiring w;
  w.training = std::make_shared<std::atomic<live::LiveTraining*>>(nullptr);
  settings.server.token_principal = {live::Role::patient, "session", patient};

  live::ClinicApi api;
  api.live_patient = patient;
  api.live_status = [t = w.training]() -> std::optional<nlohmann::json> {
    live::LiveTraining* training = t->load();
    if (!training) return std::nullopt;
    return training->live_json();
  };
  api.instruct = [t = w.training](const std::string& text, const std::string& from) {
    live::LiveTraining* training = t->load();
    if (!training) return false;
    training->instruct(text, from);
    return true;
  };
  w.side = mount_therapist_side(settings.server, settings.api_routes, db, std::move(api));

  if (!plan_given) {
    w.plan = w.side.store->with([&](store::SessionStore& s) { return s.pending_plan(patient); });
    if (w.plan) {
      settings.plan =
          train::parse_plan(w.plan->plan_json, "prescribed plan " + std::to_string(w.plan->id));
      recorder.take_plan_with_first_session(w.plan->id);
    }
  }
  return w;
}

}  // namespace armtrack::app
