#include "armtrack/sync/clinic_api.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>

#include "armtrack/core/error.hpp"
#include "armtrack/live/security.hpp"
#include "armtrack/store/sync_store.hpp"
#include "armtrack/sync/offer.hpp"

namespace armtrack::sync {
namespace {

namespace fs = std::filesystem;
using live::ApiResponse;
using nlohmann::json;

ApiResponse answer(int status, const json& body) {
  return {status, body.dump() + "\n"};
}

ApiResponse error(int status, const std::string& message, json extra = json::object()) {
  extra["error"] = live::printable(message, 300);
  return answer(status, extra);
}

std::string extension(store::LogFormat f) {
  return f == store::LogFormat::kImuCsv ? ".csv" : ".atlog";
}

std::int64_t size_or_zero(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : static_cast<std::int64_t>(n);
}

std::optional<std::int64_t> parse_count(const std::optional<std::string>& text) {
  if (!text || text->empty() || text->size() > 18) return std::nullopt;
  std::int64_t v = 0;
  for (const char c : *text) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

/// Appends `bytes` and makes them durable before the server acknowledges them.
void append_durably(const fs::path& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (fd < 0) throw InputError(path.string() + ": cannot write (" + std::strerror(errno) + ")");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw InputError(path.string() + ": write failed (" + std::strerror(err) + ")");
    }
    done += static_cast<std::size_t>(n);
  }
  const bool synced = ::fdatasync(fd) == 0;
  ::close(fd);
  if (!synced) throw InputError(path.string() + ": fdatasync failed");
}

}  // namespace

ClinicSync::ClinicSync(ClinicSyncConfig config) : cfg_(std::move(config)) {
  if (!cfg_.store) throw UsageError("clinic sync needs a session store");
  for (const char* sub : {"logs", "incoming"}) {
    std::error_code ec;
    fs::create_directories(cfg_.data_dir / sub, ec);
    if (ec)
      throw InputError((cfg_.data_dir / sub).string() + ": cannot create (" + ec.message() + ")");
  }
}

std::vector<live::ApiBodyRule> ClinicSync::body_rules() {
  return {{"PUT", "/api/sync/patients/", "application/octet-stream", kMaxChunkBytes},
          {"POST", "/api/sync/patients/", "application/json", kMaxOfferBytes}};
}

fs::path ClinicSync::log_path(const std::string& code, const std::string& sha,
                              store::LogFormat format) const {
  return cfg_.data_dir / "logs" / code / (sha + extension(format));
}

fs::path ClinicSync::partial_path(const std::string& code, const std::string& sha) const {
  return cfg_.data_dir / "incoming" / code / (sha + ".part");
}

std::optional<fs::path> ClinicSync::complete_log(const std::string& code,
                                                 const std::string& sha) const {
  for (const auto f : {store::LogFormat::kAtlog, store::LogFormat::kImuCsv}) {
    const fs::path p = log_path(code, sha, f);
    if (fs::exists(p)) return p;
  }
  return std::nullopt;
}

