#include "armtrack/arm/elbow_axis_estimation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "armtrack/core/units.hpp"

namespace armtrack::arm {
namespace {

constexpr int kParams = 6;  // j1 tangent (2), j2 tangent (2), heading, heading rate
constexpr int kIterations = 15;
constexpr std::size_t kMinSamples = 50;
/// Starting headings tried, evenly around the circle (the 6-D filters' headings are arbitrary).
constexpr int kHeadingStarts = 8;

/// Two unit vectors orthogonal to `v` (and each other).
void tangents(const Vec3& v, Vec3& u, Vec3& w) {
  const Vec3 a = std::abs(v.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  u = v.cross(a).normalized();
  w = v.cross(u);
}

struct Model {
  Vec3 j1, j2;
  double h = 0, hr = 0;
  Model moved(const Eigen::Matrix<double, kParams, 1>& d) const {
    Vec3 u1, w1, u2, w2;
    tangents(j1, u1, w1);
    tangents(j2, u2, w2);
    return {(j1 + d[0] * u1 + d[1] * w1).normalized(), (j2 + d[2] * u2 + d[3] * w2).normalized(),
            h + d[4], hr + d[5]};
  }
};

/// A sample with its orientations as matrices and its rates in the earths (what the residuals
/// need, whatever the axes and heading).
struct Prepared {
  Eigen::Matrix3d r1, r2;  // sensor → own earth
  Vec3 w1e, w2e;           // rates in the own earths
  double t = 0.0;
};

Prepared prepare(const ElbowFitSample& s) {
  return {s.q1.toRotationMatrix(), s.q2.toRotationMatrix(), s.q1 * s.w1, s.q2 * s.w2, s.t};
}

using Jacobian = Eigen::Matrix<double, 2, kParams>;

/// The two residuals of one sample (already divided by their σ) and, if `jac`, their derivatives
/// by the parameters of Model::moved at 0 (the tangent steps (u, w) of the axes are `tan`);
/// (c, sn) = cos, sin of the relative heading at the sample, m.h + m.hr·dt, dt = t − t_ref.
Eigen::Vector2d residual(const Model& m, const std::array<Vec3, 4>& tan, const Prepared& s,
                         double c, double sn, double dt, const ElbowFitSigmas& sg,
                         Jacobian* jac) {
  const auto rz = [c, sn](const Vec3& v) {
    return Vec3(c * v.x() - sn * v.y(), sn * v.x() + c * v.y(), v.z());
  };
  const Vec3 a = s.r1 * m.j1;
  const Vec3 b = rz(s.r2 * m.j2);
  const Vec3 w2r = rz(s.w2e);
  const Vec3 wrel = w2r - s.w1e;
  const Vec3 axb = a.cross(b);
  const double wn = wrel.norm();
  const double den = sg.rate + sg.rate_rel * wn;
  const double num = wrel.dot(axb);
  const Eigen::Vector2d r(a.dot(b) / sg.orthogonality, num / den);
  if (jac == nullptr) return r;
  Jacobian& J = *jac;
  const double so = sg.orthogonality;
  const Vec3 da0 = s.r1 * tan[0], da1 = s.r1 * tan[1];
  const Vec3 db2 = rz(s.r2 * tan[2]), db3 = rz(s.r2 * tan[3]);
  const Vec3 db_h(-b.y(), b.x(), 0.0);        // d b / d heading = z × b
  const Vec3 dw_h(-w2r.y(), w2r.x(), 0.0);    // d wrel / d heading
  const double dden_h = wn > 0 ? sg.rate_rel * wrel.dot(dw_h) / wn : 0.0;
  J(0, 0) = da0.dot(b) / so;
  J(0, 1) = da1.dot(b) / so;
  J(0, 2) = a.dot(db2) / so;
  J(0, 3) = a.dot(db3) / so;
  J(0, 4) = a.dot(db_h) / so;
  J(1, 0) = wrel.dot(da0.cross(b)) / den;
  J(1, 1) = wrel.dot(da1.cross(b)) / den;
  J(1, 2) = wrel.dot(a.cross(db2)) / den;
  J(1, 3) = wrel.dot(a.cross(db3)) / den;
  J(1, 4) = (dw_h.dot(axb) + wrel.dot(a.cross(db_h))) / den - num * dden_h / (den * den);
  J.col(5) = J.col(4) * dt;
  return r;
}

std::array<Vec3, 4> tangents_of(const Model& m) {
  std::array<Vec3, 4> t;
  tangents(m.j1, t[0], t[1]);
  tangents(m.j2, t[2], t[3]);
  return t;
}

/// Levenberg–Marquardt from one start, a pass at a time (a pass = one sweep over the samples).
/// A trial step's sweep evaluates its cost and, with it, the normal equations at the trial model:
/// accepted (the usual case), they are the next iteration's; rejected, they are dropped. The
/// result is that of the textbook order (cost sweep, then a Jacobian sweep after acceptance)
/// with one sweep per iteration instead of two.
struct Run {
  using Normal = Eigen::Matrix<double, kParams, kParams>;
  using Vector = Eigen::Matrix<double, kParams, 1>;
  Model m;
  double c = 0.0;
  double lambda = 1e-3;
  int it = 0, tries = 0;
  bool started = false, done = false;
  Normal jtj = Normal::Zero();  // JᵀJ at the last linearisation: also the estimate's information
  Vector jtr = Vector::Zero();

  /// Cost of `n` over `v` and its normal equations (JᵀJ, Jᵀr).
  static double sweep(const Model& n, const std::vector<Prepared>& v, double t_ref,
                      const ElbowFitSigmas& sg, Normal& a, Vector& g) {
    a.setZero();
    g.setZero();
    const std::array<Vec3, 4> tan = tangents_of(n);
    Jacobian J;
    double cn = 0;
    // The heading at each sample, turned on from the one before by the heading rate (the samples
    // are in time order; steps of a few hundredths of a radian, where the series is exact to
    // 1e-13), recomputed with sin and cos every 32 samples and after larger steps.
    double c = 1.0, sn = 0.0, t_prev = 0.0;
    std::size_t k = 0;
    for (const auto& s : v) {
      const double dt = s.t - t_ref;
      const double step = n.hr * (s.t - t_prev);
      if (k++ % 32 == 0 || !(std::abs(step) < 0.05)) {
        c = std::cos(n.h + n.hr * dt);
        sn = std::sin(n.h + n.hr * dt);
      } else {
        const double d2 = step * step;
        const double cd = 1.0 - d2 * (0.5 - d2 / 24.0);
        const double sd = step * (1.0 - d2 * (1.0 / 6.0 - d2 / 120.0));
        const double c2 = c * cd - sn * sd;
        sn = sn * cd + c * sd;
        c = c2;
      }
      t_prev = s.t;
      const Eigen::Vector2d r = residual(n, tan, s, c, sn, dt, sg, &J);
      cn += r.squaredNorm();
      a.noalias() += J.transpose() * J;
      g.noalias() += J.transpose() * r;
    }
    return cn;
  }

  void pass(const std::vector<Prepared>& v, double t_ref, const ElbowFitSigmas& sg) {
    if (!started) {
      c = sweep(m, v, t_ref, sg, jtj, jtr);
      started = true;
      return;
    }
    Normal a = jtj;
    a.diagonal() *= 1.0 + lambda;
    const Vector d = a.ldlt().solve(-jtr);
    const Model n = m.moved(d);
    Normal an;
    Vector gn;
    const double cn = sweep(n, v, t_ref, sg, an, gn);
    if (cn < c) {
      const bool converged = c - cn < 1e-6 * c;
      m = n;
      c = cn;
      lambda = std::max(1e-6, lambda * 0.3);
      done = converged || ++it >= kIterations;
      if (!done) {  // the information (jtj) stays that of the last linearisation, as before
        jtj = an;
        jtr = gn;
        tries = 0;
      }
    } else {
      lambda *= 10.0;
      done = ++tries >= 6;
    }
  }
};

ElbowAxesEstimate estimate_of(const Run& r, double t_ref, double n_res, double correlated) {
  ElbowAxesEstimate out;
  out.valid = true;
  out.j1 = r.m.j1;
  out.j2 = r.m.j2;
  out.heading = std::remainder(r.m.h, 2 * units::kPi);
  out.heading_rate = r.m.hr;
  out.t_ref = t_ref;
  out.cost = r.c / n_res;
  // Covariance from the information, the residuals' σ scaled up if the fit is worse than
  // them, and consecutive samples counted as one per `correlated`.
  const double scale = std::max(1.0, out.cost) * std::max(1.0, correlated);
  const Eigen::Matrix<double, kParams, kParams> cov = r.jtj.inverse() * scale;
  if (cov.allFinite()) {
    const double s1 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov.block<2, 2>(0, 0))
                          .eigenvalues()
                          .maxCoeff();
    const double s2 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov.block<2, 2>(2, 2))
                          .eigenvalues()
                          .maxCoeff();
    out.axis_sigma = std::sqrt(std::max({s1, s2, 0.0}));
    out.heading_sigma = std::sqrt(std::max(cov(4, 4), 0.0));
  }
  return out;
}

}  // namespace

