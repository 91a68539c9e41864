// Accuracy benchmark of the arm tracker on simulated rehabilitation sessions (issue 6 targets),
// plus the single-IMU position baselines, and a throughput benchmark of ArmTracker::update.
//
//   bench_arm [--seeds N] [--first-seed S] [--blocks B] [--ideal] [--verbose]
//   bench_arm --free-motion [--seeds N] ...   (`rehab-free-motion`: no start protocol; hook tip
//                                              per block after the calibration became confident;
//                                              --trace-calibration: each fit's criteria)
//   bench_arm --cable-model foreign ...   (the cable through sim::ForeignCableModel, parameters
//                                          drawn per seed, instead of the CS109AV model)
//   bench_arm --cable [--cable-model cs109av|foreign] [--cable-pattern session|foreign] [--seeds N]
//                                         (hook opening alone: cable model + HookOpening, no IMUs)
//   bench_arm --scenario rehab-walking [--torso] [--seeds N] ...   (moving trunk: hook tip, elbow,
//                                              orientation per block relative to the trunk, and
//                                              in the world-levelled shoulder frame)
//   bench_arm --slip DEG [--slip-upper-arm]   (the forearm's, or upper arm's, sensor turns by
//                                              DEG on its segment 30 s into the first block)
//   bench_arm --benchmark_filter=.        (Google Benchmark throughput run)
//
// Each seed is one session of `rehab-session` (start protocol + B exercise blocks of 60 s) through
// the thesis' ADIS16350 error model (bias per power cycle, temperature drift, noise, bias
// instability, scale/cross-axis, filter, jitter; LSB quantisation and range clipping of the output
// stage) and the CS109AV cable model. Scores are RMS errors over each exercise block.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/forearm_tracker.hpp"
#include "armtrack/arm/free_motion_elbow.hpp"
#include "armtrack/arm/hook_opening.hpp"
#include "armtrack/arm/moving_trunk.hpp"
#include "armtrack/arm/strapdown.hpp"
#include "armtrack/calib/calibration_file.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/sim/cable_foreign.hpp"
#include "armtrack/sim/cable_sensor.hpp"
#include "armtrack/sim/hinge_chain.hpp"
#include "armtrack/simulate/simulated_arm.hpp"

namespace {

using namespace armtrack;

struct SessionData {
  std::shared_ptr<const sim::ArmSession> session;
  arm::ArmConfig config;
  std::vector<ImuSample> ua, fa, torso;  // torso: with --torso only
  Vec3 torso_acc_bias = Vec3::Zero();     // its accelerometer's power-on bias (diagnosis)
  std::vector<double> cable;
  /// True gyro bias of each sample after the tracker's temperature compensation (what the
  /// tracker's bias estimate should equal), sensor frames, rad/s: power-on + temperature residual
  /// + bias instability + rate random walk.
  std::vector<std::array<Vec3, 2>> true_bias;
  std::vector<Vec3> true_scale;  ///< gyro scale-factor errors (diagonal of the device matrix − 1)
  std::vector<Vec3> true_acc_scale;  ///< the same of the accelerometers
};

sim::ErrorSwitches g_switches;  // --off NAME: diagnostic ablation of one error source
bool g_acc_drift_off = false;   // --off acc_drift: accelerometer bias instability and RRW zero
bool g_gyro_scale_off = false;  // --off gyro_scale / acc_scale / cross_axis: that part of the
bool g_acc_scale_off = false;   // scale-and-cross-axis errors zero
bool g_acc_offset_off = false;  // --off acc_offset: accelerometer power-on bias zero
bool g_gyro_offset_off = false;  // --off gyro_offset: gyro power-on bias zero
bool g_torso_acc_offset_off = false;   // --off torso_acc_offset: the torso IMU's, subtracted
bool g_torso_gyro_offset_off = false;  // --off torso_gyro_offset
double g_cable_trace_mm = std::numeric_limits<double>::infinity();  // --cable-trace MM
bool g_cross_axis_off = false;
bool g_free_motion = false;     // --free-motion: `rehab-free-motion` sessions (no start protocol)
bool g_foreign_cable = false;   // --cable-model foreign: the cable through sim::ForeignCableModel
std::vector<std::string> g_foreign_off;  // --foreign-off NAME: one foreign-cable error source zero

/// The foreign family's draw for a seed, with the --foreign-off sources switched off.
sim::ForeignCableParams foreign_params(std::uint64_t seed) {
  sim::ForeignCableParams p = sim::ForeignCableParams::draw(seed);
  for (const std::string& n : g_foreign_off) {
    if (n == "adc") p.adc_bits = 16;
    if (n == "noise") p.noise_lsb = 0;
    if (n == "spikes") p.spike_rate = 0;
    if (n == "drift") p.temp_drift_mm = 0;
    if (n == "backlash") p.backlash_mm = 0;
    if (n == "rest") p.rest_shift_probability = 0;
    if (n == "slips") p.open_slip_rate = 0;
    if (n == "stretch") p.stretch_per_mm = p.creep_mm = 0;
    if (n == "bow") p.bow = p.gain_error = 0;
  }
  return p;
}
bool g_walking = false;         // --scenario rehab-walking: the trunk moves (walks, leans, turns)
bool g_torso = false;           // --torso: with a torso IMU (rehab-walking-torso)
bool g_trace_trunk = false;     // --trace with --scenario rehab-walking: the trunk estimate every 5 s
double g_slip_deg = 0;          // --slip DEG: a strap slip 30 s into the first exercise block
int g_slip_segment = 1;         // --slip-upper-arm: of the upper arm's sensor (else the forearm's)
int g_slips = 0;                // strap slips the tracker detected, all sessions
std::vector<double> g_slip_delay;  // --slip: seconds from the slip to its detection, per session

SessionData generate(std::uint64_t seed, int blocks, bool errors) {
  sim::ScenarioOptions o;
  o.seed = seed;
  o.errors = errors;
  o.profile.enabled = g_switches;
  if (g_gyro_scale_off) o.profile.gyro.scale_factor_sigma.setZero();
  if (g_acc_scale_off) o.profile.acc.scale_factor_sigma.setZero();
  if (g_acc_offset_off) o.profile.acc.power_on_bias_sigma.setZero();
  if (g_gyro_offset_off) o.profile.gyro.power_on_bias_sigma.setZero();
  if (g_cross_axis_off) {
    o.profile.gyro.cross_axis_sigma_rad = 0;
    o.profile.acc.cross_axis_sigma_rad = 0;
  }
  if (g_acc_drift_off) {
    o.profile.acc.bias_instability.setZero();
    o.profile.acc.rate_random_walk.setZero();
  }
  sim::ArmSessionParams p = g_free_motion ? sim::free_motion_session_params()
                            : g_walking  ? sim::walking_session_params(g_torso)
                                         : sim::ArmSessionParams{};
  p.blocks = blocks;
  auto sc = sim::make_arm_session_scenario(p, o);
  SessionData d;
  d.session = sc.session;
  d.config = simulate::arm_config_of(*sc.scenario->arm_description());
  const std::size_t n = d.session->sample_count();
  d.ua.resize(n);
  d.fa.resize(n);
  d.cable.resize(n);
  d.true_bias.resize(n);
  if (g_walking && g_torso) {
    d.torso.resize(n);
    if (errors) d.torso_acc_bias = sc.scenario->error_model(2).device().acc_bias;
  }
  if (errors) {
    for (int s = 0; s < 2; ++s) {
      d.true_scale.push_back(sc.scenario->error_model(s).device().gyro_matrix.diagonal() -
                             Vec3::Ones());
      d.true_acc_scale.push_back(sc.scenario->error_model(s).device().acc_matrix.diagonal() -
                                 Vec3::Ones());
    }
  }
  sim::BoardSource& src = sc.scenario->source();
  std::mt19937_64 rng(seed ^ 0xC0FFEEull);
  std::normal_distribution<double> adc_noise(0.0,
                                             errors ? sim::CableSensorParams{}.noise_counts : 0);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = d.session->sample_time(k);
    const sim::BoardReading r = src.sample(t);
    ImuSample* out[2] = {&d.ua[k], &d.fa[k]};
    for (int s = 0; s < 2; ++s) {
      ImuSample& x = *out[s];
      x.t = t;
      x.counter = static_cast<std::uint32_t>(k);
      const auto& prof = sc.scenario->error_model(s).profile();
      for (int i = 0; i < 3; ++i) {
        x.gyr[i] =
            errors ? sim::apply_device_output_stage(r.imu[s].gyr[i], prof.gyro) : r.imu[s].gyr[i];
        x.acc[i] =
            errors ? sim::apply_device_output_stage(r.imu[s].acc[i], prof.acc) : r.imu[s].acc[i];
      }
      x.temp_c = r.imu[s].temp_c;
      if (errors) {
        const sim::ImuErrorModel& em = sc.scenario->error_model(s);
        ImuSample b;
        b.temp_c = x.temp_c;
        b.gyr = em.gyro_bias_at(x.temp_c) + em.gyro_noise_state().gauss_markov +
                em.gyro_noise_state().random_walk;
        b.acc.setZero();
        calib::apply(s == 0 ? d.config.upper_arm_sensor : d.config.forearm_sensor, b);
        d.true_bias[k][s] = b.gyr;
      } else {
        d.true_bias[k][s].setZero();
      }
    }
    if (!d.torso.empty()) {
      ImuSample& x = d.torso[k];
      x.t = t;
      x.counter = static_cast<std::uint32_t>(k);
      const auto& prof = sc.scenario->error_model(2).profile();
      for (int i = 0; i < 3; ++i) {
        x.gyr[i] = errors ? sim::apply_device_output_stage(r.imu[2].gyr[i], prof.gyro) : r.imu[2].gyr[i];
        x.acc[i] = errors ? sim::apply_device_output_stage(r.imu[2].acc[i], prof.acc) : r.imu[2].acc[i];
      }
      x.temp_c = r.imu[2].temp_c;
      // --off torso_acc_offset / torso_gyro_offset: its power-on bias taken out (diagnosis).
      if (g_torso_acc_offset_off) x.acc -= sc.scenario->error_model(2).device().acc_bias;
      if (g_torso_gyro_offset_off) x.gyr -= sc.scenario->error_model(2).device().gyro_bias;
    }
    // The board digitises the magnet position on its 12-bit ADC; the PC converts back to mm.
    const double counts = std::round(sim::cable_counts_exact(r.cable_mm) + adc_noise(rng));
    d.cable[k] = errors ? sim::cable_mm_from_counts(counts) : r.cable_mm;
  }
  if (g_foreign_cable && errors) {
    sim::ForeignCableModel cable(foreign_params(seed), seed);
    for (std::size_t k = 0; k < n; ++k) {
      const double t = d.session->sample_time(k);
      d.cable[k] = cable.reading_mm(t, d.session->truth(t).cable_mm);
    }
  }
  if (g_slip_deg != 0) {
    // From t_slip the sensor sits turned on its segment: its samples rotated (v_new = q·v_old).
    const Vec3 axis = g_slip_segment == 1 ? Vec3(0.3, -0.4, 1.0) : Vec3(0.5, 0.3, 1.0);
    const Quat q = quat_from_rotvec(units::deg_to_rad(g_slip_deg) * axis.normalized());
    double t_slip = 0;
    for (const sim::ArmBlock& b : d.session->blocks()) {
      if (b.exercise) {
        t_slip = b.t0 + 30.0;
        break;
      }
    }
    std::vector<ImuSample>& v = g_slip_segment == 1 ? d.fa : d.ua;
    for (ImuSample& x : v) {
      if (x.t < t_slip) continue;
      x.gyr = q * x.gyr;
      x.acc = q * x.acc;
    }
  }
  return d;
}

