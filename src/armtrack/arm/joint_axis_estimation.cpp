#include "armtrack/arm/joint_axis_estimation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>

namespace armtrack::arm {
namespace {

constexpr int kIterations = 25;
constexpr std::size_t kMinSamples = 20;
/// |ω × j| below this (rad/s) is treated as zero: no direction information in that sample.
constexpr double kTinyRate = 1e-9;

/// Two unit vectors completing `j` to an orthonormal basis.
std::array<Vec3, 2> tangent_basis(const Vec3& j) {
  const Vec3 a = std::abs(j.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = j.cross(a).normalized();
  return {t1, j.cross(t1)};
}

struct Fit {
  Vec3 j1, j2;
  double cost = 0;
  Eigen::Matrix4d info = Eigen::Matrix4d::Zero();  // JᵀJ in the tangent coordinates
};

struct Data {
  const std::vector<Vec3>& w1;
  const std::vector<Vec3>& w2;
  const JointAxisGravity& gravity;
  bool use_gravity() const { return gravity.up1 && gravity.up2; }
};

/// Weighted cost, gradient pieces and JᵀWJ at (j1, j2); `gyro_cost` gets the unweighted gyro term.
Fit evaluate(const Data& d, const Vec3& j1, const Vec3& j2, Eigen::Vector4d* jte,
             double* gyro_cost = nullptr) {
  Fit f{j1, j2};
  const auto b1 = tangent_basis(j1), b2 = tangent_basis(j2);
  if (jte) jte->setZero();
  const bool grav = d.use_gravity();
  const double wg = grav ? 1.0 / (d.gravity.gyro_sigma * d.gravity.gyro_sigma) : 1.0;
  const double wa = grav ? 1.0 / (d.gravity.gravity_sigma * d.gravity.gravity_sigma) : 0.0;
  if (gyro_cost) *gyro_cost = 0;
  for (std::size_t i = 0; i < d.w1.size(); ++i) {
    const Vec3 c1 = d.w1[i].cross(j1), c2 = d.w2[i].cross(j2);
    const double n1 = c1.norm(), n2 = c2.norm();
    const double e = n1 - n2;
    f.cost += wg * e * e;
    if (gyro_cost) *gyro_cost += e * e;
    if (grav) {
      const Vec3& u1 = (*d.gravity.up1)[i];
      const Vec3& u2 = (*d.gravity.up2)[i];
      const double ea = u1.dot(j1) - u2.dot(j2);
      f.cost += wa * ea * ea;
      if (jte) {
        const Eigen::Vector4d row(u1.dot(b1[0]), u1.dot(b1[1]), -u2.dot(b2[0]), -u2.dot(b2[1]));
        f.info += wa * row * row.transpose();
        *jte += wa * row * ea;
      }
    }
    if (!jte) continue;
    const Vec3 g1 = n1 > kTinyRate ? Vec3(c1.cross(d.w1[i]) / n1) : Vec3::Zero();
    const Vec3 g2 = n2 > kTinyRate ? Vec3(c2.cross(d.w2[i]) / n2) : Vec3::Zero();
    const Eigen::Vector4d row(g1.dot(b1[0]), g1.dot(b1[1]), -g2.dot(b2[0]), -g2.dot(b2[1]));
    f.info += wg * row * row.transpose();
    *jte += wg * row * e;
  }
  return f;
}

Fit gauss_newton(const Data& data, Vec3 j1, Vec3 j2) {
  double lambda = 1e-3;
  Eigen::Vector4d jte;
  Fit cur = evaluate(data, j1, j2, &jte);
  for (int it = 0; it < kIterations; ++it) {
    Eigen::Matrix4d A = cur.info;
    A.diagonal() *= 1.0 + lambda;
    A.diagonal().array() += 1e-12;
    const Eigen::Vector4d d = -A.ldlt().solve(jte);
    if (!d.allFinite()) break;
    const auto b1 = tangent_basis(cur.j1), b2 = tangent_basis(cur.j2);
    const Vec3 n1 = (cur.j1 + d(0) * b1[0] + d(1) * b1[1]).normalized();
    const Vec3 n2 = (cur.j2 + d(2) * b2[0] + d(3) * b2[1]).normalized();
    Eigen::Vector4d jte_new;
    const Fit next = evaluate(data, n1, n2, &jte_new);
    if (next.cost < cur.cost) {
      const bool converged = cur.cost - next.cost < 1e-10 * (1.0 + cur.cost) || d.norm() < 1e-7;
      cur = next;
      jte = jte_new;
      lambda = std::max(lambda * 0.3, 1e-9);
      if (converged) break;
    } else {
      lambda *= 10.0;
      if (lambda > 1e6) break;
    }
  }
  return cur;
}

}  // namespace

namespace {

/// The estimate at `best`: residuals, signal and the axes' σ.
JointAxisEstimate summarise(const Data& data, const Fit& best, double correlated_samples) {
  JointAxisEstimate out;
  const std::size_t n = data.w1.size();
  out.valid = std::isfinite(best.cost);
  out.j1 = best.j1;
  out.j2 = best.j2;
  Eigen::Vector4d jte;
  double gyro_cost = 0;
  const Fit at = evaluate(data, out.j1, out.j2, &jte, &gyro_cost);
  out.residual_rms = std::sqrt(gyro_cost / static_cast<double>(n));
  double sig = 0;
  for (std::size_t i = 0; i < n; ++i)
    sig += std::pow(0.5 * (data.w1[i].cross(out.j1).norm() + data.w2[i].cross(out.j2).norm()), 2);
  out.signal_rms = std::sqrt(sig / static_cast<double>(n));
  const double dof = std::max(1.0, static_cast<double>(n) - 4.0);
  const double s2 = at.cost / dof * std::max(1.0, correlated_samples);
  const Eigen::Matrix4d cov = s2 * (at.info + 1e-12 * Eigen::Matrix4d::Identity()).inverse();
  const double v1 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov.block<2, 2>(0, 0))
                        .eigenvalues()
                        .maxCoeff();
  const double v2 = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov.block<2, 2>(2, 2))
                        .eigenvalues()
                        .maxCoeff();
  out.sigma = std::sqrt(std::max(v1, v2));
  if (!std::isfinite(out.sigma)) out.sigma = std::numeric_limits<double>::infinity();
  return out;
}

/// The gravity term when its samples pair with the gyro samples, else none.
JointAxisGravity matched(const JointAxisGravity& gravity, std::size_t n) {
  JointAxisGravity g = gravity;
  if (!g.up1 || !g.up2 || g.up1->size() != n || g.up2->size() != n) g.up1 = g.up2 = nullptr;
  return g;
}

}  // namespace

