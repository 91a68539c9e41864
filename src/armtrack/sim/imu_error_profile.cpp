#include "armtrack/sim/imu_error_profile.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/core/units.hpp"

namespace armtrack::sim {

namespace {

using units::deg_to_rad;
using units::g_to_mps2;

Vec3 deg(double x, double y, double z) {
  return Vec3(deg_to_rad(x), deg_to_rad(y), deg_to_rad(z));
}
Vec3 milli_g(double x, double y, double z) {
  return Vec3(g_to_mps2(x * 1e-3), g_to_mps2(y * 1e-3), g_to_mps2(z * 1e-3));
}

constexpr double kAccLsbG = 2.522e-3;    // §3.3.1: 2.522 mg/LSB
constexpr double kGyroLsbDeg = 0.07326;  // §3.3.1: 0.07326 °/s/LSB in the ±300 °/s range

}  // namespace

ImuErrorProfile ImuErrorProfile::adis16350() {
  ImuErrorProfile p;
  p.name = "adis16350-thesis";

  TriadErrorParams& g = p.gyro;
  g.power_on_bias_sigma = deg(0.1568, 0.8228, 0.4963);  // Table 4.8 magnitudes
  g.temp_coeff = deg(-0.007, -0.075, 0.056);            // Table 4.7
  // Figure 4.17: the x gyro swings ~0.5 °/s over the heat-gun/cold-spray range, curved, with a
  // linear-fit correlation of only 0.568; a quadratic term reproduces that shape.
  g.temp_coeff2 = deg(0.0006, 0.0, 0.0);
  g.white_noise_density = deg(0.1148, 0.0821, 0.0952);  // Table 4.9, °/√s
  // Not measured in the thesis: ADIS16350 datasheet order of magnitude (in-run bias stability
  // 0.015 °/s); the rate random walk is set so it takes over from the floor after ~1000 s.
  g.bias_instability = deg(0.015, 0.015, 0.015);
  g.bias_correlation_time_s = 100.0;
  g.rate_random_walk = deg(5.5e-4, 5.5e-4, 5.5e-4);
  g.scale_factor_sigma = Vec3::Constant(0.005);
  g.cross_axis_sigma_rad = deg_to_rad(0.05);
  g.range = deg_to_rad(300.0);
  g.lsb = deg_to_rad(kGyroLsbDeg);

  TriadErrorParams& a = p.acc;
  a.range = g_to_mps2(10.0);
  a.lsb = g_to_mps2(kAccLsbG);
  // Table 4.5 offsets, in LSB of 2.522 mg.
  a.power_on_bias_sigma = Vec3(10.86, 18.51, 2.35) * g_to_mps2(kAccLsbG);
  // Table 4.4 was measured on the raw output, which is the negated specific force (§3.4.3).
  a.temp_coeff = milli_g(-3.73, 3.13, 5.98);
  a.temp_coeff2 = Vec3::Zero();
  // Table 4.6 as printed (m/s²·√s) was measured on quantised output at the Allan run's rate; the
  // sense element's own density is what remains after removing the LSB²/12 quantisation noise,
  // so a simulated capture at that rate shows Table 4.6 again.
  const double quantisation_var = a.lsb * a.lsb / 12.0 / kThesisAllanRateHz;
  const Vec3 table_4_6(0.0028, 0.0016, 0.0017);
  for (int i = 0; i < 3; ++i) {
    a.white_noise_density[i] = std::sqrt(table_4_6[i] * table_4_6[i] - quantisation_var);
  }
  // Bias instability and rate random walk: the thesis measured neither for the accelerometers, and
  // the datasheet's in-run bias stability (0.7 mg) belongs with its velocity random walk of
  // 2 m/s/√h, 12–21 × Table 4.6: with Table 4.6 it would put the flicker floor above the white
  // noise already at 1 s, where the thesis read its −½ line (§4.2.1: plots 40 ms…33.6 s, read
  // for the random walk only). Scaled with the VRW, per axis, the datasheet's Allan curve keeps
  // its shape: the floor meets the white noise at ≈ 50 s (past the thesis' longest τ; it adds
  // ≤ 1.5 % at 1 s) and the rate random walk, also scaled, takes over after ~1000 s as for the
  // gyros. The flicker band is the full default 0.5…5000 s, so an Allan analysis reads B itself.
  constexpr double kDatasheetVrw = 2.0 / 60.0;  // 2 m/s/√h in m/s²·√s
  for (int i = 0; i < 3; ++i) {
    const double scale = table_4_6[i] / kDatasheetVrw;
    a.bias_instability[i] = g_to_mps2(0.7e-3) * scale;
    a.rate_random_walk[i] = g_to_mps2(0.025e-3) * scale;
  }
  a.bias_correlation_time_s = 100.0;
  a.scale_factor_sigma = Vec3::Constant(0.005);
  a.cross_axis_sigma_rad = deg_to_rad(0.05);
  return p;
}

ImuErrorProfile ImuErrorProfile::ideal() {
  ImuErrorProfile p = adis16350();
  p.name = "ideal";
  p.enabled = ErrorSwitches{false, false, false, false, false, false, false, false};
  return p;
}

namespace {

using nlohmann::json;

json vec_json(const Vec3& v) {
  return json::array({v.x(), v.y(), v.z()});
}

struct Reader {
  const std::string& source;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(source + ": key '" + key + "': " + what);
  }
  void number(const json& j, const std::string& prefix, const char* key, double& out) const {
    if (!j.contains(key)) return;
    const json& v = j.at(key);
    if (!v.is_number()) fail(prefix + key, "expected a number");
    out = v.get<double>();
    if (!std::isfinite(out)) fail(prefix + key, "not finite");
  }
  void vec(const json& j, const std::string& prefix, const char* key, Vec3& out) const {
    if (!j.contains(key)) return;
    const json& v = j.at(key);
    if (!v.is_array() || v.size() != 3) fail(prefix + key, "expected an array of 3 numbers");
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail(prefix + key, "expected an array of 3 numbers");
      out[i] = v[i].get<double>();
    }
  }
  void boolean(const json& j, const std::string& prefix, const char* key, bool& out) const {
    if (!j.contains(key)) return;
    if (!j.at(key).is_boolean()) fail(prefix + key, "expected true or false");
    out = j.at(key).get<bool>();
  }
  void triad(const json& j, const std::string& prefix, TriadErrorParams& t) const {
    if (!j.is_object()) fail(prefix, "expected an object");
    vec(j, prefix, "power_on_bias_sigma", t.power_on_bias_sigma);
    vec(j, prefix, "temp_coeff", t.temp_coeff);
    vec(j, prefix, "temp_coeff2", t.temp_coeff2);
    vec(j, prefix, "white_noise_density", t.white_noise_density);
    vec(j, prefix, "bias_instability", t.bias_instability);
    number(j, prefix, "bias_correlation_time_s", t.bias_correlation_time_s);
    if (j.contains("bias_model")) {
      const json& m = j.at("bias_model");
      if (m == "flicker")
        t.bias_model = TriadErrorParams::BiasModel::kFlicker;
      else if (m == "gauss_markov")
        t.bias_model = TriadErrorParams::BiasModel::kGaussMarkov;
      else
        fail(prefix + "bias_model", "expected \"flicker\" or \"gauss_markov\"");
    }
    number(j, prefix, "flicker_tau_min_s", t.flicker_tau_min_s);
    number(j, prefix, "flicker_tau_max_s", t.flicker_tau_max_s);
    vec(j, prefix, "rate_random_walk", t.rate_random_walk);
    vec(j, prefix, "scale_factor_sigma", t.scale_factor_sigma);
    number(j, prefix, "cross_axis_sigma_rad", t.cross_axis_sigma_rad);
    number(j, prefix, "range", t.range);
    number(j, prefix, "lsb", t.lsb);
    if (t.bias_correlation_time_s <= 0) fail(prefix + "bias_correlation_time_s", "must be > 0");
    if (t.flicker_tau_min_s <= 0) fail(prefix + "flicker_tau_min_s", "must be > 0");
    if (!(t.flicker_tau_max_s > t.flicker_tau_min_s) ||
        t.flicker_tau_max_s > 1e9 * t.flicker_tau_min_s)
      fail(prefix + "flicker_tau_max_s", "must be > flicker_tau_min_s (and at most 1e9 × it)");
    if (t.range <= 0) fail(prefix + "range", "must be > 0");
    if (t.lsb <= 0) fail(prefix + "lsb", "must be > 0");
  }
};