// ---- hook opening alone (--cable): the cable models and HookOpening, no IMUs, no tracker -------

/// One session's cable: the reading the tracker gets and the true hook opening, per sample; the
/// 60-s windows scored (the exercise blocks of a rehab session, or all of a foreign pattern).
struct CableSession {
  std::vector<double> reading, truth;
  std::vector<std::pair<std::size_t, std::size_t>> blocks;
  double rate_hz = kDefaultRateHz;
  double hook_per_cable = 2.22;
};

CableSession cable_session(std::uint64_t seed, int blocks, bool foreign_model, bool foreign_pattern) {
  CableSession c;
  std::vector<double> pull;
  if (foreign_pattern) {
    const std::vector<double> hook = sim::foreign_hook_pattern(seed, 60.0 * blocks, c.rate_hz);
    for (std::size_t k = 0; k < hook.size(); ++k) {
      c.truth.push_back(hook[k]);
      pull.push_back(hook[k] / c.hook_per_cable);
    }
    const std::size_t per = static_cast<std::size_t>(60.0 * c.rate_hz);
    for (std::size_t k = 0; k + per <= hook.size(); k += per) c.blocks.emplace_back(k, k + per);
  } else {
    sim::ScenarioOptions o;
    o.seed = seed;
    sim::ArmSessionParams p = g_free_motion ? sim::free_motion_session_params() : sim::ArmSessionParams{};
    p.blocks = blocks;
    const auto sc = sim::make_arm_session_scenario(p, o);
    c.rate_hz = sc.session->params().rate_hz;
    c.hook_per_cable = p.hook_per_cable;
    const auto time = [&](std::size_t k) { return sc.session->sample_time(k); };
    for (std::size_t k = 0; k < sc.session->sample_count(); ++k) {
      const sim::ArmTruth tr = sc.session->truth(time(k));
      c.truth.push_back(tr.hook_open_mm);
      pull.push_back(tr.cable_mm);
    }
    for (const sim::ArmBlock& b : sc.session->blocks()) {
      if (!b.exercise) continue;
      c.blocks.emplace_back(static_cast<std::size_t>(std::ceil(b.t0 * c.rate_hz)),
                            std::min(pull.size(), static_cast<std::size_t>(std::ceil(b.t1 * c.rate_hz))));
    }
  }
  if (foreign_model) {
    sim::ForeignCableModel m(foreign_params(seed), seed);
    for (std::size_t k = 0; k < pull.size(); ++k)
      c.reading.push_back(m.reading_mm(static_cast<double>(k) / c.rate_hz, pull[k]));
  } else {
    // What generate() feeds the tracker: MotionScenario's CS109AV magnet model, the 12-bit ADC.
    sim::CableSensorParams cp;
    cp.hook_per_cable = c.hook_per_cable;
    sim::CableSensorModel m(cp, seed);
    std::mt19937_64 rng(seed ^ 0xC0FFEEull);
    std::normal_distribution<double> adc_noise(0.0, cp.noise_counts);
    for (double x : pull) {
      const double magnet = m.magnet_mm(x);
      c.reading.push_back(sim::cable_mm_from_counts(
          std::round(sim::cable_counts_exact(magnet) + adc_noise(rng))));
    }
  }
  return c;
}

struct CableScore {
  double block_rms = 0, session_rms = 0, max_abs = 0, closed_rms = 0, open_rms = 0;
  double false_open_s = 0, false_closed_s = 0;  // truth closed read > 1 mm; truth > 2 mm read 0
};

arm::HookOpeningParams g_hook;  // --hook-set name=value: one HookOpeningParams field (tuning)

bool set_hook_param(const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  using H = arm::HookOpeningParams;
  static const std::pair<const char*, double H::*> fields[] = {
      {"closed_band_mm", &H::closed_band_mm}, {"settle_s", &H::settle_s},
      {"settle_span_mm", &H::settle_span_mm}, {"open_detect_mm", &H::open_detect_mm},
      {"glitch_mm", &H::glitch_mm},           {"noise_tau_s", &H::noise_tau_s},
      {"settle_rate_mm_s", &H::settle_rate_mm_s}, {"zero_tau_s", &H::zero_tau_s},
      {"wide_band_mm", &H::wide_band_mm},     {"wide_settle_s", &H::wide_settle_s},
      {"step_mm", &H::step_mm}};
  for (const auto& [name, field] : fields) {
    if (k == name) {
      g_hook.*field = v;
      return true;
    }
  }
  return false;
}

CableScore score_cable(const CableSession& c) {
  arm::HookOpeningParams hp = g_hook;
  hp.hook_per_cable = c.hook_per_cable;
  arm::HookOpening hook(hp, c.rate_hz);
  std::vector<double> est(c.reading.size());
  for (std::size_t k = 0; k < est.size(); ++k) {
    est[k] = hook.update(c.reading[k]);
    if (std::abs(est[k] - c.truth[k]) > g_cable_trace_mm)  // --cable-trace MM
      std::printf("  %8.2f s truth %6.2f est %6.2f reading %8.3f zero %8.3f %s noise %.3f steps %ld\n", k / c.rate_hz,
                  c.truth[k], est[k], c.reading[k], hook.zero_mm(), hook.closed() ? "closed" : "open", hook.noise_mm(), hook.steps());
  }
  CableScore s;
  double all = 0, closed = 0, open = 0, n_closed = 0, n_open = 0, n = 0;
  for (const auto& [b0, b1] : c.blocks) {
    double sum = 0;
    for (std::size_t k = b0; k < b1; ++k) {
      const double e = est[k] - c.truth[k];
      sum += e * e;
      s.max_abs = std::max(s.max_abs, std::abs(e));
      (c.truth[k] > 0 ? open : closed) += e * e;
      (c.truth[k] > 0 ? n_open : n_closed) += 1;
      if (c.truth[k] == 0 && est[k] > 1.0) s.false_open_s += 1 / c.rate_hz;
      if (c.truth[k] > 2.0 && est[k] == 0) s.false_closed_s += 1 / c.rate_hz;
    }
    all += sum;
    n += static_cast<double>(b1 - b0);
    s.block_rms += std::sqrt(sum / static_cast<double>(b1 - b0)) / static_cast<double>(c.blocks.size());
  }
  s.session_rms = std::sqrt(all / n);
  s.closed_rms = n_closed > 0 ? std::sqrt(closed / n_closed) : 0;
  s.open_rms = n_open > 0 ? std::sqrt(open / n_open) : 0;
  return s;
}

