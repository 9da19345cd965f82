#include "ets/mechanics/stiffness.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ets/geometry/ball_clip.h"
#include "ets/geometry/cell.h"
#include "ets/mechanics/contact_planes.h"
#include "ets/mechanics/particle_forces.h"
#include "ets/parallel.h"

namespace ets {
namespace {

using Mat3 = Eigen::Matrix3d;
using Triplets = std::vector<Eigen::Triplet<double>>;

// The particles particle i's ball depends on: i itself, then the particle planes in order.
std::vector<int> local_particles(int i, const std::vector<ClipPlane>& planes) {
  std::vector<int> local{i};
  for (const ClipPlane& p : planes)
    if (!is_wall_id(p.id)) local.push_back(p.id);
  return local;
}

void add_block(Triplets& t, int row_particle, int col_particle, const Mat3& B) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (B(a, b) != 0.0) t.emplace_back(3 * row_particle + a, 3 * col_particle + b, B(a, b));
}

// k g gᵀ added to K over the local particles, g = ∇vol_i in blocks g_r (r = 0: x_i). Bounded
// (FeedbackCoupling::bounded): each pair of blocks between two partners r ≠ c of i (r, c ≥ 1) is
// replaced by its bound k(g_r g_cᵀ + g_c g_rᵀ) ≼ k|g_r||g_c|(ĝ_r ĝ_rᵀ + ĝ_c ĝ_cᵀ) on the
// diagonal, so K keeps the pattern of the contacts and only grows by a positive semidefinite term.
void add_feedback(Eigen::MatrixXd& K, const Eigen::VectorXd& g, double k, FeedbackCoupling coupling) {
  if (coupling == FeedbackCoupling::exact) {
    K += k * g * g.transpose();
    return;
  }
  const int m = static_cast<int>(g.size() / 3);
  double partners = 0.0;  // Σ_{r ≥ 1} |g_r|
  for (int r = 1; r < m; ++r) partners += g.segment<3>(3 * r).norm();
  for (int r = 0; r < m; ++r) {
    const Eigen::Vector3d gr = g.segment<3>(3 * r);
    K.block<3, 3>(0, 3 * r) += k * g.head<3>() * gr.transpose();
    if (r == 0) continue;
    K.block<3, 3>(3 * r, 0) += k * gr * g.head<3>().transpose();
    const double norm = gr.norm();
    if (norm > 0.0) K.block<3, 3>(3 * r, 3 * r) += k * (partners / norm) * gr * gr.transpose();
  }
}

// Closed form for a ball on the cap path. With L the local particles (L[0] = i) and h_f(x)
// the distance of face f: ∇vol = Σ_f S_f ∇h_f, ∇²vol = −Σ_f (2π h_f ∇h_f ∇h_fᵀ − S_f ∇²h_f),
// K_i = −P_eff ∇²vol + k ∇vol ∇volᵀ.
void cap_blocks(const PotentialData& data, const std::vector<Vec3>& x, int i,
                const ClippedBall& ball, const std::vector<int>& L, FeedbackCoupling coupling,
                Triplets& out) {
  const int m = static_cast<int>(L.size());
  const Vec3& xi = x[i];
  const double R0i = (*data.R0)[i];
  const VolumeFeedback fb = volume_feedback(data, i);
  const double P_eff = (*data.P)[i] - (fb.k > 0.0 ? fb.k * (ball.volume - fb.Vt) : 0.0);

  Eigen::MatrixXd hess_vol = Eigen::MatrixXd::Zero(3 * m, 3 * m);
  Eigen::VectorXd grad_vol = Eigen::VectorXd::Zero(3 * m);
  for (const FaceContact& f : ball.faces) {
    Eigen::VectorXd gh = Eigen::VectorXd::Zero(3 * m);  // ∇h_f over the local coordinates
    if (is_wall_id(f.id)) {
      gh.head<3>() = -f.n;
      if (wall_of(f.id) == Wall::Die) {  // h = Rd − r: ∇²h = −(I_xy − e_r e_rᵀ)/r
        const double r = std::hypot(xi.x(), xi.y());
        Mat3 Pxy = Mat3::Zero();
        Pxy(0, 0) = Pxy(1, 1) = 1.0;
        hess_vol.topLeftCorner<3, 3>() -= f.area * (Pxy - f.n * f.n.transpose()) / r;
      }
    } else {
      const int k = static_cast<int>(std::find(L.begin(), L.end(), f.id) - L.begin());
      const Vec3 d_vec = x[f.id] - xi;
      const double d = d_vec.norm();
      const Vec3 n = d_vec / d;
      const double a = R0i * R0i - (*data.R0)[f.id] * (*data.R0)[f.id];
      const double h1 = 1.0 - f.h / d, h2 = a / (d * d * d);  // dh/dd, d²h/dd²
      gh.segment<3>(0) = -h1 * n;
      gh.segment<3>(3 * k) = h1 * n;
      const Mat3 A = h2 * n * n.transpose() + (h1 / d) * (Mat3::Identity() - n * n.transpose());
      // ∇²vol −= −S ∇²h (the S ∇²h part), with ∇²h = [[A, −A], [−A, A]] on (i, k)
      hess_vol.block<3, 3>(0, 0) += f.area * A;
      hess_vol.block<3, 3>(3 * k, 3 * k) += f.area * A;
      hess_vol.block<3, 3>(0, 3 * k) -= f.area * A;
      hess_vol.block<3, 3>(3 * k, 0) -= f.area * A;
    }
    hess_vol -= 2.0 * M_PI * f.h * gh * gh.transpose();
    grad_vol += f.area * gh;
  }
  Eigen::MatrixXd K = -P_eff * hess_vol;
  if (fb.k > 0.0) add_feedback(K, grad_vol, fb.k, coupling);
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < m; ++c) add_block(out, L[r], L[c], K.block<3, 3>(3 * r, 3 * c));
}

