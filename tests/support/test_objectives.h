#pragma once
// Small objectives with known minimisers for the minimiser tests.
//
// Residual ratio: every objective here reports residual_ratio = max_i |g_i| / F̄, with the force
// scale F̄ fixed when the objective is built (default 1). This mirrors ETS, where F̄ is a mean
// force of the configuration and does not change during one minimisation; a test that wants a
// relative criterion sets F̄ = mean_i |g_i(x0)| with use_start_scale(x0).
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Core>
#include <Eigen/QR>

#include "ets/solve/minimizer.h"

namespace ets::test {

class ScaledObjective : public Objective {
 public:
  Evaluation evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) final {
    ++evaluations_;
    gradient.resize(x.size());
    const double energy = energy_and_gradient(x, gradient);
    return {energy, gradient.lpNorm<Eigen::Infinity>() / force_scale_};
  }
  /// Sets F̄ = mean_i |g_i(x0)| (must be > 0).
  void use_start_scale(const Eigen::VectorXd& x0) {
    Eigen::VectorXd g(x0.size());
    energy_and_gradient(x0, g);
    force_scale_ = g.cwiseAbs().mean();
  }
  double force_scale() const { return force_scale_; }
  int evaluations() const { return evaluations_; }

 protected:
  virtual double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) = 0;

 private:
  double force_scale_ = 1.0;
  int evaluations_ = 0;
};

/// E = ½ (x − x*)ᵀ A (x − x*), A = Qᵀ diag(λ) Q with λ_i = condition^(i/(n−1)) spanning
/// [1, condition] and Q a fixed pseudo-random rotation; x*_i = sin(i + 1).
class Quadratic : public ScaledObjective {
 public:
  Quadratic(Eigen::Index n, double condition) : a_(n, n), minimiser_(n) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::MatrixXd m(n, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) m(i, j) = u(rng);
    const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(m).householderQ();
    Eigen::VectorXd lambda(n);
    for (Eigen::Index i = 0; i < n; ++i)
      lambda(i) = n > 1 ? std::pow(condition, double(i) / double(n - 1)) : 1.0;
    a_ = q.transpose() * lambda.asDiagonal() * q;
    for (Eigen::Index i = 0; i < n; ++i) minimiser_(i) = std::sin(double(i + 1));
  }
  Eigen::Index size() const override { return minimiser_.size(); }
  const Eigen::VectorXd& minimiser() const { return minimiser_; }
  double smallest_eigenvalue() const { return 1.0; }

 protected:
  double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    const Eigen::VectorXd d = x - minimiser_;
    gradient = a_ * d;
    return 0.5 * d.dot(gradient);
  }

 private:
  Eigen::MatrixXd a_;
  Eigen::VectorXd minimiser_;
};

/// Chained Rosenbrock E = Σ_{i<n−1} 100 (x_{i+1} − x_i²)² + (1 − x_i)²; minimiser x = 1.
class Rosenbrock : public ScaledObjective {
 public:
  explicit Rosenbrock(Eigen::Index n) : n_(n) {}
  Eigen::Index size() const override { return n_; }
  /// The classical start (−1.2, 1, −1.2, 1, …).
  Eigen::VectorXd start() const {
    Eigen::VectorXd x(n_);
    for (Eigen::Index i = 0; i < n_; ++i) x(i) = i % 2 == 0 ? -1.2 : 1.0;
    return x;
  }

 protected:
  double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    gradient.setZero();
    double e = 0.0;
    for (Eigen::Index i = 0; i + 1 < n_; ++i) {
      const double t = x(i + 1) - x(i) * x(i);
      const double s = 1.0 - x(i);
      e += 100.0 * t * t + s * s;
      gradient(i) += -400.0 * x(i) * t - 2.0 * s;
      gradient(i + 1) += 200.0 * t;
    }
    return e;
  }

 private:
  Eigen::Index n_;
};

/// The quadratic ½|x|², finite for the first `finite_evaluations` calls and NaN (energy and
/// gradient) afterwards; finite_evaluations = 0 is NaN everywhere.
class NanAfter : public ScaledObjective {
 public:
  NanAfter(Eigen::Index n, int finite_evaluations) : n_(n), finite_left_(finite_evaluations) {}
  Eigen::Index size() const override { return n_; }

 protected:
  double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    if (finite_left_ <= 0) {
      gradient.setConstant(std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::quiet_NaN();
    }
    --finite_left_;
    gradient = x;
    return 0.5 * x.squaredNorm();
  }

 private:
  Eigen::Index n_;
  int finite_left_;
};

/// E = ½ Σ k_i (x_i − c)² with k_i from 1 to 100, defined only for x_i > 0 (NaN outside),
/// minimiser x_i = c. Started far from c, a full gradient step leaves the domain.
class NanOutside : public ScaledObjective {
 public:
  NanOutside(Eigen::Index n, double c) : k_(n), c_(c) {
    for (Eigen::Index i = 0; i < n; ++i)
      k_(i) = n > 1 ? std::pow(100.0, double(i) / double(n - 1)) : 1.0;
  }
  Eigen::Index size() const override { return k_.size(); }
  double centre() const { return c_; }

 protected:
  double energy_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) override {
    if ((x.array() <= 0.0).any()) {
      gradient.setConstant(std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::quiet_NaN();
    }
    const Eigen::ArrayXd d = x.array() - c_;
    gradient = (k_.array() * d).matrix();
    return 0.5 * (k_.array() * d * d).sum();
  }

 private:
  Eigen::VectorXd k_;
  double c_;
};

}  // namespace ets::test