int cable_accuracy(int seeds, std::uint64_t first, int blocks, bool foreign_pattern, bool verbose) {
  std::printf("cable model %s, opening pattern %s, HookOpening alone; RMS over each 60-s block\n",
              g_foreign_cable ? "foreign (ForeignCableParams::draw(seed))" : "own (CS109AV)",
              foreign_pattern ? "foreign (foreign_hook_pattern)" : "rehab session");
  std::printf("seed  block-mean  session  closed  open   max    false-open  false-closed\n");
  CableScore mean;
  double worst = 0;
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
    const CableScore s = score_cable(cable_session(seed, blocks, g_foreign_cable, foreign_pattern));
    std::printf("%4llu  %7.3f mm %7.3f  %6.3f %6.3f %6.2f  %6.1f s  %6.1f s\n",
                static_cast<unsigned long long>(seed), s.block_rms, s.session_rms, s.closed_rms,
                s.open_rms, s.max_abs, s.false_open_s, s.false_closed_s);
    if (verbose && g_foreign_cable)
      std::printf("      %s\n", foreign_params(seed).summary().c_str());
    const double sn = static_cast<double>(seeds);
    mean.block_rms += s.block_rms / sn;
    mean.session_rms += s.session_rms / sn;
    mean.closed_rms += s.closed_rms / sn;
    mean.open_rms += s.open_rms / sn;
    worst = std::max(worst, s.session_rms);
  }
  std::printf("\n| hook opening, %d seeds (%llu..) | mean of block RMS %.3f mm | mean session RMS "
              "%.3f mm | worst session %.3f mm | closed %.3f / open %.3f mm |\n",
              seeds, static_cast<unsigned long long>(first), mean.block_rms, mean.session_rms,
              worst, mean.closed_rms, mean.open_rms);
  return 0;
}

struct BlockScore {
  std::string name;
  int index = 0;  // 0 = first exercise block of the session
  double hook = 0, elbow = 0, upper_arm_deg = 0, forearm_deg = 0, hook_open = 0;
  double single_plain = 0, single_zupt = 0;  // hook-tip RMS of the one-IMU baselines, m
  // --split diagnostics: orientation error split into heading (about the body vertical) and
  // inclination, per segment, deg; gyro bias estimate − truth: its component about the vertical
  // (what drives heading) and its norm, per sensor, °/s.
  double head[2] = {0, 0}, incl[2] = {0, 0}, bias_v[2] = {0, 0}, bias_n[2] = {0, 0};
  int rests = 0, rests_detected = 0;  // true rests ≥ 1 s in the block, and those flagged
  double still = 0, still_held = 0,
         moving_held = 0;  // samples: truly still; still and flagged; moving and flagged
  double n = 0;
};

arm::ArmTrackerParams g_params;
bool g_split = false;

/// `--set name=value` overrides one ArmTrackerParams field (for tuning studies; defaults
/// otherwise).
bool set_param(const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  if (k == "slip_enabled") {  // the scripted start's strap-slip watch on (1) or off (0)
    g_params.slip.enabled = v != 0;
    return true;
  }
  using P = arm::ArmTrackerParams;
  using E = arm::TwoSegmentEkfParams;
  struct F {
    const char* name;
    double P::*field;  // a field of ArmTrackerParams, or of its `ekf` when null
    double E::*ekf_field;
  };
  static const F fields[] = {{"gyro_noise", nullptr, &E::gyro_noise},
                             {"acc_noise", nullptr, &E::acc_noise},
                             {"gyro_bias_walk", nullptr, &E::gyro_bias_walk},
                             {"gyro_scale_init", &P::gyro_scale_init, nullptr},
                             {"acc_scale_init", &P::acc_scale_init, nullptr},
                             {"acc_scale_walk", nullptr, &E::acc_scale_walk},
                             {"gyro_scale_walk", nullptr, &E::gyro_scale_walk},
                             {"acc_bias_walk", nullptr, &E::acc_bias_walk},
                             {"acc_model_rel", nullptr, &E::acc_model_rel},
                             {"acc_model_floor", nullptr, &E::acc_model_floor},
                             {"hinge_sigma", nullptr, &E::hinge_sigma},
                             {"rest_gyro_threshold", &P::rest_gyro_threshold, nullptr},
                             {"rest_window_s", &P::rest_window_s, nullptr}};
  for (const F& f : fields) {
    if (k == f.name) {
      (f.field ? g_params.*(f.field) : g_params.ekf.*(f.ekf_field)) = v;
      return true;
    }
  }
  // The flexion-pronation free-motion start (ElbowFreeMotionParams), prefixed "fm.".
  using M = arm::ElbowFreeMotionParams;
  static const std::pair<const char*, double M::*> fm_fields[] = {
      {"fm.min_motion_s", &M::min_motion_s},
      {"fm.estimate_interval_s", &M::estimate_interval_s},
      {"fm.all_starts_interval_s", &M::all_starts_interval_s},
      {"fm.window_s", &M::window_s},
      {"fm.lever_acc_sigma", &M::lever_acc_sigma},
      {"fm.axis_sigma_max", &M::axis_sigma_max},
      {"fm.heading_sigma_max", &M::heading_sigma_max},
      {"fm.length_tolerance", &M::length_tolerance},
      {"fm.long_axis_sigma_max", &M::long_axis_sigma_max},
      {"fm.replay_s", &M::replay_s}};
  for (const auto& [name, field] : fm_fields) {
    if (k == name) {
      g_params.free_motion_elbow.*field = v;
      return true;
    }
  }
  if (k == "fm.lever_alpha_half_width" || k == "fm.alpha_half_width") {
    (k == "fm.alpha_half_width" ? g_params.free_motion_elbow.alpha_half_width
                                : g_params.free_motion_elbow.lever_alpha_half_width) =
        static_cast<int>(v);
    return true;
  }
  if (k == "fm.fit_budget" || k == "fm.replay_per_sample" || k == "fm.replay_acc_every") {
    (k == "fm.fit_budget"          ? g_params.free_motion_elbow.fit_budget
     : k == "fm.replay_per_sample" ? g_params.free_motion_elbow.replay_per_sample
                                   : g_params.free_motion_elbow.replay_acc_every) =
        static_cast<std::size_t>(v);
    return true;
  }
  return false;
}

/// `--off NAME` switches one sensor error source off (diagnosis only: which error drives what).
bool set_off(const std::string& name) {
  struct S {
    const char* name;
    bool sim::ErrorSwitches::*field;
  };
  static const S switches[] = {{"power_on_bias", &sim::ErrorSwitches::power_on_bias},
                               {"temperature", &sim::ErrorSwitches::temperature},
                               {"white_noise", &sim::ErrorSwitches::white_noise},
                               {"bias_instability", &sim::ErrorSwitches::bias_instability},
                               {"rate_random_walk", &sim::ErrorSwitches::rate_random_walk},
                               {"scale_and_cross_axis", &sim::ErrorSwitches::scale_and_cross_axis},
                               {"filter", &sim::ErrorSwitches::filter},
                               {"jitter", &sim::ErrorSwitches::jitter}};
  struct Extra {
    const char* name;
    bool* flag;
  };
  const Extra extras[] = {{"acc_drift", &g_acc_drift_off},
                          {"gyro_scale", &g_gyro_scale_off},
                          {"acc_scale", &g_acc_scale_off},
                          {"cross_axis", &g_cross_axis_off},
                          {"acc_offset", &g_acc_offset_off},
                          {"gyro_offset", &g_gyro_offset_off},
                          {"torso_acc_offset", &g_torso_acc_offset_off},
                          {"torso_gyro_offset", &g_torso_gyro_offset_off}};
  for (const Extra& e : extras) {
    if (name == e.name) {
      *e.flag = true;
      return true;
    }
  }
  for (const S& x : switches) {
    if (name == x.name) {
      g_switches.*(x.field) = false;
      return true;
    }
  }
  return false;
}