// /api/sync/patients/CODE/sessions          POST  offer (JSON)
// /api/sync/patients/CODE/logs/SHA          GET   resume point
// /api/sync/patients/CODE/logs/SHA?offset=N&size=S  PUT  a chunk (octet-stream)
// /api/sync/patients/CODE/plan              GET   the newest plan not delivered yet
// /api/sync/patients/CODE/plan/delivered    POST  {"plan": ID}: the home system stored it
std::optional<ApiResponse> ClinicSync::operator()(const live::ApiRequest& req) {
  constexpr std::string_view kPrefix = "/api/sync/patients/";
  if (!req.path.starts_with("/api/sync/")) return std::nullopt;
  if (!req.path.starts_with(kPrefix)) return error(404, "no sync API at " + req.path);
  const std::string rest = req.path.substr(kPrefix.size());
  const auto slash = rest.find('/');
  if (slash == std::string::npos) return error(404, "no sync API at " + req.path);
  const std::string code = rest.substr(0, slash);
  const std::string what = rest.substr(slash + 1);
  try {
    store::check_patient_code(code);
  } catch (const std::exception& e) {
    return error(400, e.what());
  }
  // A home system's token is its patient's: it reaches that patient's uploads only.
  if (req.principal.role == live::Role::patient && req.principal.patient_code != code)
    return error(403, "this token may reach only its own patient's sessions and plans");
  try {
    if (what == "plan") {
      if (req.method != "GET") return error(405, "GET " + req.path);
      return next_plan(code);
    }
    if (what == "plan/delivered") {
      if (req.method != "POST") return error(405, "POST {\"plan\": ID} to " + req.path);
      return plan_delivered(code, req);
    }
    if (what == "sessions") {
      if (req.method != "POST") return error(405, "POST an offer to " + req.path);
      return offer(code, req);
    }
    if (what.starts_with("logs/")) {
      const std::string sha = what.substr(5);
      if (!is_sha256_hex(sha)) return error(400, "a log is named by its SHA-256 (64 hex digits)");
      if (req.method == "GET" || req.method == "HEAD") return log_status(code, sha);
      if (req.method == "PUT") return put_chunk(code, sha, req);
      return error(405, req.method + " not allowed on " + req.path);
    }
  } catch (const InputError& e) {
    if (cfg_.log) cfg_.log(std::string("sync: ") + e.what());
    return error(500, e.what());
  }
  return error(404, "no sync API at " + req.path);
}

ApiResponse ClinicSync::offer(const std::string& code, const live::ApiRequest& req) {
  Offer o;
  try {
    o = offer_from_json(req.body);
  } catch (const std::exception& e) {
    return error(400, e.what());
  }
  if (o.patient.code != code)
    return error(400, "the offer is for patient '" + o.patient.code + "', the path for '" + code + "'");
  if (o.log_bytes > kMaxLogBytes) return error(413, "raw log larger than this server accepts");
  store::SyncStore sync(*cfg_.store);
  const std::string key = origin_key(o);
  if (const auto had = sync.find_received(code, key))
    return answer(200, {{"state", "stored"}, {"session", had->session}, {"already", true}});
  const auto log = complete_log(code, o.sha256);
  if (!log) {
    return answer(200, {{"state", "upload"},
                        {"sha256", o.sha256},
                        {"bytes", size_or_zero(partial_path(code, o.sha256))}});
  }
  if (size_or_zero(*log) != o.log_bytes)
    return error(409, "the offered size of log " + o.sha256 + " is not the stored log's");
  if (!cfg_.store->find_patient(code)) {
    try {
      cfg_.store->add_patient(o.patient);
    } catch (const UsageError& e) {  // e.g. arm lengths out of range: the offer is wrong
      return error(400, std::string("offer: ") + e.what());
    }
  }
  store::SessionRecord s = o.session;
  s.raw_log = *log;
  const std::int64_t id =
      sync.import_session(s, o.trials, o.controls, key, o.log_bytes, req.principal.label);
  if (cfg_.log)
    cfg_.log("sync: patient " + code + ": session " + std::to_string(id) + " stored (" +
             std::to_string(o.trials.size()) + " trials, log " + o.sha256.substr(0, 12) + ")");
  return answer(201, {{"state", "stored"}, {"session", id}, {"already", false}});
}

ApiResponse ClinicSync::next_plan(const std::string& code) {
  store::SyncStore sync(*cfg_.store);
  const auto plan = sync.undelivered_plan(code);
  if (!plan) return answer(200, {{"state", "none"}});
  json plan_json = json::parse(plan->plan_json, nullptr, false);
  if (plan_json.is_discarded()) return error(500, "prescribed plan " + std::to_string(plan->id) + " is not JSON");
  return answer(200, {{"state", "plan"},
                      {"id", plan->id},
                      {"plan", std::move(plan_json)},
                      {"author", plan->author},
                      {"created_at", plan->created_at}});
}