// The forces particle i's faces put on its local particles, at positions x with x_i's planes
// rebuilt from the ids of `base`, pushing with P and feedback fb.
Eigen::VectorXd local_forces(const PotentialData& data, const std::vector<Vec3>& x, int i,
                             const std::vector<ClipPlane>& base, const std::vector<int>& L,
                             double P, const VolumeFeedback& fb) {
  const Vec3& xi = x[i];
  std::vector<ClipPlane> planes;
  for (const ClipPlane& p : base)
    if (!is_wall_id(p.id)) planes.push_back(radical_plane(xi, (*data.R0)[i], x[p.id], (*data.R0)[p.id], p.id));
  data.container->wall_planes(xi, std::numeric_limits<double>::infinity(), planes);
  const ClippedBall ball = clip_ball((*data.R)[i], planes, data.cap_fast_path);
  Eigen::VectorXd F = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(L.size()));
  std::vector<FaceTerm> terms;
  particle_forces(ball, xi, x, P, fb, terms);
  for (const FaceTerm& t : terms) {
    F.head<3>() += t.on_i;
    if (is_wall_id(t.id)) continue;
    const auto k = std::find(L.begin(), L.end(), t.id) - L.begin();
    F.segment<3>(3 * k) -= t.on_i;
  }
  return F;
}