std::vector<BlockScore> score(const SessionData& d, bool verbose, bool trace = false) {
  arm::ArmTracker tracker(d.config, g_params);
  const std::size_t n = d.ua.size();
  std::vector<arm::ArmPose> poses(n);
  std::vector<std::array<Vec3, 2>> biases(n);
  for (std::size_t k = 0; k < n; ++k) {
    poses[k] = tracker.update(d.ua[k], d.fa[k], d.cable[k]);
    biases[k] = {tracker.gyro_bias_upper_arm(), tracker.gyro_bias_forearm()};
  }
  g_slips += tracker.slips();
  if (g_slip_deg != 0) {
    // Detected where the confidence first dips after the slip (30 s into the first block).
    double t_slip = 0;
    for (const sim::ArmBlock& b : d.session->blocks()) {
      if (b.exercise) {
        t_slip = b.t0 + 30.0;
        break;
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (d.ua[k].t >= t_slip && poses[k].calibration_confidence < 1.0) {
        g_slip_delay.push_back(d.ua[k].t - t_slip);
        break;
      }
    }
  }
  if (verbose && tracker.slips() > 0)
    std::printf("  strap slips detected: %d (peak window/limit %.2f)\n", tracker.slips(),
                tracker.slip_monitor().peak_ratio());
  if (verbose && tracker.slips() == 0)
    std::printf("  no strap slip detected (peak window/limit %.2f)\n",
                tracker.slip_monitor().peak_ratio());
  if (!tracker.calibration().done) {
    std::fprintf(stderr, "calibration did not complete\n");
    return {};
  }
  if (verbose) {
    for (int seg = 0; seg < 2; ++seg) {
      const Eigen::Matrix3d cal = seg == 0 ? tracker.calibration().upper_arm_mounting
                                           : tracker.calibration().forearm_mounting;
      const Quat err = Quat(cal) * Quat(d.session->true_mounting(seg)).conjugate();
      const Vec3 rv = rotvec_from_quat(err);
      std::printf("  mounting %d: calibrated error %.2f° (segment-frame rotvec %.2f %.2f %.2f °)\n",
                  seg, units::rad_to_deg(rv.norm()), units::rad_to_deg(rv.x()),
                  units::rad_to_deg(rv.y()), units::rad_to_deg(rv.z()));
    }
  }
  if (verbose && !d.true_scale.empty()) {
    const Vec3 est[2] = {tracker.gyro_scale_upper_arm(), tracker.gyro_scale_forearm()};
    for (int seg = 0; seg < 2; ++seg) {
      std::printf("  gyro scale %d: estimated %+.4f %+.4f %+.4f, true %+.4f %+.4f %+.4f\n", seg,
                  est[seg].x(), est[seg].y(), est[seg].z(), d.true_scale[seg].x(),
                  d.true_scale[seg].y(), d.true_scale[seg].z());
    }
  }
  // One-IMU baselines on the forearm board, started in the still N-pose with the calibrated
  // mounting (what one board alone can also calibrate) and the gyro bias of the first 4 s.
  const double rate = d.config.rate_hz;
  const std::size_t k0 = static_cast<std::size_t>(4.5 * rate);
  Vec3 bias = Vec3::Zero();
  for (std::size_t k = static_cast<std::size_t>(0.5 * rate); k < k0; ++k) bias += d.fa[k].gyr;
  bias /= static_cast<double>(k0 - static_cast<std::size_t>(0.5 * rate));
  const Eigen::Matrix3d M = tracker.calibration().forearm_mounting;
  const Vec3 r_fa = d.config.forearm.sensor_position_m;
  const Vec3 p0 = Vec3(0, 0, -d.config.upper_arm.length_m) + r_fa;
  const Vec3 lever = M.transpose() * (Vec3(0, 0, -d.config.forearm.length_m) - r_fa);
  arm::StrapdownParams sp;
  sp.rate_hz = rate;
  arm::StrapdownTracker plain(sp);
  sp.zero_velocity_updates = true;
  arm::StrapdownTracker zupt(sp);
  plain.init(Quat(M), bias, p0, lever);
  zupt.init(Quat(M), bias, p0, lever);
  std::vector<Vec3> plain_hook(n, Vec3::Zero()), zupt_hook(n, Vec3::Zero());
  for (std::size_t k = k0; k < n; ++k) {
    plain.update(d.fa[k].gyr, d.fa[k].acc);
    zupt.update(d.fa[k].gyr, d.fa[k].acc);
    plain_hook[k] = plain.point();
    zupt_hook[k] = zupt.point();
  }

  if (trace) {
    // Error of each segment orientation as a body-frame rotation vector (z = heading), every 2 s.
    for (std::size_t k = 0; k < n; k += static_cast<std::size_t>(2 * rate)) {
      const double t = d.session->sample_time(k);
      const sim::ArmTruth tr = d.session->truth(t);
      const Vec3 eu =
          units::rad_to_deg(1.0) * rotvec_from_quat(poses[k].upper_arm * tr.upper_arm.conjugate());
      const Vec3 ef =
          units::rad_to_deg(1.0) * rotvec_from_quat(poses[k].forearm * tr.forearm.conjugate());
      std::printf("%6.1f ua %6.2f %6.2f %6.2f  fa %6.2f %6.2f %6.2f  hook %5.2f cm %s\n", t, eu.x(),
                  eu.y(), eu.z(), ef.x(), ef.y(), ef.z(), 100 * (poses[k].hook - tr.hook).norm(),
                  poses[k].at_rest ? "rest" : "");
    }
  }
  std::vector<BlockScore> out;
  for (const sim::ArmBlock& b : d.session->blocks()) {
    if (!b.exercise) continue;
    BlockScore s;
    s.name = b.name;
    s.index = static_cast<int>(out.size());
    int still_run = 0;
    bool detected_in_run = false;
    for (std::size_t k = 0; k < n; ++k) {
      const double t = d.session->sample_time(k);
      if (t < b.t0 || t >= b.t1) continue;
      const sim::ArmTruth tr = d.session->truth(t);
      const arm::ArmPose& p = poses[k];
      s.hook += (p.hook - tr.hook).squaredNorm();
      s.elbow += (p.elbow - tr.elbow).squaredNorm();
      s.upper_arm_deg +=
          std::pow(units::rad_to_deg(rotation_angle(p.upper_arm * tr.upper_arm.conjugate())), 2);
      s.forearm_deg +=
          std::pow(units::rad_to_deg(rotation_angle(p.forearm * tr.forearm.conjugate())), 2);
      s.hook_open += std::pow(p.hook_open_mm - tr.hook_open_mm, 2);
      s.single_plain += (plain_hook[k] - tr.hook).squaredNorm();
      s.single_zupt += (zupt_hook[k] - tr.hook).squaredNorm();
      const Quat qt[2] = {tr.upper_arm, tr.forearm};
      const Quat qe[2] = {p.upper_arm, p.forearm};
      const Vec3 be[2] = {biases[k][0], biases[k][1]};
      for (int g = 0; g < 2; ++g) {
        const Vec3 e = units::rad_to_deg(1.0) * rotvec_from_quat(qe[g] * qt[g].conjugate());
        s.head[g] += e.z() * e.z();
        s.incl[g] += e.x() * e.x() + e.y() * e.y();
        const Vec3 db = units::rad_to_deg(1.0) * (be[g] - d.true_bias[k][g]);
        const Vec3 db_body = qt[g].toRotationMatrix() * d.session->true_mounting(g) * db;
        s.bias_v[g] += db_body.z() * db_body.z();
        s.bias_n[g] += db.squaredNorm();
      }
      // A true rest: the arm still for ≥ 1 s (counted at its end).
      s.still += tr.moving ? 0 : 1;
      s.still_held += !tr.moving && p.at_rest ? 1 : 0;
      s.moving_held += tr.moving && p.at_rest ? 1 : 0;
      if (!tr.moving) {
        ++still_run;
        detected_in_run |= p.at_rest;
      } else {
        if (still_run >= rate) {
          ++s.rests;
          s.rests_detected += detected_in_run ? 1 : 0;
        }
        still_run = 0;
        detected_in_run = false;
      }
      s.n += 1;
    }
    for (double* v : {&s.hook, &s.elbow, &s.upper_arm_deg, &s.forearm_deg, &s.hook_open,
                      &s.single_plain, &s.single_zupt, &s.head[0], &s.head[1], &s.incl[0],
                      &s.incl[1], &s.bias_v[0], &s.bias_v[1], &s.bias_n[0], &s.bias_n[1]})
      *v = std::sqrt(*v / s.n);
    if (g_split) {
      std::printf(
          "  %-22s ua head %5.2f° incl %5.2f°  fa head %5.2f° incl %5.2f°  bias err vert %.4f / "
          "%.4f °/s (norm %.4f / %.4f)  rests %d/%d\n",
          s.name.c_str(), s.head[0], s.incl[0], s.head[1], s.incl[1], s.bias_v[0], s.bias_v[1],
          s.bias_n[0], s.bias_n[1], s.rests_detected, s.rests);
    }
    if (verbose) {
      std::printf(
          "  %-22s hook %6.2f cm  elbow %5.2f cm  ua %5.2f°  fa %5.2f°  open %5.2f mm  "
          "1-IMU %8.1f / %6.1f cm\n",
          s.name.c_str(), 100 * s.hook, 100 * s.elbow, s.upper_arm_deg, s.forearm_deg, s.hook_open,
          100 * s.single_plain, 100 * s.single_zupt);
    }
    out.push_back(s);
  }
  return out;
}

/// Free-motion sessions: per block, the hook-tip and elbow RMS over the samples after the
/// calibration became confident. The body heading of a free-motion start is arbitrary (no
/// reference defines it), so one rotation about the vertical per session, fitted over all those
/// samples (elbow and hook), maps it onto the simulator's; any drift after it counts.
struct FreeMotionScore {
  double t_calib = 0;
  double t_motion = 0;  // the first sample either gyro turns faster than 0.3 rad/s
  std::vector<double> hook, elbow, flexion_deg;  // per block (NaN: not scored)
  double mounting_deg[2] = {0, 0};               // calibrated mounting vs truth, deg
};

bool g_verbose_fm = false;
bool g_trace_calibration = false;  // --trace-calibration: every fit's criteria of confidence
FreeMotionScore score_free_motion(const SessionData& d) {
  FreeMotionScore out;
  arm::ArmTracker tracker(d.config, g_params);
  const std::size_t n = d.ua.size();
  std::vector<arm::ArmPose> poses(n);
  std::size_t fits = 0;
  out.t_motion = kNaN;
  for (std::size_t k = 0; k < n && std::isnan(out.t_motion); ++k)
    if (d.ua[k].gyr.norm() > 0.3 || d.fa[k].gyr.norm() > 0.3) out.t_motion = d.ua[k].t;
  for (std::size_t k = 0; k < n; ++k) {
    poses[k] = tracker.update(d.ua[k], d.fa[k], d.cable[k]);
    const auto* c = tracker.free_motion_elbow();
    if (!g_trace_calibration || c == nullptr || c->last_fit().fits == fits) continue;
    const arm::ElbowFitReport& r = c->last_fit();
    fits = r.fits;
    // The current axes against the truth (flexion: upper arm segment x; pronation: forearm z,
    // in the sensor frames; sign-free), deg.
    const auto axis_err = [](const Vec3& est, const Vec3& truth) {
      return units::rad_to_deg(std::acos(std::min(1.0, std::abs(est.normalized().dot(truth)))));
    };
    const Vec3 j1_true = d.session->true_mounting(0).transpose() * Vec3::UnitX();
    const Vec3 j2_true = d.session->true_mounting(1).transpose() * Vec3::UnitZ();
    std::printf(
        "  fit %3zu t %5.1f s motion %5.1f s length %.2f %s axis σ %.3f heading σ %.3f "
        "long σ %.3f | j1 %.1f° j2 %.1f° off\n",
        r.fits, r.t, r.motion_s, r.length_ratio, r.plausible ? "ok " : "off", r.axis_sigma,
        r.heading_sigma, r.long_sigma, axis_err(c->axes().j1, j1_true),
        axis_err(c->axes().j2, j2_true));
  }
  g_slips += tracker.slips();
  if (!tracker.calibration().done) {
    out.t_calib = kNaN;
    return out;
  }
  out.t_calib = tracker.calibration().t_end;
  if (g_verbose_fm) {  // the 6-D filters' gyro-bias error when the calibration is confident
    const std::size_t kc =
        std::min(n - 1, static_cast<std::size_t>(out.t_calib * d.config.rate_hz));
    const Vec3 e0 =
        units::rad_to_deg(1.0) * (tracker.calibration().upper_arm_gyro_bias - d.true_bias[kc][0]);
    const Vec3 e1 =
        units::rad_to_deg(1.0) * (tracker.calibration().forearm_gyro_bias - d.true_bias[kc][1]);
    const Vec3 t0 = units::rad_to_deg(1.0) * d.true_bias[kc][0],
               t1 = units::rad_to_deg(1.0) * d.true_bias[kc][1];
    std::printf(
        "  gyro bias at calibration: upper arm error %.3f %.3f %.3f (true %.2f %.2f %.2f), "
        "forearm error %.3f %.3f %.3f (true %.2f %.2f %.2f) °/s\n",
        e0.x(), e0.y(), e0.z(), t0.x(), t0.y(), t0.z(), e1.x(), e1.y(), e1.z(), t1.x(), t1.y(),
        t1.z());
  }
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = d.session->sample_time(k);
    if (t < out.t_calib) continue;
    const sim::ArmTruth tr = d.session->truth(t);
    for (const auto& [e, g] : {std::pair{poses[k].elbow, tr.elbow}, {poses[k].hook, tr.hook}}) {
      sxy += e.x() * g.y() - e.y() * g.x();
      sxx += e.x() * g.x() + e.y() * g.y();
    }
  }
  const Quat yaw = quat_about_z(std::atan2(sxy, sxx));
  for (int seg = 0; seg < 2; ++seg) {
    const Eigen::Matrix3d cal = seg == 0 ? tracker.calibration().upper_arm_mounting
                                         : tracker.calibration().forearm_mounting;
    out.mounting_deg[seg] = units::rad_to_deg(
        rotation_angle(Quat(cal) * Quat(d.session->true_mounting(seg)).conjugate()));
    if (g_verbose_fm) {
      // Segment-frame rotation vector calibrated vs true (x: about the flexion axis), and the
      // two-segment filter's at the end, deg.
      const Vec3 rc = units::rad_to_deg(1.0) *
                      rotvec_from_quat(Quat(cal) * Quat(d.session->true_mounting(seg)).conjugate());
      const Vec3 rf = units::rad_to_deg(1.0) *
                      rotvec_from_quat(Quat(tracker.mounting(seg)) *
                                       Quat(d.session->true_mounting(seg)).conjugate());
      if (seg == 0 && tracker.free_motion_elbow()) {
        const auto* c = tracker.free_motion_elbow();
        const Vec3 re = c->elbow_position();
        const Vec3 j1 = c->axes().j1;
        std::printf("  elbow from the upper arm sensor %.3f m across the axis (length %.3f m), "
                    "axis σ %.3f heading σ %.3f long σ %.3f cost %.3f\n",
                    (re - re.dot(j1) * j1).norm(), d.config.upper_arm.length_m,
                    c->axes().axis_sigma, c->axes().heading_sigma, c->long_axis_sigma(),
                    c->axes().cost);
      }
      std::printf("  mounting %d error: calibrated %.2f %.2f %.2f°, at the end %.2f %.2f %.2f°\n",
                  seg, rc.x(), rc.y(), rc.z(), rf.x(), rf.y(), rf.z());
      if (!d.true_acc_scale.empty()) {
        const Vec3 e = 100 * tracker.acc_scale(seg), t = 100 * d.true_acc_scale[seg];
        std::printf("  accelerometer %d scale at the end %.2f %.2f %.2f %%, true %.2f %.2f %.2f %%\n",
                    seg, e.x(), e.y(), e.z(), t.x(), t.y(), t.z());
      }
    }
  }
  for (const sim::ArmBlock& b : d.session->blocks()) {
    if (!b.exercise) continue;
    double h = 0, e = 0, f = 0, c = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double t = d.session->sample_time(k);
      if (t < b.t0 || t >= b.t1 || t < out.t_calib) continue;
      const sim::ArmTruth tr = d.session->truth(t);
      h += (yaw * poses[k].hook - tr.hook).squaredNorm();
      e += (yaw * poses[k].elbow - tr.elbow).squaredNorm();
      f += std::pow(units::rad_to_deg(poses[k].joints.elbow_flexion -
                                      tr.joints.q[sim::ArmJoints::kFlexion]),
                    2);
      c += 1;
    }
    out.hook.push_back(c > 0 ? std::sqrt(h / c) : kNaN);
    out.elbow.push_back(c > 0 ? std::sqrt(e / c) : kNaN);
    out.flexion_deg.push_back(c > 0 ? std::sqrt(f / c) : kNaN);
  }
  return out;
}

