// Dynamic manipulability ellipsoids of one medium (docs/model.md, "Measures"): inertia-only
// J M^-1 diag(tau_max), scaled (Yoshikawa: torque margins left after the bias) and shifted
// (Chiacchio: centred at Jdot qd - J M^-1 h). Semi-axes and axes come from an SVD of the m x n
// map itself (accuracy degrading with cond(J), not cond(J)^2), via a Cholesky solve with M.
// Templates on the joint count N and the task rows M (internal.hpp, "with_sizes").
#include <cmath>

#include "internal.hpp"

namespace uwarm {

namespace {

template <int N>
using JointMat = Eigen::Matrix<double, N ? N : Eigen::Dynamic, N ? N : Eigen::Dynamic, 0,
                               N ? N : kMaxDof, N ? N : kMaxDof>;
template <int M>
using TaskVec = Eigen::Matrix<double, M, 1>;

// The transpose of A = J M^-1 diag(scale) into `map`: data.solved's rows scaled.
template <int N, int M>
void fill_map(const Data::MatNM& solved, const JointVec<N>& scale, Data::MatNM& map) {
  const int n = joints<N>(static_cast<int>(scale.size()));
  for (int c = 0; c < M; ++c) {
    for (int i = 0; i < n; ++i) map(i, c) = scale[i] * solved(i, c);
  }
}

// Semi-axes, measure and axes of the ellipsoid {A u : |u| <= 1} from the SVD of A in `basis`.
// Directions beyond the Jacobian's rank get semi-axis 0. Axes are rows (unit vectors), each
// with its largest-magnitude component positive.
template <int M>
double ellipsoid_shape(const Data::TaskSvd& basis, int rank, const EllipsoidOffsets& o,
                       double* out) {
  double measure = 1.0;
  for (int r = 0; r < M; ++r) {
    const double semi = r < rank ? basis.singular[r] : 0.0;
    out[o.semi_axes + r] = semi;
    measure *= semi;
    const TaskVec<M> axis = basis.left.col(r).template head<M>();
    const double flip = axis.maxCoeff() < -axis.minCoeff() ? -1.0 : 1.0;
    for (int c = 0; c < M; ++c) out[o.axes + r * M + c] = flip * axis[c];
  }
  return measure;
}

// The Cholesky factor L (lower, L L^T = a) of the symmetric positive-definite n x n `a`, stored
// transposed in the upper triangle of `u` (u(k, i) = L(i, k): every inner loop below runs down
// a column), with the reciprocals of its diagonal in `inverse`; false if `a` is not positive
// definite.
template <int N>
bool cholesky(const Data::MatN& a, Data::MatN& u, Data::VecN& inverse) {
  const int n = joints<N>(static_cast<int>(a.rows()));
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
template <int N, int M>
void cholesky_solve(const Data::MatN& u, const Data::VecN& inverse, Data::MatNM& b) {
  const int n = joints<N>(static_cast<int>(b.rows()));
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

template <int N, int M>
bool medium_ellipsoids(const Model& model, Data& data, int medium, int rank, double* out) {
  using Vec = JointVec<N>;
  using Map = Eigen::Map<Vec>;
  using Task = Eigen::Map<TaskVec<M>>;
  const MediumOffsets& o = model.offsets().media[medium];
  const int n = joints<N>(model.dof());
  if (!cholesky<N>(data.mass[medium], data.factor, data.inverse_pivots)) return false;
  data.solved = data.jac.transpose();
  cholesky_solve<N, M>(data.factor, data.inverse_pivots, data.solved);   // M^-1 J^T (n x m)
  const Vec tau_max = model.effort_limits();

  // The scaled ellipsoid's torques: the margins left after the bias h_s = h - M J^+ Jdot qd.
  const Eigen::Map<const JointMat<N>> mass(data.mass[medium].data(), n, n);
  const Vec pinv_jdot = data.pinv_jdot;
  const Vec scaled_bias = Vec(data.bias) - mass.lazyProduct(pinv_jdot);
  const Vec margin = tau_max - scaled_bias.cwiseAbs();
  const bool saturated = (margin.array() <= 0.0).any();

  // The SVDs of the inertia-only map (the full torque box; also the shifted ellipsoid's shape)
  // and the scaled one, together. Water's start from I; air's from water's (the media differ
  // by the added mass only).
  fill_map<N, M>(data.solved, tau_max, data.map);
  fill_map<N, M>(data.solved, Vec(margin.cwiseMax(0.0)), data.scaled_map);
  Data::TaskSvd& full = data.ellipsoid_svd[0];
  Data::TaskSvd& scaled = data.ellipsoid_svd[1];
  two_task_svds(data.map, full, data.scaled_map, scaled, medium == 1);

  out[o.inertia_only.measure] = ellipsoid_shape<M>(full, rank, o.inertia_only, out);
  out[o.inertia_only.saturated] = 0.0;
  Map(out + o.inertia_only.torque_margin, n) = tau_max;
  Task(out + o.inertia_only.center).setZero();

  Map(out + o.scaled.torque_margin, n) = margin;
  const double measure = ellipsoid_shape<M>(scaled, rank, o.scaled, out);
  out[o.scaled.measure] = saturated ? 0.0 : measure;
  if (saturated) {
    for (int r = 0; r < M; ++r) out[o.scaled.semi_axes + r] = 0.0;
  }
  out[o.scaled.saturated] = saturated ? 1.0 : 0.0;
  const TaskVec<M> jdot_qd = data.jdot_qd;
  Task(out + o.scaled.center) = jdot_qd - TaskVec<M>(data.range_jdot);

  // Shifted centre Jdot qd - J M^-1 h (also the capability zonotope's centre).
  const Eigen::Map<const Eigen::Matrix<double, Vec::RowsAtCompileTime, M, 0,
                                       Vec::MaxRowsAtCompileTime, M>>
      solved(data.solved.data(), n, M);
  Task(out + o.shifted.center) = jdot_qd - solved.transpose().lazyProduct(Vec(data.bias));
  return true;
}

}  // namespace

bool manipulability(const Model& model, Data& data, int medium, int rank, double* out) {
  return with_sizes(model.dof(), model.task_dim(), [&](auto fixed, auto rows) {
    return medium_ellipsoids<decltype(fixed)::value, decltype(rows)::value>(model, data, medium,
                                                                            rank, out);
  });
}

}  // namespace uwarm