JointAxisEstimate estimate_joint_axes(const std::vector<Vec3>& w1, const std::vector<Vec3>& w2,
                                      const JointAxisEstimate& guess, double correlated_samples,
                                      const JointAxisGravity& gravity) {
  const std::size_t n = std::min(w1.size(), w2.size());
  if (n < kMinSamples || w1.size() != w2.size()) return {};
  const JointAxisGravity g = matched(gravity, n);
  const Data data{w1, w2, g};
  std::vector<std::pair<Vec3, Vec3>> starts;
  if (guess.valid) starts.emplace_back(guess.j1, guess.j2);
  const Vec3 axes[3] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  // Slightly off the coordinate axes, so that no start sits on a symmetric saddle.
  const Vec3 tilt(0.05, 0.03, 0.04);
  for (const Vec3& a : axes)
    for (const Vec3& b : axes)
      for (const double sign : {1.0, -1.0}) {
        if (sign < 0 && !data.use_gravity()) continue;  // the gyro term ignores signs
        starts.emplace_back((a + tilt).normalized(), sign * (b + tilt).normalized());
      }
  Fit best;
  best.cost = std::numeric_limits<double>::infinity();
  for (const auto& [s1, s2] : starts) {
    Fit f = gauss_newton(data, s1, s2);
    if (f.cost < best.cost) best = f;
  }
  return summarise(data, best, correlated_samples);
}

JointAxisEstimate refine_joint_axes(const std::vector<Vec3>& w1, const std::vector<Vec3>& w2,
                                    const JointAxisEstimate& guess, double correlated_samples,
                                    const JointAxisGravity& gravity) {
  const std::size_t n = std::min(w1.size(), w2.size());
  if (!guess.valid || n < kMinSamples || w1.size() != w2.size()) return {};
  const JointAxisGravity g = matched(gravity, n);
  const Data data{w1, w2, g};
  return summarise(data, gauss_newton(data, guess.j1, guess.j2), correlated_samples);
}

}  // namespace armtrack::arm
