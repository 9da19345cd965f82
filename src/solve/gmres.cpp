#include "ets/solve/gmres.h"

#include <cassert>
#include <cmath>
#include <vector>

namespace ets {

GmresResult gmres(const std::function<bool(const Eigen::VectorXd&, Eigen::VectorXd&)>& apply,
                  const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& precondition,
                  const Eigen::VectorXd& b, const GmresOptions& options) {
  assert(options.max_iterations >= 1 && options.tolerance > 0.0 && options.tolerance < 1.0);
  GmresResult out;
  out.y = Eigen::VectorXd::Zero(b.size());
  const double beta = b.norm();
  if (!(beta > 0.0)) {
    out.relative_residual = 0.0;
    out.ok = true;
    return out;
  }
  const int m = options.max_iterations;
  std::vector<Eigen::VectorXd> V{b / beta}, Z;  // Arnoldi basis, preconditioned directions
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m + 1, m);  // rotated to upper triangular
  Eigen::VectorXd cs(m), sn(m), g = Eigen::VectorXd::Zero(m + 1);
  g[0] = beta;
  int k = 0;  // columns in use
  out.ok = true;
  Eigen::VectorXd w;
  for (; k < m; ++k) {
    Z.push_back(precondition(V[k]));
    if (!apply(Z[k], w)) {
      out.ok = false;
      Z.pop_back();
      break;
    }
    for (int i = 0; i <= k; ++i) {  // modified Gram-Schmidt
      H(i, k) = w.dot(V[i]);
      w -= H(i, k) * V[i];
    }
    const double subdiagonal = w.norm();
    H(k + 1, k) = subdiagonal;
    for (int i = 0; i < k; ++i) {  // earlier rotations on the new column
      const double t = cs[i] * H(i, k) + sn[i] * H(i + 1, k);
      H(i + 1, k) = -sn[i] * H(i, k) + cs[i] * H(i + 1, k);
      H(i, k) = t;
    }
    const double r = std::hypot(H(k, k), H(k + 1, k));
    // A maps the new direction to 0 (or to something not finite): it adds nothing.
    if (!(r > 0.0)) break;
    cs[k] = H(k, k) / r;
    sn[k] = H(k + 1, k) / r;
    H(k, k) = r;
    H(k + 1, k) = 0.0;
    g[k + 1] = -sn[k] * g[k];
    g[k] = cs[k] * g[k];
    out.relative_residual = std::abs(g[k + 1]) / beta;
    // A breakdown (the new direction lies in the basis) means the solution is exact in it.
    if (out.relative_residual <= options.tolerance || !(subdiagonal > 0.0)) {
      ++k;
      break;
    }
    V.push_back(w / subdiagonal);
  }
  out.iterations = static_cast<int>(Z.size());
  if (k == 0) return out;
  // y = Z · (H_k⁻¹ g_k), H_k upper triangular after the rotations.
  const Eigen::VectorXd c =
      H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
  for (int i = 0; i < k; ++i) out.y += c[i] * Z[i];
  return out;
}

}  // namespace ets
