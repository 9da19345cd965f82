#include "ets/protocol/fill.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <string>

#include "ets/error.h"
#include "ets/geometry/neighbor_grid.h"
#include "ets/mechanics/equilibrium_objective.h"
#include "ets/protocol/state_update.h"
#include "ets/solve/minimizer.h"
#include "ets/solve/progress_objective.h"

namespace ets {
namespace {

// The settling weight of a mean granule, in units of H̄·R0². The real weight (~1e-6 H̄R0² for
// mm granules) would make contacts overlap ~1e-7 R0 and the settling problem stiff beyond any
// minimiser (contact stiffness over load ~1e7); at 1e-3 they overlap ~1e-4 R0, the packing is
// the same to that overlap, and the conditioning is 1e4 times better. Weights scale with R0³.
constexpr double kSettleWeight = 1e-3;

// The bed settles with radii this much below the free radius (sphere of volume V0(1 − H̄/κ)),
// so that once the weights are gone every resting contact (overlap ~1.6e-4 R0) is open by
// ~1.8e-3 R0: the compaction starts from a just-touching, force-free poured bed. Settled at the
// free radius, an unloaded bed would first have to relax its weight-carrying overlaps, and a
// bed whose forces all tend to zero has no residual ratio that can fall.
constexpr double kSettleShrink = 1e-3;

// A levelled fill's punch touches about one layer, m = A/(π R̄0²) granules, so it is about m/6
// times stiffer than a granule on its ~6 contacts (a frictionless packing is isostatic). Its
// variable is scaled by sqrt(6/m) to the granules' curvature. Unscaled (2000 granules, m ≈ 160,
// a punch of 100 granule weights), the settle ran out of its 20 000 evaluations at residual
// ratio 1.9; scaled, it settled in 11 799 (numerics.md, *Fill*).
constexpr double kGranuleContacts = 6.0;

// A settling progress line this often, s (FillOptions::progress).
constexpr double kSettleProgressSeconds = 10.0;

// Uniform in [0, 1) from the top 53 bits: the same sequence on every standard library.
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Random sequential addition: each sphere is tried at uniform random positions of the region
// until it overlaps none placed before. Returns the attempts, or 0 when a sphere found no room.
int add_spheres(const std::vector<double>& radii, const Container& region, double cell,
                std::mt19937_64& rng, Bed& bed) {
  bed = Bed{};

  // Placed spheres in a grid of cell 2·R_max: a dense vector of lists.
  const Vec3 lo = region.lo;
  const Vec3 ext = region.hi - region.lo;
  const int nx = std::max(1, static_cast<int>(ext.x() / cell) + 1);
  const int ny = std::max(1, static_cast<int>(ext.y() / cell) + 1);
  const int nz = std::max(1, static_cast<int>(ext.z() / cell) + 1);
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(nx) * ny * nz);
  auto index = [&](const Vec3& p, int a) {
    const int dims[3] = {nx, ny, nz};
    return std::clamp(static_cast<int>((p[a] - lo[a]) / cell), 0, dims[a] - 1);
  };
  auto fits = [&](const Vec3& p, double r) {
    const int ci = index(p, 0), cj = index(p, 1), ck = index(p, 2);
    for (int k = std::max(0, ck - 1); k <= std::min(nz - 1, ck + 1); ++k)
      for (int j = std::max(0, cj - 1); j <= std::min(ny - 1, cj + 1); ++j)
        for (int i = std::max(0, ci - 1); i <= std::min(nx - 1, ci + 1); ++i)
          for (int q : grid[(static_cast<std::size_t>(k) * ny + j) * nx + i]) {
            const double s = r + bed.R0[q];
            if ((bed.x[q] - p).squaredNorm() < s * s) return false;
          }
    return true;
  };

