#include "armtrack/sync/uploader.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "armtrack/core/error.hpp"
#include "armtrack/live/security.hpp"
#include "armtrack/store/sync_store.hpp"
#include "armtrack/sync/https_client.hpp"
#include "armtrack/sync/offer.hpp"
#include "armtrack/train/plan.hpp"

namespace armtrack::sync {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

/// The server refused this session for good (bad offer, log mismatch twice): not retried.
class Refused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string error_of(const HttpsResponse& r) {
  const json j = json::parse(r.body, nullptr, false);
  if (j.is_object() && j.contains("error") && j["error"].is_string())
    return j["error"].get<std::string>();
  return live::printable(r.body, 200);
}

json body_of(const HttpsResponse& r) {
  json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw NetworkError("HTTP " + std::to_string(r.status) + " with a body that is not JSON");
  return j;
}

/// 401/403 end the run (the token is wrong for every session); 5xx is retried; other 4xx
/// refuse this session.
void check(const HttpsResponse& r, const std::string& what) {
  if (r.status == 401 || r.status == 403)
    throw InputError("the clinic server refused the token (HTTP " + std::to_string(r.status) +
                     ": " + error_of(r) + ")");
  if (r.status >= 500) throw NetworkError(what + ": HTTP " + std::to_string(r.status) + ": " + error_of(r));
  if (r.status >= 400 && r.status != 409 && r.status != 422)
    throw Refused(what + ": HTTP " + std::to_string(r.status) + ": " + error_of(r));
}

class Uploader {
 public:
  Uploader(store::SessionStore& home, const UploadOptions& o)
      : home_(home), sync_(home), o_(o), remote_(parse_remote_url(o.remote)),
        client_(HttpsClientOptions{remote_, o.ca_file, o.timeout, o.stop}) {}

  SyncReport run() {
    const std::string name = remote_.text();
    const auto queue = sync_.unsent(name, o_.retry_failed);
    last_progress_ = Clock::now();
    for (std::size_t i = 0; i < queue.size(); ++i) {
      if (!upload_with_retries(queue[i])) {
        report_.left = static_cast<int>(queue.size() - i);
        break;
      }
    }
    // Then the other way: the plans a therapist prescribed at the clinic (while the link is up).
    if (report_.left == 0 && !stopped()) fetch_plans();
    report_.connections = client_.connections();
    return report_;
  }

 private:
  bool stopped() const { return o_.stop && o_.stop(); }
  void log(const std::string& line) const {
    if (o_.log) o_.log(line);
  }

  /// False when the run ends here (stopped, or offline past give_up_after).
  bool upload_with_retries(const store::SessionRecord& s) {
    const std::string name = remote_.text();
    Offer offer;
    try {
      offer = make_offer(home_, s);
    } catch (const InputError& e) {
      sync_.record_error(s.id, name, e.what(), true);
      ++report_.failed;
      report_.error = e.what();
      log(std::string("session ") + std::to_string(s.id) + " not uploaded: " + e.what());
      return true;
    }
    auto backoff = o_.backoff_first;
    offer_unanswered_ = false;
    int mismatches = 0;
    bool first = true;
    std::int64_t start = 0;  // the server's bytes of the log when this run began on it
    while (true) {
      if (stopped()) return false;
      try {
        upload(s.id, offer, first, mismatches, start);
        return true;
      } catch (const Refused& e) {
        sync_.record_error(s.id, name, e.what(), true);
        ++report_.failed;
        report_.error = e.what();
        log("session " + std::to_string(s.id) + " refused: " + e.what());
        return true;
      } catch (const NetworkError& e) {
        first = false;
        client_.disconnect();
        if (stopped()) return false;
        ++report_.retries;
        sync_.record_error(s.id, name, e.what(), false);
        report_.error = e.what();
        if (o_.give_up_after.count() > 0 && Clock::now() - last_progress_ > o_.give_up_after) {
          log(std::string(e.what()) + "; giving up for now (the queue stays)");
          return false;
        }
        log(std::string(e.what()) + "; retrying in " +
            std::to_string(backoff.count()) + " ms");
        const auto until = Clock::now() + backoff;
        while (Clock::now() < until && !stopped())
          std::this_thread::sleep_for(std::min<Clock::duration>(until - Clock::now(),
                                                                std::chrono::milliseconds(50)));
        backoff = std::min(backoff * 2, o_.backoff_max);
      }
    }
  }

  void made_progress() {
    last_progress_ = Clock::now();
  }