// Central differences of the face terms of particle i over its local particles: K = −∂f/∂x.
// Exact coupling: of the terms with the feedback. Bounded: of the terms at the frozen P_eff of
// `ball` (−P_eff ∇²vol), with the feedback's k ∇vol ∇volᵀ added as add_feedback bounds it.
void differenced_blocks(const PotentialData& data, std::vector<Vec3>& x, int i,
                        const ClippedBall& ball, const std::vector<ClipPlane>& planes,
                        const std::vector<int>& L, FeedbackCoupling coupling, Triplets& out) {
  const int m = static_cast<int>(L.size());
  const double step = kStiffnessStep * (*data.R)[i];
  const VolumeFeedback fb = volume_feedback(data, i);
  const bool split = coupling == FeedbackCoupling::bounded && fb.k > 0.0;
  const double P = split ? (*data.P)[i] - fb.k * (ball.volume - fb.Vt) : (*data.P)[i];
  const VolumeFeedback pushed = split ? VolumeFeedback{} : fb;
  Eigen::MatrixXd K(3 * m, 3 * m);
  for (int c = 0; c < m; ++c) {
    for (int a = 0; a < 3; ++a) {
      const double saved = x[L[c]][a];
      x[L[c]][a] = saved + step;
      const Eigen::VectorXd plus = local_forces(data, x, i, planes, L, P, pushed);
      x[L[c]][a] = saved - step;
      const Eigen::VectorXd minus = local_forces(data, x, i, planes, L, P, pushed);
      x[L[c]][a] = saved;
      K.col(3 * c + a) = -(plus - minus) / (2.0 * step);
    }
  }
  // ∇vol over the local coordinates: the face terms at a unit pressure (Π = −vol), which hold
  // the tilt of faces whose centroid is off their axis (S (c − x_i)/d), unlike Σ S_f ∇h_f.
  if (split) add_feedback(K, local_forces(data, x, i, planes, L, 1.0, VolumeFeedback{}), fb.k, coupling);
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < m; ++c) add_block(out, L[r], L[c], K.block<3, 3>(3 * r, 3 * c));
}

}  // namespace

StiffnessResult stiffness_matrix(const PotentialData& data, const std::vector<Vec3>& x,
                                 FeedbackCoupling coupling) {
  const int n = static_cast<int>(x.size());
  StiffnessResult out;
  const ContactPlanes contacts(*data.container, *data.R0, *data.R, x, data.neighbors);
  // Each particle's blocks in parallel into its own triplet list, concatenated below in index
  // order: the same triplets in the same order as one thread, so K has the same bits. A
  // particle beyond the first failed one is not needed and is skipped once that one is known.
  std::vector<Triplets> blocks(n);
  std::vector<char> differenced(n, 0), failed(n, 0);
  std::atomic<int> first_failed{n};
#pragma omp parallel if (n >= kMinParallelParticles)
  {
    std::vector<Vec3> work = x;  // perturbed in place by the differences, restored after each
    std::vector<ClipPlane> planes;
#pragma omp for schedule(dynamic, 8)
    for (int i = 0; i < n; ++i) {
      if (i > first_failed.load(std::memory_order_relaxed)) continue;
      // Invalid where the potential is (potential.cpp): a centre beyond a wall, or on another.
      const bool ok = data.container->contains(x[i]) && contacts.planes(i, planes);
      const ClippedBall ball = ok ? clip_ball((*data.R)[i], planes, data.cap_fast_path) : ClippedBall{};
      if (ok && !ball.faces.empty()) {
        const std::vector<int> L = local_particles(i, planes);
        if (!ball.impinged) {
          cap_blocks(data, x, i, ball, L, coupling, blocks[i]);
        } else {
          differenced[i] = 1;
          differenced_blocks(data, work, i, ball, planes, L, coupling, blocks[i]);
        }
      }
      if (!ok) {
        failed[i] = 1;
        lower_to(first_failed, i);
      }
    }
  }
  Triplets triplets;
  std::size_t count = 0;
  for (const Triplets& b : blocks) count += b.size();
  triplets.reserve(count);
  for (int i = 0; i < n; ++i) {
    out.differenced += differenced[i];
    if (failed[i]) {
      out.valid = false;
      return out;
    }
    triplets.insert(triplets.end(), blocks[i].begin(), blocks[i].end());
  }
  Eigen::SparseMatrix<double> K(3 * n, 3 * n);
  K.setFromTriplets(triplets.begin(), triplets.end());
  out.K = 0.5 * (K + Eigen::SparseMatrix<double>(K.transpose()));
  return out;
}

}  // namespace ets