  constexpr int kTriesPerSphere = 20000;
  int attempts = 0;
  for (double r : radii) {
    bool placed = false;
    for (int t = 0; t < kTriesPerSphere && !placed; ++t) {
      ++attempts;
      Vec3 p;
      if (region.shape == ContainerShape::Cylinder) {
        const double rr = (region.radius - r) * std::sqrt(unit(rng)), phi = 2.0 * M_PI * unit(rng);
        p = Vec3(rr * std::cos(phi), rr * std::sin(phi), 0.0);
      } else {
        p = Vec3(region.lo.x() + r + unit(rng) * (ext.x() - 2 * r),
                 region.lo.y() + r + unit(rng) * (ext.y() - 2 * r), 0.0);
      }
      p.z() = region.lo.z() + r + unit(rng) * (ext.z() - 2 * r);
      if (!fits(p, r)) continue;
      grid[(static_cast<std::size_t>(index(p, 2)) * ny + index(p, 1)) * nx + index(p, 0)].push_back(bed.size());
      bed.x.push_back(p);
      bed.R0.push_back(r);
      placed = true;
    }
    if (!placed) return 0;
  }
  return attempts;
}

// Spreads the low 21 bits of v to every third bit (a Morton code's one coordinate).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

void order_along_morton_curve(Bed& bed, double cell) {
  const int n = bed.size();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (const Vec3& x : bed.x) lo = lo.cwiseMin(x);
  std::vector<std::uint64_t> key(n);
  for (int i = 0; i < n; ++i) {
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const double q = std::floor((bed.x[i][a] - lo[a]) / cell);
      code |= spread_bits(static_cast<std::uint64_t>(std::clamp(q, 0.0, 2097151.0))) << a;
    }
    key[i] = code;
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  Bed sorted;
  sorted.x.reserve(n);
  sorted.R0.reserve(n);
  for (int i : order) {
    sorted.x.push_back(bed.x[i]);
    sorted.R0.push_back(bed.R0[i]);
  }
  bed = std::move(sorted);
}

FillSummary fill_bed(const FillOptions& o, const Material& material, const Minimizer& minimizer,
                     Container& container, Bed& bed) {
  const auto t0 = std::chrono::steady_clock::now();
  FillSummary summary;
  bed = Bed{};
  std::mt19937_64 rng(o.seed);

  // The addition region: the container's footprint, tall enough for a 0.3 fill by default.
  const double mean_d = 0.5 * (o.diameter_min + o.diameter_max);
  const double solids = o.count * M_PI * mean_d * mean_d * mean_d / 6.0;
  constexpr double kAdditionFraction = 0.3;
  summary.addition_height = o.height > 0.0 ? o.height : solids / (kAdditionFraction * container.punch_area());
  summary.addition_height = std::max(summary.addition_height, 1.5 * o.diameter_max);
  std::vector<double> radii(o.count);
  for (double& r : radii) r = 0.5 * (o.diameter_min + unit(rng) * (o.diameter_max - o.diameter_min));
  std::sort(radii.begin(), radii.end(), std::greater<>());  // big ones first pack better

  // A region too crowded for the addition (narrow dies, many walls) is made taller and the
  // addition restarted; a height the user gave is kept.
  constexpr int kMaxRestarts = 20;
  Container region = container;
  region.lo.z() = 0.0;
  for (int restart = 0;; ++restart) {
    region.hi.z() = summary.addition_height;
    summary.attempts += add_spheres(radii, region, o.diameter_max, rng, bed);
    if (bed.size() == o.count) break;
    if (o.height > 0.0 || restart == kMaxRestarts)
      throw InputError("particles", "particles.count", std::to_string(o.count),
                       "too many granules for an addition region of height " +
                           std::to_string(summary.addition_height) + " m (placed " +
                           std::to_string(bed.size()) + "); raise particles.fill_height");
    summary.addition_height *= 1.25;
  }
  // Beds this large are numbered along a Morton curve, before the settle and again after it;
  // smaller ones, whose arrays the caches hold, keep the addition's order (and so their bits).
  const bool morton = o.count >= kMortonOrderFrom;
  if (morton) order_along_morton_curve(bed, o.diameter_max);

  // Settle: P̄ = H̄ and R from the volume law for a free granule, Vt = V0 (1 − H/κ); the top
  // wall is lifted out of reach.
  Container open = region;
  open.hi.z() = 2.0 * summary.addition_height + 4.0 * o.diameter_max;
  std::vector<double> R(bed.size()), P(bed.size(), material.hardness);
  std::vector<Vec3> weight(bed.size());
  double mean_R0 = 0.0;
  for (double r : bed.R0) mean_R0 += r / bed.size();
  const double mean_weight = kSettleWeight * material.hardness * mean_R0 * mean_R0;
  for (int i = 0; i < bed.size(); ++i) {
    R[i] = bed.R0[i] * std::cbrt(1.0 - material.hardness / material.bulk_modulus) * (1.0 - kSettleShrink);
    weight[i] = Vec3(0, 0, -mean_weight * std::pow(bed.R0[i] / mean_R0, 3));
  }
  // A levelled fill also presses the upper punch, started on the highest granule, with the
  // settling weight of a mean granule over its cross-section, and solves for its height.
  double punch_force = 0.0, punch_scale = 1.0;
  if (o.level) {
    open.hi.z() = top_of(bed);
    const double layer = container.punch_area() / (M_PI * mean_R0 * mean_R0);
    punch_force = layer * mean_weight;
    punch_scale = std::sqrt(kGranuleContacts / std::max(layer, kGranuleContacts));
  }
  const PotentialData data{&open, &bed.R0, &R, &P, &weight};
  std::optional<NeighborList> neighbors;
  if (o.neighbor_skin > 0.0) neighbors.emplace(o.neighbor_skin * mean_R0);
  EquilibriumObjective objective(data, bed.x, mean_R0, mean_weight, punch_force,
                                 neighbors ? &*neighbors : nullptr, punch_scale);
  Eigen::VectorXd u = objective.to_scaled(bed.x);
  summary.settle = minimize_showing_progress(
      minimizer, objective, u, minimizer.tolerance(), o.progress,
      [&] { return "ets: settling " + std::to_string(bed.size()) + " granules"; }, kSettleProgressSeconds);
  bed.x = objective.to_positions(u);
  const double punch = objective.container_at(u).hi.z();
  if (morton) order_along_morton_curve(bed, o.diameter_max);

  // A poured bed's punch starts on its highest granule, a levelled one's where it settled: on
  // the bed, carrying its load (the compaction then starts loaded, load_stepping.h).
  container.lo.z() = 0.0;
  container.hi.z() = o.level ? punch : top_of(bed);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.progress) {
    *o.progress << "ets: filled " << bed.size() << " granules" << (o.level ? ", levelled" : "")
                << ", settled: "
                << to_string(summary.settle.termination) << ", residual ratio "
                << summary.settle.residual_ratio << " after " << summary.settle.evaluations
                << " evaluations, " << summary.seconds << " s";
    if (!summary.settle.converged())
      *o.progress << " (not settled: the compaction starts from this bed; a larger "
                     "particles.settle_iterations gives the settle more evaluations)";
    *o.progress << "\n" << std::flush;
  }
  return summary;
}

}  // namespace ets