int free_motion_accuracy(int seeds, std::uint64_t first, int blocks, bool errors, bool verbose) {
  std::vector<double> hooks, t_calib, after_motion;
  double worst = 0, elbow = 0, flex = 0, mount[2] = {0, 0};
  int failed = 0;
  g_verbose_fm = verbose;
  std::printf("seed  t_calib  mounting ua/fa   hook tip per 60-s block (cm, after calibration)\n");
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
    const FreeMotionScore s = score_free_motion(generate(seed, blocks, errors));
    if (!std::isfinite(s.t_calib)) {
      std::printf("%4llu  never confident\n", static_cast<unsigned long long>(seed));
      ++failed;
      continue;
    }
    std::printf("%4llu  %6.1f s  %5.1f° / %5.1f° ", static_cast<unsigned long long>(seed),
                s.t_calib, s.mounting_deg[0], s.mounting_deg[1]);
    for (std::size_t b = 0; b < s.hook.size(); ++b) {
      std::printf("  %5.2f", 100 * s.hook[b]);
      if (verbose) std::printf(" (elbow %4.2f, flex %4.1f°)", 100 * s.elbow[b], s.flexion_deg[b]);
      if (!std::isfinite(s.hook[b])) continue;
      hooks.push_back(s.hook[b]);
      worst = std::max(worst, s.hook[b]);
      elbow += s.elbow[b];
      flex += s.flexion_deg[b];
    }
    std::printf("\n");
    t_calib.push_back(s.t_calib);
    after_motion.push_back(s.t_calib - s.t_motion);
    for (int g = 0; g < 2; ++g) mount[g] += s.mounting_deg[g];
  }
  if (hooks.empty()) return 1;
  double mean = 0;
  for (double h : hooks) mean += h / static_cast<double>(hooks.size());
  std::sort(t_calib.begin(), t_calib.end());
  double tmean = 0;
  for (double t : t_calib) tmean += t / static_cast<double>(t_calib.size());
  const double nb = static_cast<double>(hooks.size()), ns = static_cast<double>(t_calib.size());
  std::printf("\n%d free-motion sessions x %d blocks of 60 s (%s); %zu blocks scored, %d "
              "never confident\n",
              seeds, blocks, errors ? "ADIS16350 thesis error model" : "error-free", hooks.size(),
              failed);
  std::printf("| hook tip (mean of block RMS) | %.2f cm | worst block %.2f cm | target ≤ 1 cm |\n",
              100 * mean, 100 * worst);
  std::printf("| elbow (mean of block RMS) | %.2f cm | elbow flexion %.2f° |\n", 100 * elbow / nb,
              flex / nb);
  std::printf("| time to confident calibration | mean %.1f s | median %.1f s | max %.1f s |\n",
              tmean, t_calib[t_calib.size() / 2], t_calib.back());
  std::sort(after_motion.begin(), after_motion.end());
  double amean = 0;
  for (double t : after_motion) amean += t / static_cast<double>(after_motion.size());
  std::printf("| the same, from the first movement (a gyro > 0.3 rad/s) | mean %.1f s | median "
              "%.1f s | min %.1f s | max %.1f s |\n",
              amean, after_motion[after_motion.size() / 2], after_motion.front(),
              after_motion.back());
  std::printf("| calibrated mounting error | upper arm %.2f° | forearm %.2f° (about its long axis: "
              "the nominal's) |\n",
              mount[0] / ns, mount[1] / ns);
  std::printf("| strap slips detected | %d in %d sessions |\n", g_slips, seeds);
  return 0;
}