struct ElbowAxesFit::State {
  std::vector<Prepared> v;
  ElbowFitSigmas sg;
  double t_ref = 0.0, correlated = 1.0;
  std::vector<Run> runs;
  std::size_t current = 0, evaluations = 0;
  bool running = false;
  std::vector<ElbowAxesEstimate> minima;

  void finish() {
    running = false;
    minima.clear();
    const double n_res = 2.0 * static_cast<double>(v.size());
    for (const Run& r : runs) {
      const ElbowAxesEstimate out = estimate_of(r, t_ref, n_res, correlated);
      // Distinct minima only (the same axes up to sign and the same heading).
      bool seen = false;
      for (const auto& o : minima)
        seen |= std::abs(o.j1.dot(out.j1)) > 0.999 && std::abs(o.j2.dot(out.j2)) > 0.999 &&
                std::abs(std::remainder(o.heading - out.heading, 2 * units::kPi)) < 0.05;
      if (!seen) minima.push_back(out);
    }
    std::sort(minima.begin(), minima.end(), [](const ElbowAxesEstimate& a,
                                               const ElbowAxesEstimate& b) {
      return a.cost < b.cost;
    });
    runs.clear();
    v.clear();
  }
};

ElbowAxesFit::ElbowAxesFit() : s_(std::make_unique<State>()) {}
ElbowAxesFit::~ElbowAxesFit() = default;
ElbowAxesFit::ElbowAxesFit(ElbowAxesFit&&) noexcept = default;
ElbowAxesFit& ElbowAxesFit::operator=(ElbowAxesFit&&) noexcept = default;

