// The exact acceleration capability of one medium (docs/model.md, "Capability"): the torque box
// |tau_i| <= tau_max_i mapped through the dynamics is the zonotope
//     Z = c + sum_i [-1, 1] g_i,   c = Jdot qd - J M^-1 h,   g_i = tau_max_i (J M^-1)[:, i],
// with support function h_Z(u) = u.c + sum_i |u.g_i|. Its facets come from generator pairs
// (m = 3), single generators (m = 2) or the two ends (m = 1), so everything here is exact.
#include <cmath>
#include <limits>

#include "internal.hpp"

namespace uwarm {

namespace {

// Generators count as parallel (or zero) when |g_i x g_j| <= this x |g_i| |g_j|: no facet.
constexpr double kParallel = 1e-12;
// Below this tool speed (m/s) the braking direction -v/|v| is undefined.
constexpr double kStill = 1e-9;

// h_Z(u) and h_Z(-u) of a unit facet normal u: sum |u.g_i| -+ u.c; the smaller of the two.
template <int M>
double facet_support(const Eigen::Matrix<double, M, kMaxDof>& g, int n,
                     const Eigen::Matrix<double, M, 1>& c, const Eigen::Matrix<double, M, 1>& u) {
  double spread = 0.0;
  for (int i = 0; i < n; ++i) spread += std::abs(u.dot(g.col(i)));
  return spread - std::abs(u.dot(c));
}

// N: the joint count if fixed at compile time (internal.hpp).
template <int N, int M>
void zonotope(const Model& model, Data& data, const MediumOffsets& o, int rank, double* out) {
  using Vec = Eigen::Matrix<double, M, 1>;
  const int n = joints<N>(model.dof());
  const Data::VecN& tau_max = model.effort_limits();
  Eigen::Matrix<double, M, kMaxDof> g;
  for (int i = 0; i < n; ++i) {
    g.col(i) = tau_max[i] * data.solved.row(i).template head<M>().transpose();
    for (int r = 0; r < M; ++r) out[o.capability.generators + i * M + r] = g(r, i);
  }
  const Vec c = Eigen::Map<const Vec>(out + o.shifted.center);
  // The smallest support value over Z's facet normals, and the volume 2^m sum |det(g_S)|.
  double guaranteed = std::numeric_limits<double>::infinity();
  double volume = 0.0;
  if constexpr (M == 3) {
    // Facet normal n_ij = g_i x g_j (unnormalised): h = (sum_k |n_ij.g_k| - |n_ij.c|) / |n_ij|.
    // The triple products d_ijk = n_ij.g_k (i < j < k, once each) make both the spreads, each
    // |d_ijk| counting for the pairs ij, ik and jk, and the volume 8 sum |d_ijk|. In pair
    // order, pair ij has all its terms once its own triples are in: the others came from pairs
    // ik (k < j) and ki (k < i), both earlier.
    double squared[kMaxDof];
    double spread[kMaxDof][kMaxDof];
    for (int i = 0; i < n; ++i) {
      squared[i] = g.col(i).squaredNorm();
      for (int j = i + 1; j < n; ++j) spread[i][j] = 0.0;
    }
    for (int i = 0; i < n; ++i) {
      const Vec3 gi = g.col(i);
      for (int j = i + 1; j < n; ++j) {
        const Vec3 normal = gi.cross(g.col(j));
        double own = 0.0;
        for (int k = j + 1; k < n; ++k) {
          const double dot = std::abs(normal.dot(g.col(k)));
          own += dot;
          spread[i][k] += dot;
          spread[j][k] += dot;
        }
        volume += own;
        const double total = spread[i][j] + own;
        const double length2 = normal.squaredNorm();
        if (length2 > 0.0 && length2 > kParallel * kParallel * squared[i] * squared[j]) {
          guaranteed = std::min(guaranteed,
                                (total - std::abs(normal.dot(c))) / std::sqrt(length2));
        }
      }
    }
    volume *= 8.0;
  } else if constexpr (M == 2) {
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) volume += std::abs(g(0, i) * g(1, j) - g(1, i) * g(0, j));
      const double length = g.col(i).norm();
      if (length > 0.0) {
        guaranteed = std::min(guaranteed,
                              facet_support<2>(g, n, c, Vec(-g(1, i), g(0, i)) / length));
      }
    }
    volume *= 4.0;
  } else {
    guaranteed = facet_support<1>(g, n, c, Vec::Ones());
    for (int i = 0; i < n; ++i) volume += 2.0 * std::abs(g(0, i));
  }
  // A zonotope flatter than the task space (J of lower rank, or no facet to test) holds no
  // ball: its guaranteed acceleration is at most 0 and its volume 0 (never NaN).
  if (!std::isfinite(guaranteed)) guaranteed = 0.0;
  const bool flat = rank < M;
  out[o.capability.guaranteed_acceleration] = flat ? std::min(guaranteed, 0.0) : guaranteed;
  out[o.capability.volume] = flat ? 0.0 : volume;
  const Vec v = data.tool_velocity.template head<M>();
  const double speed = v.norm();
  if (speed < kStill) {
    out[o.capability.max_deceleration] = std::numeric_limits<double>::quiet_NaN();
  } else {
    const Vec u = -v / speed;
    double spread = 0.0;
    for (int i = 0; i < n; ++i) spread += std::abs(u.dot(g.col(i)));
    out[o.capability.max_deceleration] = u.dot(c) + spread;
  }
}

}  // namespace

void capability(const Model& model, Data& data, const MediumOffsets& o, int rank,
                double* out) {
  switch (model.task_dim()) {
    case 1: return zonotope<0, 1>(model, data, o, rank, out);
    case 2: return zonotope<0, 2>(model, data, o, rank, out);
    default:
      return with_joint_count(model.dof(), kMaxTask, [&](auto fixed) {
        zonotope<decltype(fixed)::value, 3>(model, data, o, rank, out);
      });
  }
}

}  // namespace uwarm
