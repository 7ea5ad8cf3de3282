// Dynamic manipulability ellipsoids of one medium (docs/model.md, "Measures"): inertia-only
// J M^-1 diag(tau_max), scaled (Yoshikawa: torque margins left after the bias) and shifted
// (Chiacchio: centred at Jdot qd - J M^-1 h). Semi-axes and axes come from an SVD of the m x n
// map itself (accuracy degrading with cond(J), not cond(J)^2), via a Cholesky solve with M.
#include <cmath>

#include "internal.hpp"

namespace uwarm {

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Semi-axes, measure and axes of the ellipsoid {A u : |u| <= 1} for A = J M^-1 diag(scale),
// given as its transpose in data.weighted-sized storage: data.solved rows scaled. Directions
// beyond the Jacobian's rank get semi-axis 0. Axes are rows (unit vectors), each with its
// largest-magnitude component positive.
double ellipsoid_shape(Data& data, int m, int rank, const Data::VecN& scale,
                       const EllipsoidOffsets& o, double* out, bool warm) {
  const Data::MatNM map_t = scale.asDiagonal() * data.solved;  // (J M^-1 diag(scale))^T
  task_svd(map_t, data.svd, false, warm);
  double measure = 1.0;
  for (int r = 0; r < m; ++r) {
    const double semi = r < rank ? data.svd.singular[r] : 0.0;
    out[o.semi_axes + r] = semi;
    measure *= semi;
    const auto axis = data.svd.left.col(r).head(m);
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

// x = (L L^T)^-1 b for every column of b (n x m), in place (factor as `cholesky` leaves it).
void cholesky_solve(const Data::MatN& u, const Data::VecN& inverse, Data::MatNM& b, int n,
                    int m) {
  for (int c = 0; c < m; ++c) {
    double* x = &b(0, c);
    for (int i = 0; i < n; ++i) {                  // L y = b
      const double* ui = &u(0, i);
      double value = x[i];
      for (int k = 0; k < i; ++k) value -= ui[k] * x[k];
      x[i] = value * inverse[i];
    }
    for (int i = n - 1; i >= 0; --i) {             // L^T x = y
      const double scaled = x[i] * inverse[i];
      x[i] = scaled;
      const double* ui = &u(0, i);
      for (int k = 0; k < i; ++k) x[k] -= ui[k] * scaled;
    }
  }
}

}  // namespace

bool manipulability(const Model& model, Data& data, int medium, int rank, double* out) {
  const ArmSpec& spec = model.spec();
  const MediumOffsets& o = model.offsets().media[medium];
  const int n = model.dof(), m = model.task_dim();
  const Data::MatN& mass = data.mass[medium];
  if (!cholesky(mass, data.factor, data.inverse_pivots, n)) return false;
  data.solved = data.jac_t;
  cholesky_solve(data.factor, data.inverse_pivots, data.solved, n, m);   // M^-1 J^T (n x m)
  data.jac_minv = data.solved.transpose();                     // J M^-1
  Data::VecN tau_max(n);
  for (int i = 0; i < n; ++i) tau_max[i] = spec.joints[i].effort_limit;

  // Inertia-only (= the shifted ellipsoid's shape): the full torque box.
  // J's SVD (data.svd) warm-starts the first map's; each map warm-starts the next.
  out[o.full.measure] = ellipsoid_shape(data, m, rank, tau_max, o.full, out, true);
  out[o.full.saturated] = 0.0;
  Eigen::Map<Eigen::VectorXd>(out + o.full.torque_margin, n) = tau_max;
  Eigen::Map<Eigen::VectorXd>(out + o.full.center, m).setZero();

  // Scaled: the margins left after the bias h_s = h - M J^+ Jdot qd.
  data.pinv_jdot.noalias() = data.pinv * data.jdot_qd;
  data.scaled_bias = data.bias;
  data.scaled_bias.noalias() -= mass * data.pinv_jdot;
  data.margin = tau_max - data.scaled_bias.cwiseAbs();
  const bool saturated = (data.margin.array() <= 0.0).any();
  Eigen::Map<Eigen::VectorXd>(out + o.scaled.torque_margin, n) = data.margin;
  const Data::VecN usable = data.margin.cwiseMax(0.0);
  const double measure = ellipsoid_shape(data, m, rank, usable, o.scaled, out, true);
  out[o.scaled.measure] = saturated ? 0.0 : measure;
  if (saturated) {
    for (int r = 0; r < m; ++r) out[o.scaled.semi_axes + r] = 0.0;
  }
  out[o.scaled.saturated] = saturated ? 1.0 : 0.0;
  data.task_work.noalias() = data.jac * data.pinv_jdot;
  Eigen::Map<Eigen::VectorXd>(out + o.scaled.center, m) = data.jdot_qd - data.task_work;

  // Shifted centre Jdot qd - J M^-1 h (also the capability zonotope's centre).
  data.task_work.noalias() = data.jac_minv * data.bias;
  Eigen::Map<Eigen::VectorXd>(out + o.shifted_center, m) = data.jdot_qd - data.task_work;
  capability(model, data, o, rank, out);
  return true;
}

}  // namespace uwarm