/// Moving-trunk sessions: per exercise block, RMS of the hook tip, elbow and mean segment
/// orientation error relative to the trunk (the truth's frame), and of the hook tip in the
/// world-levelled frame at the shoulder (the trunk's rotation applied to the truth: what a
/// tracker without a torso IMU can observe), with the walking share of each block.
int trunk_accuracy(int seeds, std::uint64_t first, int blocks, bool errors, bool verbose) {
  std::vector<double> hook, elbow, orient, hook_world;
  std::printf("%s, %s\n", g_torso ? "rehab-walking-torso (torso IMU)" : "rehab-walking (no torso IMU)",
              errors ? "ADIS16350 thesis error model" : "error-free");
  std::printf("seed  hook tip per 60-s block rel. trunk (cm)  | world-levelled (cm)\n");
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
    const SessionData d = generate(seed, blocks, errors);
    arm::ArmTracker tracker(d.config, g_params);
    const std::size_t n = d.ua.size();
    std::vector<arm::ArmPose> poses(n);
    std::vector<Quat> trunk_est(n);
    double acc_err = 0, acc_rms = 0;
    long acc_n = 0;
    for (std::size_t k = 0; k < n; ++k) {
      poses[k] = tracker.update(d.ua[k], d.fa[k], d.cable[k], d.torso.empty() ? nullptr : &d.torso[k]);
      trunk_est[k] = tracker.trunk().trunk_to_body();
      const auto lag = static_cast<std::size_t>(std::round(0.25 * d.config.rate_hz));
      if (g_trace_trunk && k >= lag) {
        const sim::ArmTruth tr = d.session->truth(d.session->sample_time(k - lag));
        acc_err += (tracker.trunk().shoulder_acc() - tr.trunk.acc).squaredNorm();
        acc_rms += tr.trunk.acc.squaredNorm();
        ++acc_n;
      }
      if (g_trace_trunk && k % 500 == 0) {
        const sim::ArmTruth tr = d.session->truth(d.session->sample_time(k));
        const Vec3 e = units::rad_to_deg(1.0) *
                       rotvec_from_quat(tracker.trunk().trunk_to_body() * tr.trunk.q.conjugate());
        const Vec3 ew = units::rad_to_deg(1.0) *
                        rotvec_from_quat(tracker.trunk().trunk_to_body() * poses[k].upper_arm *
                                         (tr.trunk.q * tr.upper_arm).conjugate());
        std::printf("  t %6.1f trunk err %6.2f %6.2f %6.2f°  heading %7.2f°  sigma %.3f  speed %.1f"
                    "  upper arm (world) %6.2f %6.2f %6.2f°\n",
                    d.session->sample_time(k), e.x(), e.y(), e.z(),
                    units::rad_to_deg(tracker.trunk().heading()), tracker.trunk().disturbance_sigma(),
                    tr.trunk.speed, ew.x(), ew.y(), ew.z());
      }
    }
    if (!tracker.calibration().done) {
      std::fprintf(stderr, "seed %llu: calibration did not complete\n",
                   static_cast<unsigned long long>(seed));
      continue;
    }
    if (g_trace_trunk) {
      std::printf("  shoulder acceleration: RMS %.3f m/s², error RMS %.3f m/s²\n",
                  std::sqrt(acc_rms / acc_n), std::sqrt(acc_err / acc_n));
      if (!d.torso.empty()) {
        const Vec3 b = tracker.trunk().torso_acc_bias();
        const Vec3 bt = d.torso_acc_bias;
        std::printf("  torso acc bias: estimated %.3f %.3f %.3f, true %.3f %.3f %.3f m/s²\n", b.x(),
                    b.y(), b.z(), bt.x(), bt.y(), bt.z());
      }
    }
    std::string line, world_line;
    for (const sim::ArmBlock& b : d.session->blocks()) {
      if (!b.exercise) continue;
      double h = 0, e = 0, o = 0, hw = 0, walk = 0, ht = 0;
      int m = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const double t = d.session->sample_time(k);
        if (t < b.t0 || t >= b.t1) continue;
        const sim::ArmTruth tr = d.session->truth(t);
        const arm::ArmPose& p = poses[k];
        h += (p.hook - tr.hook).squaredNorm();
        e += (p.elbow - tr.elbow).squaredNorm();
        o += 0.5 * (std::pow(units::rad_to_deg(rotation_angle(p.upper_arm * tr.upper_arm.conjugate())), 2) +
                    std::pow(units::rad_to_deg(rotation_angle(p.forearm * tr.forearm.conjugate())), 2));
        hw += (p.hook - tr.trunk.q * tr.hook).squaredNorm();
        // Diagnosis: the arm in the body frame put into the true trunk's (not the torso's).
        ht += (tr.trunk.q.conjugate() * (trunk_est[k] * p.hook) - tr.hook).squaredNorm();
        walk += tr.trunk.speed > 0.1 ? 1 : 0;
        ++m;
      }
      hook.push_back(std::sqrt(h / m));
      elbow.push_back(std::sqrt(e / m));
      orient.push_back(std::sqrt(o / m));
      hook_world.push_back(std::sqrt(hw / m));
      char buf[64];
      std::snprintf(buf, sizeof buf, " %5.2f", 100 * hook.back());
      line += buf;
      std::snprintf(buf, sizeof buf, " %5.2f", 100 * hook_world.back());
      world_line += buf;
      if (verbose)
        std::printf("  %-22s hook %5.2f cm elbow %5.2f cm orient %5.2f° world hook %5.2f cm "
                    "(true trunk %5.2f cm) walking %2.0f %%\n",
                    b.name.c_str(), 100 * hook.back(), 100 * elbow.back(), orient.back(),
                    100 * hook_world.back(), 100 * std::sqrt(ht / m), 100 * walk / m);
    }
    std::printf("%4llu %s  |%s\n", static_cast<unsigned long long>(seed), line.c_str(), world_line.c_str());
  }
  if (hook.empty()) return 1;
  const auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  const auto worst = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  std::printf("\n%d sessions x %d blocks of 60 s, RMS over each block (%zu blocks):\n", seeds,
              blocks, hook.size());
  std::printf("| metric | mean over blocks | worst block |\n|---|---|---|\n");
  std::printf("| hook tip rel. trunk | %.2f cm | %.2f cm |\n", 100 * mean(hook), 100 * worst(hook));
  std::printf("| elbow rel. trunk | %.2f cm | %.2f cm |\n", 100 * mean(elbow), 100 * worst(elbow));
  std::printf("| orientation rel. trunk (mean of both segments) | %.2f° | %.2f° |\n", mean(orient),
              worst(orient));
  std::printf("| hook tip, world-levelled shoulder frame | %.2f cm | %.2f cm |\n",
              100 * mean(hook_world), 100 * worst(hook_world));
  return 0;
}