json triad_json(const TriadErrorParams& t) {
  return json{{"power_on_bias_sigma", vec_json(t.power_on_bias_sigma)},
              {"temp_coeff", vec_json(t.temp_coeff)},
              {"temp_coeff2", vec_json(t.temp_coeff2)},
              {"white_noise_density", vec_json(t.white_noise_density)},
              {"bias_instability", vec_json(t.bias_instability)},
              {"bias_model",
               t.bias_model == TriadErrorParams::BiasModel::kFlicker ? "flicker" : "gauss_markov"},
              {"flicker_tau_min_s", t.flicker_tau_min_s},
              {"flicker_tau_max_s", t.flicker_tau_max_s},
              {"bias_correlation_time_s", t.bias_correlation_time_s},
              {"rate_random_walk", vec_json(t.rate_random_walk)},
              {"scale_factor_sigma", vec_json(t.scale_factor_sigma)},
              {"cross_axis_sigma_rad", t.cross_axis_sigma_rad},
              {"range", t.range},
              {"lsb", t.lsb}};
}

}  // namespace

ImuErrorProfile ImuErrorProfile::from_json_text(const std::string& text,
                                                const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(source + ": offset " + std::to_string(e.byte) + ": not valid JSON");
  } catch (const json::out_of_range&) {  // the parser's number overflow (fuzz_config_json)
    throw InputError(source + ": not valid JSON (a number out of range)");
  }
  if (!j.is_object()) throw InputError(source + ": expected a JSON object");
  const Reader r{source};
  ImuErrorProfile p = adis16350();
  if (j.contains("name")) {
    if (!j["name"].is_string()) r.fail("name", "expected a string");
    p.name = j["name"].get<std::string>();
  }
  r.number(j, "", "reference_temp_c", p.reference_temp_c);
  r.number(j, "", "thermal_lag_s", p.thermal_lag_s);
  double taps = p.filter_taps;
  r.number(j, "", "filter_taps", taps);
  if (taps < 1 || taps > 256 || taps != static_cast<int>(taps))
    r.fail("filter_taps", "must be an integer 1..256");
  p.filter_taps = static_cast<int>(taps);
  r.number(j, "", "internal_rate_hz", p.internal_rate_hz);
  r.number(j, "", "sample_rate_hz", p.sample_rate_hz);
  r.number(j, "", "sample_jitter_s", p.sample_jitter_s);
  if (p.thermal_lag_s < 0) r.fail("thermal_lag_s", "must be >= 0");
  if (p.internal_rate_hz <= 0) r.fail("internal_rate_hz", "must be > 0");
  if (p.sample_rate_hz <= 0) r.fail("sample_rate_hz", "must be > 0");
  if (p.sample_jitter_s < 0) r.fail("sample_jitter_s", "must be >= 0");
  if (j.contains("gyro")) r.triad(j["gyro"], "gyro.", p.gyro);
  if (j.contains("acc")) r.triad(j["acc"], "acc.", p.acc);
  if (j.contains("enabled")) {
    const json& e = j["enabled"];
    if (!e.is_object()) r.fail("enabled", "expected an object");
    ErrorSwitches& s = p.enabled;
    r.boolean(e, "enabled.", "power_on_bias", s.power_on_bias);
    r.boolean(e, "enabled.", "temperature", s.temperature);
    r.boolean(e, "enabled.", "white_noise", s.white_noise);
    r.boolean(e, "enabled.", "bias_instability", s.bias_instability);
    r.boolean(e, "enabled.", "rate_random_walk", s.rate_random_walk);
    r.boolean(e, "enabled.", "scale_and_cross_axis", s.scale_and_cross_axis);
    r.boolean(e, "enabled.", "filter", s.filter);
    r.boolean(e, "enabled.", "jitter", s.jitter);
  }
  return p;
}

ImuErrorProfile ImuErrorProfile::load(const std::filesystem::path& path) {
  return from_json_text(read_text_file(path, "cannot open the error profile"), path.string());
}

std::string ImuErrorProfile::to_json_text() const {
  const ErrorSwitches& s = enabled;
  json j{{"name", name},
         {"reference_temp_c", reference_temp_c},
         {"thermal_lag_s", thermal_lag_s},
         {"filter_taps", filter_taps},
         {"internal_rate_hz", internal_rate_hz},
         {"sample_rate_hz", sample_rate_hz},
         {"sample_jitter_s", sample_jitter_s},
         {"enabled",
          {{"power_on_bias", s.power_on_bias},
           {"temperature", s.temperature},
           {"white_noise", s.white_noise},
           {"bias_instability", s.bias_instability},
           {"rate_random_walk", s.rate_random_walk},
           {"scale_and_cross_axis", s.scale_and_cross_axis},
           {"filter", s.filter},
           {"jitter", s.jitter}}},
         {"gyro", triad_json(gyro)},
         {"acc", triad_json(acc)}};
  return j.dump(2) + "\n";
}

}  // namespace armtrack::sim
