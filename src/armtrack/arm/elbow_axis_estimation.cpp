#include "armtrack/arm/elbow_axis_estimation.hpp"

#include <Eigen/Dense>
#include <algorithm>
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

Vec3 rot_z(double a, const Vec3& v) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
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

/// The two residuals of one sample (already divided by their σ).
Eigen::Vector2d residual(const Model& m, const ElbowFitSample& s, double t_ref,
                         const ElbowFitSigmas& sg) {
  const double h = m.h + m.hr * (s.t - t_ref);
  const Vec3 a = s.q1 * m.j1;
  const Vec3 b = rot_z(h, s.q2 * m.j2);
  const Vec3 wrel = rot_z(h, s.q2 * s.w2) - s.q1 * s.w1;
  return {a.dot(b) / sg.orthogonality,
          wrel.dot(a.cross(b)) / (sg.rate + sg.rate_rel * wrel.norm())};
}

double cost(const Model& m, const std::vector<ElbowFitSample>& v, double t_ref,
            const ElbowFitSigmas& sg) {
  double c = 0;
  for (const auto& s : v) c += residual(m, s, t_ref, sg).squaredNorm();
  return c;
}

/// Levenberg–Marquardt from `m`; returns the cost and the final normal matrix in `info`.
double refine(Model& m, const std::vector<ElbowFitSample>& v, double t_ref,
              const ElbowFitSigmas& sg, Eigen::Matrix<double, kParams, kParams>& info) {
  constexpr double kStep = 1e-6;
  double c = cost(m, v, t_ref, sg);
  double lambda = 1e-3;
  for (int it = 0; it < kIterations; ++it) {
    Eigen::Matrix<double, kParams, kParams> jtj = Eigen::Matrix<double, kParams, kParams>::Zero();
    Eigen::Matrix<double, kParams, 1> jtr = Eigen::Matrix<double, kParams, 1>::Zero();
    std::array<Model, kParams> plus;
    for (int k = 0; k < kParams; ++k) {
      Eigen::Matrix<double, kParams, 1> d = Eigen::Matrix<double, kParams, 1>::Zero();
      d[k] = kStep;
      plus[static_cast<std::size_t>(k)] = m.moved(d);
    }
    for (const auto& s : v) {
      const Eigen::Vector2d r = residual(m, s, t_ref, sg);
      Eigen::Matrix<double, 2, kParams> J;
      for (int k = 0; k < kParams; ++k)
        J.col(k) = (residual(plus[static_cast<std::size_t>(k)], s, t_ref, sg) - r) / kStep;
      jtj += J.transpose() * J;
      jtr += J.transpose() * r;
    }
    info = jtj;
    bool improved = false;
    for (int tries = 0; tries < 6 && !improved; ++tries) {
      Eigen::Matrix<double, kParams, kParams> a = jtj;
      a.diagonal() *= 1.0 + lambda;
      const Eigen::Matrix<double, kParams, 1> d = a.ldlt().solve(-jtr);
      const Model n = m.moved(d);
      const double cn = cost(n, v, t_ref, sg);
      if (cn < c) {
        const bool converged = c - cn < 1e-6 * c;
        m = n;
        c = cn;
        lambda = std::max(1e-6, lambda * 0.3);
        improved = true;
        if (converged) return c;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  return c;
}

}  // namespace

std::vector<ElbowAxesEstimate> estimate_elbow_axes(const std::vector<ElbowFitSample>& samples,
                                                   const Vec3& j1_0, const Vec3& j2_0,
                                                   const ElbowAxesEstimate& guess,
                                                   double correlated,
                                                   const ElbowFitSigmas& sigmas) {
  std::vector<ElbowAxesEstimate> all;
  if (samples.size() < kMinSamples) return all;
  const double t_ref = 0.5 * (samples.front().t + samples.back().t);
  std::vector<Model> starts;
  if (guess.valid)
    starts.push_back({guess.j1, guess.j2, guess.heading + guess.heading_rate * (t_ref - guess.t_ref),
                      guess.heading_rate});
  for (int k = 0; k < kHeadingStarts; ++k)
    starts.push_back({j1_0.normalized(), j2_0.normalized(), 2 * units::kPi * k / kHeadingStarts, 0});
  const double n_res = 2.0 * static_cast<double>(samples.size());
  for (Model m : starts) {
    Eigen::Matrix<double, kParams, kParams> info = Eigen::Matrix<double, kParams, kParams>::Zero();
    const double c = refine(m, samples, t_ref, sigmas, info);
    ElbowAxesEstimate out;
    out.valid = true;
    out.j1 = m.j1;
    out.j2 = m.j2;
    out.heading = std::remainder(m.h, 2 * units::kPi);
    out.heading_rate = m.hr;
    out.t_ref = t_ref;
    out.cost = c / n_res;
    // Covariance from the information, the residuals' σ scaled up if the fit is worse than
    // them, and consecutive samples counted as one per `correlated`.
    const double scale = std::max(1.0, out.cost) * std::max(1.0, correlated);
    const Eigen::Matrix<double, kParams, kParams> cov = info.inverse() * scale;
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
    // Distinct minima only (the same axes up to sign and the same heading).
    bool seen = false;
    for (const auto& o : all)
      seen |= std::abs(o.j1.dot(out.j1)) > 0.999 && std::abs(o.j2.dot(out.j2)) > 0.999 &&
              std::abs(std::remainder(o.heading - out.heading, 2 * units::kPi)) < 0.05;
    if (!seen) all.push_back(out);
  }
  std::sort(all.begin(), all.end(),
            [](const ElbowAxesEstimate& a, const ElbowAxesEstimate& b) { return a.cost < b.cost; });
  return all;
}

}  // namespace armtrack::arm