int accuracy(int argc, char** argv) {
  int seeds = 10, blocks = 4;
  std::uint64_t first = 1;
  bool errors = true, verbose = false, trace = false, cable_only = false, foreign_pattern = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc)
      seeds = std::atoi(argv[++i]);
    else if (a == "--first-seed" && i + 1 < argc)
      first = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--blocks" && i + 1 < argc)
      blocks = std::atoi(argv[++i]);
    else if (a == "--ideal")
      errors = false;
    else if (a == "--verbose")
      verbose = true;
    else if (a == "--trace")
      trace = true;
    else if (a == "--split")
      g_split = true;
    else if (a == "--slip" && i + 1 < argc)
      g_slip_deg = std::atof(argv[++i]);
    else if (a == "--slip-upper-arm")
      g_slip_segment = 0;
    else if (a == "--free-motion")
      g_free_motion = true;
    else if (a == "--trace-calibration")
      g_trace_calibration = true;
    else if (a == "--hook-set" && i + 1 < argc && set_hook_param(argv[i + 1]))
      ++i;
    else if (a == "--foreign-off" && i + 1 < argc)
      g_foreign_off.push_back(argv[++i]);
    else if (a == "--cable")
      cable_only = true;
    else if (a == "--cable-model" && i + 1 < argc &&
             (std::strcmp(argv[i + 1], "own") == 0 || std::strcmp(argv[i + 1], "cs109av") == 0 ||
              std::strcmp(argv[i + 1], "foreign") == 0))
      g_foreign_cable = std::strcmp(argv[++i], "foreign") == 0;
    else if (a == "--cable-pattern" && i + 1 < argc &&
             (std::strcmp(argv[i + 1], "session") == 0 || std::strcmp(argv[i + 1], "foreign") == 0))
      foreign_pattern = std::strcmp(argv[++i], "foreign") == 0;
    else if (a == "--scenario" && i + 1 < argc && std::string(argv[i + 1]) == "rehab-walking")
      g_walking = true, ++i;
    else if (a == "--torso")
      g_torso = true;
    else if (a == "--cable-trace" && i + 1 < argc)
      g_cable_trace_mm = std::atof(argv[++i]);
    else if (a == "--off" && i + 1 < argc && set_off(argv[i + 1]))
      ++i;
    else if (a == "--set" && i + 1 < argc && set_param(argv[i + 1]))
      ++i;
    else {
      std::fprintf(
          stderr,
          "usage: bench_arm [--seeds N] [--first-seed S] [--blocks B] [--ideal] "
          "[--verbose] [--trace] [--split] [--off SOURCE] [--set param=value] "
          "[--free-motion [--trace-calibration]] "
          "[--cable-model cs109av|foreign] [--foreign-off "
          "adc|noise|spikes|drift|backlash|rest|slips|"
          "stretch|bow] [--cable [--cable-pattern session|foreign] [--hook-set param=value] "
          "[--cable-trace MM]] "
          "[--scenario rehab-walking [--torso]] [--slip DEG [--slip-upper-arm]]\n");
      return 2;
    }
  }
  // One mode a run: an option of another mode would be silently ignored.
  if (static_cast<int>(cable_only) + static_cast<int>(g_free_motion) + static_cast<int>(g_walking) >
      1) {
    std::fprintf(
        stderr,
        "bench_arm: --cable, --free-motion and --scenario rehab-walking exclude each other\n");
    return 2;
  }
  if (g_torso && !g_walking) {
    std::fprintf(stderr, "bench_arm: --torso needs --scenario rehab-walking\n");
    return 2;
  }
  if (g_trace_calibration && !g_free_motion) {
    std::fprintf(stderr, "bench_arm: --trace-calibration needs --free-motion\n");
    return 2;
  }
  if (cable_only) return cable_accuracy(seeds, first, blocks, foreign_pattern, verbose);
  if (g_free_motion) return free_motion_accuracy(seeds, first, blocks, errors, verbose);
  g_trace_trunk = trace;
  if (g_walking) return trunk_accuracy(seeds, first, blocks, errors, verbose);
  std::vector<BlockScore> all;
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
    if (verbose) std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    const SessionData d = generate(seed, blocks, errors);
    const auto s = score(d, verbose, trace);
    if (s.empty()) {
      std::printf("seed %llu: calibration failed\n", static_cast<unsigned long long>(seed));
      continue;
    }
    all.insert(all.end(), s.begin(), s.end());
    std::fprintf(stderr, "seed %llu done\n", static_cast<unsigned long long>(seed));
  }
  BlockScore mean, worst;
  for (const BlockScore& s : all) {
    const double* src[] = {&s.hook,      &s.elbow,        &s.upper_arm_deg, &s.forearm_deg,
                           &s.hook_open, &s.single_plain, &s.single_zupt};
    double* m[] = {&mean.hook,      &mean.elbow,        &mean.upper_arm_deg, &mean.forearm_deg,
                   &mean.hook_open, &mean.single_plain, &mean.single_zupt};
    double* w[] = {&worst.hook,      &worst.elbow,        &worst.upper_arm_deg, &worst.forearm_deg,
                   &worst.hook_open, &worst.single_plain, &worst.single_zupt};
    for (int i = 0; i < 7; ++i) {
      *m[i] += *src[i] / static_cast<double>(all.size());
      *w[i] = std::max(*w[i], *src[i]);
    }
  }
  std::printf("\n%d seeds x %d blocks of 60 s (%s), RMS over each block:\n", seeds, blocks,
              errors ? "ADIS16350 thesis error model" : "error-free");
  std::printf("| metric | mean over blocks | worst block | target |\n|---|---|---|---|\n");
  std::printf("| hook tip, two IMUs | %.2f cm | %.2f cm | ≤ 1 cm |\n", 100 * mean.hook,
              100 * worst.hook);
  std::printf("| elbow, two IMUs | %.2f cm | %.2f cm | ≤ 1 cm |\n", 100 * mean.elbow,
              100 * worst.elbow);
  std::printf("| upper-arm orientation | %.2f° | %.2f° | ≤ 1° |\n", mean.upper_arm_deg,
              worst.upper_arm_deg);
  std::printf("| forearm orientation | %.2f° | %.2f° | ≤ 1° |\n", mean.forearm_deg,
              worst.forearm_deg);
  std::printf("| hook opening | %.2f mm | %.2f mm | ≤ 0.5 mm |\n", mean.hook_open, worst.hook_open);
  std::printf("| hook tip, one IMU, thesis double integration | %.3g m | %.3g m | — |\n",
              mean.single_plain, worst.single_plain);
  std::printf("| hook tip, one IMU, ZUPT strapdown | %.3g m | %.3g m | — |\n", mean.single_zupt,
              worst.single_zupt);
  std::printf("| strap slips detected (scripted path) | %d in %d sessions | | %s |\n", g_slips,
              seeds, g_slip_deg != 0 ? "1 per session" : "0");
  if (!g_slip_delay.empty()) {
    double sum = 0, worst_delay = 0;
    for (double x : g_slip_delay) {
      sum += x;
      worst_delay = std::max(worst_delay, x);
    }
    std::printf("| slip detected after | %.2f s | %.2f s | |\n",
                sum / static_cast<double>(g_slip_delay.size()), worst_delay);
  }
  std::printf("\nHook tip and orientation by position of the block in the session (drift):\n");
  for (int b = 0; b < blocks; ++b) {
    double h = 0, o = 0, c = 0, hd[2] = {0, 0}, in[2] = {0, 0};
    for (const BlockScore& s : all) {
      if (s.index != b) continue;
      h += s.hook;
      o += 0.5 * (s.upper_arm_deg + s.forearm_deg);
      for (int g = 0; g < 2; ++g) {
        hd[g] += s.head[g];
        in[g] += s.incl[g];
      }
      c += 1;
    }
    if (g_split && c > 0)
      std::printf("  block %d: heading ua %.2f° fa %.2f°, inclination ua %.2f° fa %.2f°\n", b + 1,
                  hd[0] / c, hd[1] / c, in[0] / c, in[1] / c);
    if (c > 0)
      std::printf("  block %d: hook %.2f cm, orientation %.2f°\n", b + 1, 100 * h / c, o / c);
  }
  if (g_split) {
    double hd[2] = {0, 0}, in[2] = {0, 0}, bv[2] = {0, 0}, st = 0, sh = 0, mh = 0, ns = 0;
    int r = 0, rd = 0;
    for (const BlockScore& s : all) {
      st += s.still;
      sh += s.still_held;
      mh += s.moving_held;
      ns += s.n;
      for (int g = 0; g < 2; ++g) {
        hd[g] += s.head[g] / static_cast<double>(all.size());
        in[g] += s.incl[g] / static_cast<double>(all.size());
        bv[g] += s.bias_v[g] / static_cast<double>(all.size());
      }
      r += s.rests;
      rd += s.rests_detected;
    }
    std::printf(
        "split (mean of block RMS): upper arm heading %.2f° inclination %.2f°, forearm heading "
        "%.2f° inclination %.2f°; vertical gyro-bias error %.4f / %.4f °/s; rests detected "
        "%d of %d\n",
        hd[0], in[0], hd[1], in[1], bv[0], bv[1], rd, r);
    std::printf(
        "still %.1f %% of the samples, %.1f %% of those flagged at rest; moving samples flagged "
        "at rest: %.2f %%\n",
        100 * st / ns, 100 * sh / st, 100 * mh / (ns - st));
  }
  return 0;
}