void ElbowAxesFit::start(const std::vector<ElbowFitSample>& samples, const Vec3& j1_0,
                         const Vec3& j2_0, const ElbowAxesEstimate& guess, double correlated,
                         const ElbowFitSigmas& sigmas, bool all_starts) {
  State& st = *s_;
  st.minima.clear();
  st.runs.clear();
  st.v.clear();
  st.current = 0;
  st.evaluations = 0;
  st.running = false;
  if (samples.size() < kMinSamples) return;
  st.sg = sigmas;
  st.correlated = correlated;
  st.t_ref = 0.5 * (samples.front().t + samples.back().t);
  st.v.reserve(samples.size());
  for (const auto& x : samples) st.v.push_back(prepare(x));
  if (guess.valid) {
    Run r;
    r.m = {guess.j1, guess.j2, guess.heading + guess.heading_rate * (st.t_ref - guess.t_ref),
           guess.heading_rate};
    st.runs.push_back(r);
  }
  if (all_starts || !guess.valid) {
    for (int k = 0; k < kHeadingStarts; ++k) {
      Run r;
      r.m = {j1_0.normalized(), j2_0.normalized(), 2 * units::kPi * k / kHeadingStarts, 0};
      st.runs.push_back(r);
    }
  }
  st.running = true;
}

bool ElbowAxesFit::step(std::size_t budget) {
  State& st = *s_;
  std::size_t spent = 0;
  while (st.running) {
    Run& r = st.runs[st.current];
    const std::size_t cost = 2 * st.v.size();  // a sweep with the Jacobian
    if (spent > 0 && spent + cost > budget) break;
    r.pass(st.v, st.t_ref, st.sg);
    spent += cost;
    if (r.done && ++st.current == st.runs.size()) st.finish();
  }
  st.evaluations += spent;
  return done();
}

bool ElbowAxesFit::running() const {
  return s_->running;
}
bool ElbowAxesFit::done() const {
  return !s_->running && !s_->minima.empty();
}
std::size_t ElbowAxesFit::evaluations() const {
  return s_->evaluations;
}
const std::vector<ElbowAxesEstimate>& ElbowAxesFit::minima() const {
  return s_->minima;
}

std::vector<ElbowAxesEstimate> estimate_elbow_axes(const std::vector<ElbowFitSample>& samples,
                                                   const Vec3& j1_0, const Vec3& j2_0,
                                                   const ElbowAxesEstimate& guess,
                                                   double correlated,
                                                   const ElbowFitSigmas& sigmas) {
  ElbowAxesFit fit;
  fit.start(samples, j1_0, j2_0, guess, correlated, sigmas);
  fit.step(static_cast<std::size_t>(-1));
  return fit.minima();
}

}  // namespace armtrack::arm