  /// One attempt: throws NetworkError (retry), Refused (give up on it) or InputError (stop).
  void upload(std::int64_t id, const Offer& offer, bool first, int& mismatches,
              std::int64_t& start) {
    const std::string name = remote_.text();
    const std::string base = "/api/sync/patients/" + offer.patient.code;
    const std::string log_url = base + "/logs/" + offer.sha256;
    std::int64_t have = 0;
    bool need_log = true;
    if (first) {
      // The offer: stored already, or upload from the server's resume point.
      const json a = post_offer(base, offer, id);
      if (a.value("state", "") == "stored") return;
      have = start = a.value("bytes", std::int64_t{0});
    } else {
      // After a failure: ask where the server's copy ends.
      const auto r = client_.request("GET", log_url, o_.token);
      check(r, "GET " + log_url);
      const json a = body_of(r);
      have = a.value("bytes", std::int64_t{0});
      need_log = !a.value("complete", false);
      // The answer to the last chunk may have been what was lost: report where the server is.
      sync_.record_progress(id, name, have);
      if (o_.progress) o_.progress({id, have, offer.log_bytes});
    }
    if (need_log) {
      std::ifstream in(home_.session(id).raw_log, std::ios::binary);
      if (!in) throw Refused("cannot read the raw log");
      std::string chunk;
      while (have < offer.log_bytes) {
        if (stopped()) throw NetworkError(name + ": stopped");
        const auto len = static_cast<std::size_t>(
            std::min<std::int64_t>(static_cast<std::int64_t>(o_.chunk_bytes), offer.log_bytes - have));
        chunk.resize(len);
        in.clear();
        in.seekg(have);
        in.read(chunk.data(), static_cast<std::streamsize>(len));
        if (static_cast<std::size_t>(in.gcount()) != len) throw Refused("the raw log got shorter");
        const std::string target = log_url + "?offset=" + std::to_string(have) +
                                   "&size=" + std::to_string(offer.log_bytes) + "&format=" +
                                   std::string(store::log_format_name(offer.session.log_format));
        report_.bytes_sent += static_cast<std::int64_t>(len);
        const auto r = client_.request("PUT", target, o_.token, chunk, "application/octet-stream");
        check(r, "PUT " + log_url);
        const json a = body_of(r);
        const std::int64_t now = a.value("bytes", std::int64_t{0});
        if (r.status == 422) {
          // The server discarded what it had; once more from the start, then give up.
          if (++mismatches >= 2) throw Refused(error_of(r));
          log("session " + std::to_string(id) + ": " + error_of(r) + "; uploading again");
          have = start = 0;
          continue;
        }
        have = now;  // 409: the server's resume point
        made_progress();
        sync_.record_progress(id, name, have);
        if (o_.progress) o_.progress({id, have, offer.log_bytes});
        if (a.value("complete", false)) break;
      }
    }
    const json a = post_offer(base, offer, id);
    if (a.value("state", "") != "stored")
      throw NetworkError(name + ": the server does not have the whole log after its upload");
    report_.bytes_acked += offer.log_bytes - start;
  }

  /// Fetches the newest undelivered plan of each patient of the home store, stores it (once, by
  /// the clinic's plan id) and acknowledges it. A patient the token is not for is skipped; a
  /// network failure leaves the plan at the clinic for the next run.
  void fetch_plans() {
    for (const store::Patient& p : home_.patients()) {
      if (stopped()) return;
      try {
        fetch_plan(p.code);
      } catch (const NetworkError& e) {
        client_.disconnect();
        report_.plans_failed = true;
        report_.error = std::string("plan of patient ") + p.code + ": " + e.what();
        log(report_.error + " (the clinic keeps it for the next run)");
      } catch (const Refused& e) {
        report_.plans_failed = true;
        report_.error = std::string("plan of patient ") + p.code + ": " + e.what();
        log(report_.error);
      }
    }
  }

  void fetch_plan(const std::string& code) {
    const std::string base = "/api/sync/patients/" + code + "/plan";
    const auto r = client_.request("GET", base, o_.token);
    if (r.status == 403) {  // a home system's token is one patient's: the others are not ours
      log("patient " + code + ": no plans for this token (" + error_of(r) + ")");
      return;
    }
    check(r, "GET " + base);
    const json a = body_of(r);
    if (a.value("state", "") != "plan") return;
    store::PrescribedPlan plan;
    plan.patient = code;
    plan.id = a.value("id", std::int64_t{0});
    plan.author = a.value("author", "");
    plan.created_at = a.value("created_at", "");
    if (plan.id <= 0 || !a.contains("plan") || !a["plan"].is_object())
      throw Refused("GET " + base + ": an answer without a plan id and plan");
    plan.plan_json = a["plan"].dump();
    try {
      train::parse_plan(plan.plan_json, "clinic plan " + std::to_string(plan.id));
    } catch (const std::exception& e) {
      throw Refused(std::string("the clinic's plan is not a plan: ") + e.what());
    }
    const auto [id, added] = sync_.receive_plan(plan, remote_.text());
    if (added) ++report_.plans;
    log("patient " + code + ": plan " + std::to_string(plan.id) + " by " + plan.author +
        (added ? " stored as prescribed plan " : " stored already as prescribed plan ") +
        std::to_string(id));
    const auto d = client_.request("POST", base + "/delivered", o_.token,
                                   json{{"plan", plan.id}}.dump(), "application/json");
    check(d, "POST " + base + "/delivered");
  }

  json post_offer(const std::string& base, const Offer& offer, std::int64_t id) {
    // An offer whose answer was lost may have stored the session: its "already" is this run's.
    const bool maybe_stored_by_us = offer_unanswered_;
    offer_unanswered_ = true;
    const auto r = client_.request("POST", base + "/sessions", o_.token, offer_to_json(offer),
                                   "application/json");
    offer_unanswered_ = false;
    check(r, "POST " + base + "/sessions");
    if (r.status == 409) throw Refused(error_of(r));
    json a = body_of(r);
    if (a.value("state", "") == "stored") {
      const std::int64_t remote_id = a.value("session", std::int64_t{0});
      sync_.record_done(id, remote_.text(), remote_id, offer.log_bytes);
      made_progress();
      if (a.value("already", false) && !maybe_stored_by_us) {
        ++report_.already;
        log("session " + std::to_string(id) + ": the clinic has it already (its session " +
            std::to_string(remote_id) + ")");
      } else {
        ++report_.stored;
        log("session " + std::to_string(id) + ": stored by the clinic as session " +
            std::to_string(remote_id));
      }
    }
    return a;
  }

  store::SessionStore& home_;
  store::SyncStore sync_;
  const UploadOptions& o_;
  RemoteUrl remote_;
  HttpsClient client_;
  SyncReport report_;
  Clock::time_point last_progress_;
  bool offer_unanswered_ = false;  ///< an offer of the current session got no answer
};

}  // namespace

SyncReport sync_sessions(store::SessionStore& home, const UploadOptions& options) {
  Uploader u(home, options);
  return u.run();
}

}  // namespace armtrack::sync