/// HookOpening::update alone on a foreign-cable session (range 0: 0 = CS109AV, 1 = foreign).
void BM_HookOpeningUpdate(benchmark::State& state) {
  const CableSession c = cable_session(1, 2, state.range(0) == 1, false);
  arm::HookOpening hook(arm::HookOpeningParams{.hook_per_cable = c.hook_per_cable}, c.rate_hz);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(hook.update(c.reading[k]));
    if (++k == c.reading.size()) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HookOpeningUpdate)->Arg(0)->Arg(1);

void BM_ArmTrackerUpdate(benchmark::State& state) {
  const SessionData d = generate(1, 1, true);
  arm::ArmTracker tracker(d.config, g_params);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.update(d.ua[k], d.fa[k], d.cable[k]));
    if (++k == d.ua.size()) {
      k = 0;
      tracker.reset();
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ArmTrackerUpdate);

/// One recorded session per start path, fed to ArmTracker::update in BM_ArmTrackerPath.
struct PathFeed {
  arm::ArmConfig config;
  std::vector<ImuSample> ua, fa;
  std::vector<double> cable;
};

enum BenchPath : int { kScripted = 0, kHinge = 1, kElbow = 2 };

PathFeed make_feed(int path) {
  PathFeed f;
  if (path == kHinge) {
    // The hinge chain of the free-motion tests: sensors 35–40° off nominal, biases, noise.
    sim::HingeChainParams p;
    p.duration_s = 120.0;
    p.upper_mounting = quat_from_rotvec(units::deg_to_rad(35.0) * Vec3(1, 0.5, -0.3).normalized());
    p.fore_mounting = quat_from_rotvec(units::deg_to_rad(40.0) * Vec3(-0.2, 1, 0.6).normalized());
    p.upper_gyro_bias = Vec3(0.01, -0.015, 0.008);
    p.fore_gyro_bias = Vec3(-0.012, 0.006, 0.014);
    p.gyro_noise = 0.002;
    p.acc_noise = 0.002;
    f.config.rate_hz = p.rate_hz;
    f.config.upper_arm.length_m = 0.3;
    f.config.forearm.length_m = 0.3;
    f.config.start = "free-motion";
    for (const sim::HingeChainSample& x : sim::hinge_chain_session(p)) {
      ImuSample u, a;
      u.t = a.t = x.t;
      u.gyr = x.upper_gyr;
      u.acc = x.upper_acc;
      a.gyr = x.fore_gyr;
      a.acc = x.fore_acc;
      f.ua.push_back(u);
      f.fa.push_back(a);
      f.cable.push_back(kNaN);
    }
    return f;
  }
  const bool was = g_free_motion;
  g_free_motion = path == kElbow;
  SessionData d = generate(1, path == kElbow ? 2 : 1, true);
  g_free_motion = was;
  f.config = d.config;
  f.ua = std::move(d.ua);
  f.fa = std::move(d.fa);
  f.cable = std::move(d.cable);
  return f;
}

/// This thread's CPU time, s (a sample's cost without the other processes' share of the cores).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Mean cost of reading thread_cpu_s() twice with nothing between (subtracted from each timing).
double thread_cpu_overhead_s() {
  static const double overhead = [] {
    constexpr int kN = 20000;
    double sum = 0;
    for (int i = 0; i < kN; ++i) {
      const double t0 = thread_cpu_s();
      sum += thread_cpu_s() - t0;
    }
    return sum / kN;
  }();
  return overhead;
}

/// Cost of one ArmTracker::update per start path (range 0: scripted, hinge free motion,
/// flexion-pronation free motion) and phase (range 1: 0 = while calibrating, the sample that
/// completes the calibration and replays included; 1 = tracking). Each iteration is one sample
/// pair of that phase, timed alone (manual time: this thread's CPU time); the samples of the other phase run untimed.
/// Counters: max_us, the most expensive sample pair seen; calibrations, sessions started.
void BM_ArmTrackerPath(benchmark::State& state) {
  static std::array<std::unique_ptr<PathFeed>, 3> feeds;
  const int path = static_cast<int>(state.range(0));
  const bool tracking_phase = state.range(1) == 1;
  if (!feeds[static_cast<std::size_t>(path)])
    feeds[static_cast<std::size_t>(path)] = std::make_unique<PathFeed>(make_feed(path));
  const PathFeed& f = *feeds[static_cast<std::size_t>(path)];
  arm::ArmTracker tracker(f.config, g_params);
  const double overhead = thread_cpu_overhead_s();
  std::size_t k = 0;
  double max_s = 0;
  int sessions = 1;
  for (auto _ : state) {
    for (;;) {
      if (k == f.ua.size()) {
        k = 0;
        tracker.reset();
        ++sessions;
      }
      const bool tracking = tracker.pose().calibration == arm::CalibrationState::kTracking;
      if (tracking == tracking_phase) break;
      if (!tracking_phase) {
        k = f.ua.size();  // calibration over: the session starts again
        continue;
      }
      tracker.update(f.ua[k], f.fa[k], f.cable[k]);
      ++k;
    }
    const double t0 = thread_cpu_s();
    benchmark::DoNotOptimize(tracker.update(f.ua[k], f.fa[k], f.cable[k]));
    const double s = std::max(0.0, thread_cpu_s() - t0 - overhead);
    state.SetIterationTime(s);
    max_s = std::max(max_s, s);
    ++k;
  }
  state.counters["max_us"] = 1e6 * max_s;
  state.counters["sessions"] = sessions;
  state.counters["timer_us"] = 1e6 * overhead;
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ArmTrackerPath)
    ->ArgNames({"path", "tracking"})
    ->ArgsProduct({{kScripted, kHinge, kElbow}, {0, 1}})
    ->UseManualTime();

/// The one-IMU (table-top) tracker: the table-top start protocol, then forearm sweeps across the
/// table and lifts with the elbow on the pivot, thesis error model, the forearm IMU alone.
void BM_ForearmTrackerUpdate(benchmark::State& state) {
  sim::ScenarioOptions o;
  o.seed = 1;
  sim::ArmSessionParams p;
  p.blocks = 0;
  p.start = sim::ArmStart::kTableTop;
  auto session = std::make_shared<sim::ArmSession>(p);
  double t = session->last_key_time();
  for (int i = 0; i < 20; ++i) {
    sim::ArmJoints j = sim::table_top_home();
    j.q[sim::ArmJoints::kAxial] = units::deg_to_rad(i % 2 ? 40.0 : -45.0);
    j.q[sim::ArmJoints::kFlexion] += units::deg_to_rad(i % 3 == 2 ? 35.0 : 3.0);
    session->append_key(t += 1.3, j);
    session->append_key(t += 1.2, sim::table_top_home());
    session->append_key(t += 2.0, sim::table_top_home());
  }
  sim::MotionScenario sc(sim::arm_session_setup(session, o), o);
  const arm::ArmConfig config = simulate::arm_config_of(*sc.arm_description());
  std::vector<ImuSample> fa(session->sample_count());
  std::vector<double> cable(fa.size());
  for (std::size_t k = 0; k < fa.size(); ++k) {
    const double tk = session->sample_time(k);
    const sim::BoardReading r = sc.source().sample(tk);
    fa[k].t = tk;
    fa[k].gyr = r.imu[0].gyr;
    fa[k].acc = r.imu[0].acc;
    fa[k].temp_c = r.imu[0].temp_c;
    cable[k] = r.cable_mm;
  }
  arm::ForearmTracker tracker(config);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.update(fa[k], cable[k]));
    if (++k == fa.size()) {
      k = 0;
      tracker.reset();
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ForearmTrackerUpdate);

}  // namespace

int main(int argc, char** argv) {
  // `--set` applies to the throughput run too (e.g. `--set slip_enabled=0` for its cost).
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--set") == 0) set_param(argv[i + 1]);
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--benchmark", 11) == 0) {
      benchmark::Initialize(&argc, argv);
      benchmark::RunSpecifiedBenchmarks();
      return 0;
    }
  }
  return accuracy(argc, argv);
}