ApiResponse ClinicSync::plan_delivered(const std::string& code, const live::ApiRequest& req) {
  const json j = json::parse(req.body, nullptr, false);
  if (!j.is_object() || !j.contains("plan") || !j["plan"].is_number_integer())
    return error(400, "POST {\"plan\": ID} (the id GET .../plan answered)");
  const auto id = j["plan"].get<std::int64_t>();
  try {
    store::SyncStore(*cfg_.store).mark_plan_delivered(code, id);
  } catch (const InputError& e) {
    return error(404, e.what());
  }
  if (cfg_.log)
    cfg_.log("sync: patient " + code + ": plan " + std::to_string(id) + " delivered");
  return answer(200, {{"state", "delivered"}, {"plan", id}});
}

ApiResponse ClinicSync::log_status(const std::string& code, const std::string& sha) {
  if (const auto log = complete_log(code, sha))
    return answer(200, {{"sha256", sha}, {"bytes", size_or_zero(*log)}, {"complete", true}});
  return answer(200, {{"sha256", sha},
                      {"bytes", size_or_zero(partial_path(code, sha))},
                      {"complete", false}});
}

ApiResponse ClinicSync::put_chunk(const std::string& code, const std::string& sha,
                                  const live::ApiRequest& req) {
  const auto offset = parse_count(live::query_parameter(req.target, "offset"));
  const auto size = parse_count(live::query_parameter(req.target, "size"));
  if (!offset || !size || *size <= 0)
    return error(400, "PUT a chunk with ?offset=N&size=TOTAL (bytes)");
  if (*size > kMaxLogBytes) return error(413, "raw log larger than this server accepts");
  const auto format_name = live::query_parameter(req.target, "format").value_or("atlog");
  if (format_name != "atlog" && format_name != "imu_csv")
    return error(400, "format must be atlog or imu_csv");
  const auto format = format_name == "imu_csv" ? store::LogFormat::kImuCsv : store::LogFormat::kAtlog;
  if (const auto log = complete_log(code, sha))
    return answer(200, {{"sha256", sha}, {"bytes", size_or_zero(*log)}, {"complete", true}});
  const fs::path part = partial_path(code, sha);
  fs::create_directories(part.parent_path());
  const std::int64_t have = size_or_zero(part);
  if (*offset != have)
    return error(409, "offset " + std::to_string(*offset) + " but the server has " +
                          std::to_string(have) + " bytes of this log",
                 {{"bytes", have}});
  const auto len = static_cast<std::int64_t>(req.body.size());
  if (have + len > *size)
    return error(400, "the chunk goes past the log's size (" + std::to_string(*size) + " bytes)");
  if (len > 0) append_durably(part, req.body);
  if (have + len < *size)
    return answer(200, {{"sha256", sha}, {"bytes", have + len}, {"complete", false}});
  // The whole log is here: keep it only if it is the log the SHA-256 names.
  const std::string got = store::file_sha256(part);
  if (got != sha) {
    std::error_code ec;
    fs::remove(part, ec);
    if (cfg_.log) cfg_.log("sync: patient " + code + ": log " + sha.substr(0, 12) + " discarded (SHA-256 mismatch)");
    return error(422, "raw log SHA-256 mismatch: the " + std::to_string(*size) +
                          " bytes received hash to " + got + ", not " + sha +
                          "; the upload was discarded, nothing stored",
                 {{"bytes", 0}});
  }
  const fs::path final_path = log_path(code, sha, format);
  fs::create_directories(final_path.parent_path());
  fs::rename(part, final_path);
  fsync_dir(final_path.parent_path());
  return answer(200, {{"sha256", sha}, {"bytes", *size}, {"complete", true}});
}

}  // namespace armtrack::sync
