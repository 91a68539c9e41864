#include "armtrack/offline/ring_eval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "armtrack/arm/start_calibration.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/fusion/orientation_filter.hpp"
#include "armtrack/io/atomic_file.hpp"
#include "armtrack/io/csv.hpp"

namespace armtrack::offline {
namespace {

namespace fs = std::filesystem;

/// The dataset's segments are 0.2 m long (arm.xml).
constexpr double kRingSegmentLength = 0.2;

/// Drops the first `skip_s` seconds of both streams and re-times the rest from t = 0.
void skip_start(RingPairRecording& rec, double skip_s) {
  const auto n = static_cast<std::size_t>(std::lround(skip_s * rec.config.rate_hz));
  if (n == 0) return;
  if (n + 1 >= rec.upper_arm.size())
    throw InputError(
        "skip of " + std::to_string(skip_s) + " s leaves no samples of a " +
        std::to_string(static_cast<double>(rec.upper_arm.size()) / rec.config.rate_hz) +
        "-s recording");
  for (auto* v : {&rec.upper_arm, &rec.forearm}) {
    v->erase(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(n));
    for (std::size_t i = 0; i < v->size(); ++i) {
      (*v)[i].t = static_cast<double>(i) / rec.config.rate_hz;
      (*v)[i].counter = static_cast<std::uint32_t>(i);
    }
  }
}

double wrap(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

/// Signed rotation of `q` about unit `axis` (its twist), rad in (−π, π].
double twist_angle(const Quat& q, const Vec3& axis) {
  return wrap(2.0 * std::atan2(q.vec().dot(axis), q.w()));
}

/// Twist angles of a series of rotations about their principal axis, unwrapped.
std::vector<double> hinge_angles(const std::vector<Quat>& delta) {
  std::vector<Vec3> rv;
  rv.reserve(delta.size());
  for (const Quat& q : delta) rv.push_back(rotvec_from_quat(q));
  const Vec3 axis = arm::principal_axis(rv);
  std::vector<double> out;
  out.reserve(delta.size());
  double prev = 0;
  for (const Quat& q : delta) {
    const double a = twist_angle(q, axis);
    const double u = out.empty() ? a : prev + wrap(a - prev);
    out.push_back(u);
    prev = u;
  }
  return out;
}

Quat optical_at(const std::vector<Quat>& q, double frame) {
  if (frame < 0) return Quat(kNaN, kNaN, kNaN, kNaN);
  const auto f0 = static_cast<std::size_t>(std::floor(frame));
  if (f0 + 1 >= q.size()) return Quat(kNaN, kNaN, kNaN, kNaN);
  const Quat& a = q[f0];
  const Quat& b = q[f0 + 1];
  if (!a.coeffs().allFinite() || !b.coeffs().allFinite()) return Quat(kNaN, kNaN, kNaN, kNaN);
  return a.slerp(frame - static_cast<double>(f0), b).normalized();
}

Eigen::Matrix3d nominal_mounting(const Vec3& hinge) {
  // Segment x along the model's hinge, segment z along −x of the dataset's segment (the bone
  // points from the proximal joint along +x), or along +z where the hinge itself is x.
  const Vec3 z = std::abs(hinge.x()) > 0.5 ? Vec3::UnitZ() : Vec3(-Vec3::UnitX());
  Eigen::Matrix3d m;
  m.row(0) = hinge.transpose();
  m.row(2) = z.transpose();
  m.row(1) = z.cross(hinge).transpose();
  return m;
}

void write_pair_files(const fs::path& dir, const RingPairRecording& rec, const io::RingTrial& trial,
                      const RingPair& pair) {
  fs::create_directories(dir);
  {
    std::vector<std::string> cols = {"t"};
    for (const char* seg : {"upper_arm.", "forearm."})
      for (const char* c : {"gx", "gy", "gz", "ax", "ay", "az"})
        cols.push_back(seg + std::string(c));
    io::CsvWriter w(dir / "imu.csv", cols);
    for (std::size_t i = 0; i < rec.upper_arm.size(); ++i) {
      const ImuSample& u = rec.upper_arm[i];
      const ImuSample& f = rec.forearm[i];
      w.row({u.t, u.gyr.x(), u.gyr.y(), u.gyr.z(), u.acc.x(), u.acc.y(), u.acc.z(), f.gyr.x(),
             f.gyr.y(), f.gyr.z(), f.acc.x(), f.acc.y(), f.acc.z()});
    }
    w.commit();
  }
  {
    io::CsvWriter w(dir / "optical.csv",
                    {"t", "upper_arm.qw", "upper_arm.qx", "upper_arm.qy", "upper_arm.qz",
                     "forearm.qw", "forearm.qx", "forearm.qy", "forearm.qz"});
    for (std::size_t i = 0; i < trial.omc_quat[0].size(); ++i) {
      const Quat& u = trial.omc_quat[static_cast<std::size_t>(pair.upper)][i];
      const Quat& f = trial.omc_quat[static_cast<std::size_t>(pair.fore)][i];
      w.row({static_cast<double>(i) / trial.omc_rate_hz, u.w(), u.x(), u.y(), u.z(), f.w(), f.x(),
             f.y(), f.z()});
    }
    w.commit();
  }
  io::AtomicFile a(dir / "arm.json");
  a.stream() << arm::arm_config_json(rec.config);
  a.commit();
}

}  // namespace

std::string RingPair::name() const {
  return "seg" + std::to_string(upper + 1) + "-seg" + std::to_string(fore + 1);
}

std::vector<RingPair> ring_pairs() {
  return {{1, 2, Vec3::UnitX()}, {2, 3, Vec3::UnitY()}, {3, 4, Vec3::UnitZ()}};
}

RingPairRecording ring_pair_recording(const io::RingImuStream& imu, const RingPair& pair,
                                      const std::string& start) {
  RingPairRecording rec;
  const auto u = static_cast<std::size_t>(pair.upper), f = static_cast<std::size_t>(pair.fore);
  for (std::size_t i = 0; i < imu.size(); ++i) {
    ImuSample a, b;
    a.counter = b.counter = static_cast<std::uint32_t>(i);
    a.t = b.t = static_cast<double>(i) / imu.rate_hz;
    a.gyr = imu.gyr[u][i];
    a.acc = imu.acc[u][i];
    b.gyr = imu.gyr[f][i];
    b.acc = imu.acc[f][i];
    b.sensor_id = 1;
    rec.upper_arm.push_back(a);
    rec.forearm.push_back(b);
  }
  arm::ArmConfig& c = rec.config;
  c.rate_hz = imu.rate_hz;
  c.upper_arm.length_m = c.forearm.length_m = kRingSegmentLength;
  c.upper_arm.mounting = c.forearm.mounting = nominal_mounting(pair.hinge_axis);
  // arm.xml: the IMU half-way along the segment, 3.5 cm off it.
  const Vec3 pos_sensor(-0.5 * kRingSegmentLength, 0.0, 0.035);
  c.upper_arm.sensor_position_m = c.upper_arm.mounting * pos_sensor;
  c.forearm.sensor_position_m = c.forearm.mounting * pos_sensor;
  c.start = start;
  return rec;
}

RingScore score_relative(const std::vector<Quat>& upper, const std::vector<Quat>& fore,
                         double rate_hz, const io::RingTrial& trial, const RingPair& pair,
                         double t0, double time_offset) {
  RingScore s;
  s.t0 = t0;
  s.time_offset = time_offset;
  const auto& ou = trial.omc_quat[static_cast<std::size_t>(pair.upper)];
  const auto& of = trial.omc_quat[static_cast<std::size_t>(pair.fore)];
  std::vector<Quat> dt, dopt;
  Quat ref_t = Quat::Identity(), ref_o = Quat::Identity();
  bool have_ref = false;
  for (std::size_t i = 0; i < upper.size() && i < fore.size(); ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    if (t < t0) continue;
    const double frame = (t + time_offset) * trial.omc_rate_hz;
    const Quat qu = optical_at(ou, frame), qf = optical_at(of, frame);
    if (!qu.coeffs().allFinite() || !qf.coeffs().allFinite()) continue;
    const Quat rel_o = qu.conjugate() * qf;
    const Quat rel_t = upper[i].conjugate() * fore[i];
    if (!have_ref) {
      ref_o = rel_o;
      ref_t = rel_t;
      have_ref = true;
    }
    dopt.push_back((ref_o.conjugate() * rel_o).normalized());
    dt.push_back((ref_t.conjugate() * rel_t).normalized());
  }
  if (dt.empty()) {
    s.joint_rotation_rms = s.hinge_rms = kNaN;
    return s;
  }
  double se = 0;
  for (std::size_t i = 0; i < dt.size(); ++i) {
    const double e = rotation_angle(dt[i]) - rotation_angle(dopt[i]);
    se += e * e;
  }
  s.joint_rotation_rms = std::sqrt(se / static_cast<double>(dt.size()));
  const std::vector<double> ht = hinge_angles(dt), ho = hinge_angles(dopt);
  double best = kNaN;
  for (const double sign : {1.0, -1.0}) {
    double mean = 0;
    for (std::size_t i = 0; i < ht.size(); ++i) mean += ht[i] - sign * ho[i];
    mean /= static_cast<double>(ht.size());
    double ss = 0;
    for (std::size_t i = 0; i < ht.size(); ++i) ss += std::pow(ht[i] - sign * ho[i] - mean, 2);
    const double rms = std::sqrt(ss / static_cast<double>(ht.size()));
    if (!(rms >= best)) best = rms;
  }
  s.hinge_rms = best;
  return s;
}

double ring_time_offset(const io::RingImuStream& imu, const io::RingTrial& trial, double max_s) {
  // Per segment and optical frame pair (i, i + w): the rotation angle between the two optical
  // orientations, and the gyro's over the same span of IMU time (integrated, interpolated at the
  // ends); both are frame-free, so the mountings do not enter. The lag minimising the squared
  // difference over all segments and spans is the clock offset.
  constexpr double kSpan = 0.5;  // s: long against the sample periods, short against gyro drift
  const auto w = static_cast<std::size_t>(std::lround(kSpan * trial.omc_rate_hz));
  const double dt_i = 1.0 / imu.rate_hz;
  const std::size_t segments = std::min(trial.omc_quat.size(), imu.gyr.size());
  // Gyro orientation (sensor → start) at every IMU sample, per segment, for the integrations.
  std::vector<std::vector<Quat>> att(segments);
  for (std::size_t k = 0; k < segments; ++k) {
    Quat q = Quat::Identity();
    att[k].reserve(imu.size());
    for (std::size_t j = 0; j < imu.size(); ++j) {
      att[k].push_back(q);
      q = (q * quat_from_rotvec(imu.gyr[k][j] * dt_i)).normalized();
    }
  }
  const auto att_at = [&](std::size_t k, double t) {
    const double x = t * imu.rate_hz;
    if (x < 0) return Quat(kNaN, kNaN, kNaN, kNaN);
    const auto j = static_cast<std::size_t>(x);
    if (j + 1 >= att[k].size()) return Quat(kNaN, kNaN, kNaN, kNaN);
    return att[k][j].slerp(x - static_cast<double>(j), att[k][j + 1]).normalized();
  };
  const auto cost_at = [&](double lag) {
    double sum = 0;
    long n = 0;
    for (std::size_t k = 0; k < segments; ++k) {
      const auto& q = trial.omc_quat[k];
      for (std::size_t i = 0; i + w < q.size(); i += w / 2) {
        if (!q[i].coeffs().allFinite() || !q[i + w].coeffs().allFinite()) continue;
        const double t = static_cast<double>(i) / trial.omc_rate_hz - lag;
        const Quat a = att_at(k, t), b = att_at(k, t + kSpan);
        if (!a.coeffs().allFinite() || !b.coeffs().allFinite()) continue;
        const double e =
            rotation_angle(q[i].conjugate() * q[i + w]) - rotation_angle(a.conjugate() * b);
        sum += e * e;
        ++n;
      }
    }
    return n > 0 ? sum / static_cast<double>(n) : std::numeric_limits<double>::infinity();
  };
  double best = 0, best_cost = std::numeric_limits<double>::infinity();
  for (double lag = -max_s; lag <= max_s + 1e-12; lag += 0.001) {
    const double c = cost_at(lag);
    if (c < best_cost) {
      best_cost = c;
      best = lag;
    }
  }
  return best;
}

RingEvaluationResult evaluate_ring(const RingEvaluation& eval, const RingEvaluationHooks& hooks) {
  const auto dirs = io::ring_trial_dirs(eval.dir);
  if (!(eval.skip_s >= 0.0)) throw UsageError("skip must be >= 0 s");
  for (const auto& f : eval.filters) {
    const auto names = fusion::filter_names();
    if (std::find(names.begin(), names.end(), f) == names.end())
      throw UsageError("unknown filter '" + f + "'");
  }
  RingEvaluationResult res;
  for (const auto& dir : dirs) {
    const io::RingTrial trial = io::read_ring_trial(dir);
    res.trials.push_back(trial.name);
    for (const bool rigid : {true, false}) {
      const io::RingImuStream& imu = rigid ? trial.rigid : trial.nonrigid;
      const std::string attachment = rigid ? "rigid" : "nonrigid";
      const double offset =
          std::isfinite(eval.time_offset_s) ? eval.time_offset_s : ring_time_offset(imu, trial);
      for (const RingPair& pair : ring_pairs()) {
        if (hooks.interrupted && hooks.interrupted()) return res;
        if (hooks.progress) hooks.progress(trial.name + " " + pair.name() + " " + attachment);
        RingPairRecording rec = ring_pair_recording(imu, pair, eval.start);
        if (!eval.convert_dir.empty())
          write_pair_files(eval.convert_dir / trial.name / (pair.name() + "_" + attachment), rec,
                           trial, pair);
        skip_start(rec, eval.skip_s);
        // IMU sample i of the shortened recording is sample i + skip of the trial.
        const double skipped = std::round(eval.skip_s * imu.rate_hz) / imu.rate_hz;
        const auto label = [&](RingScore s, const std::string& method) {
          s.trial = trial.name;
          s.pair = pair.name();
          s.attachment = attachment;
          s.method = method;
          s.time_offset = offset;  // the clocks' offset (not the skip)
          return s;
        };
        // (a) Independent per-segment filters, no joint model.
        for (const auto& name : eval.filters) {
          auto fu = fusion::make_filter(name, imu.rate_hz);
          auto ff = fusion::make_filter(name, imu.rate_hz);
          std::vector<Quat> qu, qf;
          for (std::size_t i = 0; i < rec.upper_arm.size(); ++i) {
            fu->update(rec.upper_arm[i].gyr, rec.upper_arm[i].acc, nullptr);
            ff->update(rec.forearm[i].gyr, rec.forearm[i].acc, nullptr);
            // At the sample's instant, as the tracker reports it: the filter has integrated
            // this sample's rate over the interval after it.
            const double dt = 1.0 / imu.rate_hz;
            qu.push_back(fu->quat() *
                         quat_from_rotvec(-dt * (rec.upper_arm[i].gyr - fu->gyro_bias())));
            qf.push_back(ff->quat() *
                         quat_from_rotvec(-dt * (rec.forearm[i].gyr - ff->gyro_bias())));
          }
          res.scores.push_back(label(
              score_relative(qu, qf, imu.rate_hz, trial, pair, eval.warmup_s, offset + skipped),
              name + "-6d"));
        }
        // (b) The arm tracker (segment → body; the segment frames are constant once calibrated).
        arm::ArmTracker tracker(rec.config, eval.params);
        std::vector<Quat> qu, qf;
        double t_cal = kNaN;
        double confidence = 0;
        for (std::size_t i = 0; i < rec.upper_arm.size(); ++i) {
          const arm::ArmPose& p = tracker.update(rec.upper_arm[i], rec.forearm[i]);
          const bool tracking = p.calibration == arm::CalibrationState::kTracking;
          if (tracking && !std::isfinite(t_cal)) {
            t_cal = p.t;
            confidence = p.calibration_confidence;
          }
          qu.push_back(p.upper_arm);
          qf.push_back(p.forearm);
        }
        RingScore s;
        if (std::isfinite(t_cal)) {
          s = score_relative(qu, qf, imu.rate_hz, trial, pair, std::max(eval.warmup_s, t_cal),
                             offset + skipped);
          s.calibrated_t = t_cal;
          s.confidence = confidence;
        } else {
          s.calibrated = false;
          s.joint_rotation_rms = s.hinge_rms = kNaN;
          s.calibrated_t = kNaN;
          s.time_offset = offset;
        }
        res.scores.push_back(label(s, "tracker"));
      }
    }
  }
  res.completed = true;
  return res;
}

}  // namespace armtrack::offline
