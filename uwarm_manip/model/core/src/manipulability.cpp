// Dynamic manipulability ellipsoids of one medium (docs/model.md, "Measures"): inertia-only
// J M^-1 diag(tau_max), scaled (Yoshikawa: torque margins left after the bias) and shifted
// (Chiacchio: centred at Jdot qd - J M^-1 h). Semi-axes and axes come from an SVD of the m x n
// map itself (accuracy degrading with cond(J), not cond(J)^2), via a Cholesky solve with M.
#include <cmath>

#include "internal.hpp"

namespace uwarm {

namespace {

// Semi-axes, measure and axes of the ellipsoid {A u : |u| <= 1} for A = J M^-1 diag(scale):
// its transpose, data.solved's rows scaled, is built in data.map and factored there. Directions
// beyond the Jacobian's rank get semi-axis 0. Axes are rows (unit vectors), each with its
// largest-magnitude component positive. The SVD starts from the left singular vectors in
// `basis` (a similar map's), which receives this map's.
double ellipsoid_shape(Data& data, int m, int rank, const Data::VecN& scale,
                       const EllipsoidOffsets& o, double* out, Data::TaskSvd& basis) {
  data.map.noalias() = scale.asDiagonal() * data.solved;     // (J M^-1 diag(scale))^T
  task_svd(data.map, basis, false, true);
  double measure = 1.0;
  for (int r = 0; r < m; ++r) {
    const double semi = r < rank ? basis.singular[r] : 0.0;
    out[o.semi_axes + r] = semi;
    measure *= semi;
    const auto axis = basis.left.col(r).head(m);
    const double flip = axis.maxCoeff() < -axis.minCoeff() ? -1.0 : 1.0;
    for (int c = 0; c < m; ++c) out[o.axes + r * m + c] = flip * axis[c];
  }
  return measure;
}

// The Cholesky factor L (lower, L L^T = a) of the symmetric positive-definite n x n `a`, stored
// transposed in the upper triangle of `u` (u(k, i) = L(i, k): every inner loop below runs down
// a column), with the reciprocals of its diagonal in `inverse`; false if `a` is not positive
// definite.
bool cholesky(const Data::MatN& a, Data::MatN& u, Data::VecN& inverse, int n) {
  for (int j = 0; j < n; ++j) {
    const double* uj = &u(0, j);
    double pivot = a(j, j);
    for (int k = 0; k < j; ++k) pivot -= uj[k] * uj[k];
    if (!(pivot > 0.0)) return false;
    inverse[j] = 1.0 / std::sqrt(pivot);
    u(j, j) = pivot * inverse[j];
    for (int i = j + 1; i < n; ++i) {
      const double* ui = &u(0, i);
      double value = a(i, j);
      for (int k = 0; k < j; ++k) value -= ui[k] * uj[k];
      u(j, i) = value * inverse[j];
    }
  }
  return true;
}

// x = (L L^T)^-1 b for the M columns of b (n x M), in place (factor as `cholesky` leaves it).
// The columns advance together, each with the operations of its own substitution.
template <int M>
void cholesky_solve(const Data::MatN& u, const Data::VecN& inverse, Data::MatNM& b, int n) {
  double* x[M];
  for (int c = 0; c < M; ++c) x[c] = &b(0, c);
  for (int i = 0; i < n; ++i) {                  // L y = b
    const double* ui = &u(0, i);
    double value[M];
    for (int c = 0; c < M; ++c) value[c] = x[c][i];
    for (int k = 0; k < i; ++k) {
      for (int c = 0; c < M; ++c) value[c] -= ui[k] * x[c][k];
    }
    for (int c = 0; c < M; ++c) x[c][i] = value[c] * inverse[i];
  }
  for (int i = n - 1; i >= 0; --i) {             // L^T x = y
    const double* ui = &u(0, i);
    double scaled[M];
    for (int c = 0; c < M; ++c) x[c][i] = scaled[c] = x[c][i] * inverse[i];
    for (int k = 0; k < i; ++k) {
      for (int c = 0; c < M; ++c) x[c][k] -= ui[k] * scaled[c];
    }
  }
}

void solve_task_columns(const Data::MatN& u, const Data::VecN& inverse, Data::MatNM& b, int n) {
  switch (b.cols()) {
    case 1: return cholesky_solve<1>(u, inverse, b, n);
    case 2: return cholesky_solve<2>(u, inverse, b, n);
    default: return cholesky_solve<3>(u, inverse, b, n);
  }
}

}  // namespace

bool manipulability(const Model& model, Data& data, int medium, int rank, double* out) {
  const MediumOffsets& o = model.offsets().media[medium];
  const int n = model.dof(), m = model.task_dim();
  const Data::MatN& mass = data.mass[medium];
  if (!cholesky(mass, data.factor, data.inverse_pivots, n)) return false;
  data.solved = data.jac.transpose();
  solve_task_columns(data.factor, data.inverse_pivots, data.solved, n);   // M^-1 J^T (n x m)
  const Data::VecN& tau_max = model.effort_limits();

  // Inertia-only (= the shifted ellipsoid's shape): the full torque box. Each medium's map
  // starts from the left singular vectors of the same map in the other medium when there are
  // some (the media differ by the added mass only), else from J's; the scaled map from the
  // inertia-only one.
  Data::TaskSvd& full = data.ellipsoid_svd[0];
  if (medium == 0) full.left = data.svd.left;
  out[o.full.measure] = ellipsoid_shape(data, m, rank, tau_max, o.full, out, full);
  out[o.full.saturated] = 0.0;
  Eigen::Map<Eigen::VectorXd>(out + o.full.torque_margin, n) = tau_max;
  Eigen::Map<Eigen::VectorXd>(out + o.full.center, m).setZero();

  // Scaled: the margins left after the bias h_s = h - M J^+ Jdot qd.
  data.scaled_bias = data.bias;
  data.scaled_bias.noalias() -= mass.lazyProduct(data.pinv_jdot);
  data.margin = tau_max - data.scaled_bias.cwiseAbs();
  const bool saturated = (data.margin.array() <= 0.0).any();
  Eigen::Map<Eigen::VectorXd>(out + o.scaled.torque_margin, n) = data.margin;
  data.usable = data.margin.cwiseMax(0.0);
  Data::TaskSvd& scaled = data.ellipsoid_svd[1];
  scaled.left = full.left;
  const double measure = ellipsoid_shape(data, m, rank, data.usable, o.scaled, out, scaled);
  out[o.scaled.measure] = saturated ? 0.0 : measure;
  if (saturated) {
    for (int r = 0; r < m; ++r) out[o.scaled.semi_axes + r] = 0.0;
  }
  out[o.scaled.saturated] = saturated ? 1.0 : 0.0;
  Eigen::Map<Eigen::VectorXd>(out + o.scaled.center, m) = data.jdot_qd - data.range_jdot;

  // Shifted centre Jdot qd - J M^-1 h (also the capability zonotope's centre).
  data.task_work.noalias() = data.solved.transpose().lazyProduct(data.bias);
  Eigen::Map<Eigen::VectorXd>(out + o.shifted_center, m) = data.jdot_qd - data.task_work;
  capability(model, data, o, rank, out);
  return true;
}

}  // namespace uwarm
