// The exact acceleration capability of one medium (docs/model.md, "Capability"): the torque box
// |tau_i| <= tau_max_i mapped through the dynamics is the zonotope
//     Z = c + sum_i [-1, 1] g_i,   c = Jdot qd - J M^-1 h,   g_i = tau_max_i (J M^-1)[:, i],
// with support function h_Z(u) = u.c + sum_i |u.g_i|. In m task rows its facets are spanned by
// m - 1 linearly independent generators: normal u orthogonal to them (both signs), offset
// b = +-u.c + sum_j |u.g_j|. The normals come from generator pairs' cross products (m = 3),
// single generators' perpendiculars (m = 2), the two ends (m = 1), or the null space of each
// (m - 1)-subset (m >= 4, from its QR), never from the polytope itself.
//
// With angular rows in the task (docs/model.md, "Orientation rows") the figures are slices:
// the ball about zero inside Z at zero angular acceleration has radius min_k b_k / |L u_k| over
// the facets with L u_k != 0 (L keeps the linear components), and likewise over the angular
// rows at zero linear acceleration. For a translational task the first is the radius of the
// largest ball about zero inside Z itself.
#include <cmath>
#include <limits>

#include "internal.hpp"

namespace uwarm {

namespace {

// Generators count as parallel (or zero) when |g_i x g_j| <= this x |g_i| |g_j| (and m - 1 of
// them as dependent when the volume they span is below this x the product of their lengths):
// no facet.
constexpr double kParallel = 1e-12;
// A facet normal u counts as orthogonal to the linear (angular) rows when |L u| <= this x |u|:
// it does not bound the slice (the slice is empty if its offset is negative).
constexpr double kAcross = 1e-12;
// Below this tool speed (m/s) or turning rate (rad/s) the braking direction is undefined.
constexpr double kStill = 1e-9;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// h_Z(u) and h_Z(-u) of a unit facet normal u: sum |u.g_i| -+ u.c; the smaller of the two.
template <int M>
double facet_support(const Eigen::Matrix<double, M, kMaxDof>& g, int n,
                     const Eigen::Matrix<double, M, 1>& c, const Eigen::Matrix<double, M, 1>& u) {
  double spread = 0.0;
  for (int i = 0; i < n; ++i) spread += std::abs(u.dot(g.col(i)));
  return spread - std::abs(u.dot(c));
}

// The radius of the ball about zero in one slice (linear or angular rows), gathered facet by
// facet: `value` = min(b_+, b_-) of a facet with normal u (any length, |u|^2 = `length2`),
// `along2` = |L u|^2 its squared component in the slice's rows.
struct Slice {
  double radius = std::numeric_limits<double>::infinity();
  bool empty = false;          // a facet across the slice cuts zero off it: no slice at all
  void add(double value, double along2, double length2) {
    if (along2 > kAcross * kAcross * length2) {
      radius = std::min(radius, value / std::sqrt(along2));
    } else if (value < 0.0) {
      empty = true;
    }
  }
  // The figure: none without such rows (NaN), <= 0 for a flat zonotope or an empty slice,
  // 0 where no facet bounded it (never infinite).
  double figure(bool has_rows, bool flat) const {
    if (!has_rows) return kNaN;
    double value = std::isfinite(radius) ? radius : 0.0;
    return flat || empty ? std::min(value, 0.0) : value;
  }
};

// Which task rows are angular (rx, ry, rz), their count.
template <int M>
int angular_rows(const Model& model, bool* angular) {
  int count = 0;
  for (int r = 0; r < M; ++r) {
    angular[r] = model.spec().task_rows[r] >= 3;
    count += angular[r] ? 1 : 0;
  }
  return count;
}

// Both slices' share of one facet of normal u (|u|^2 = length2, value = min(b_+, b_-)).
template <int M>
void add_to_slices(const Eigen::Matrix<double, M, 1>& u, double value, double length2,
                   const bool* angular, Slice& linear, Slice& turning) {
  double linear2 = 0.0, angular2 = 0.0;
  for (int r = 0; r < M; ++r) (angular[r] ? angular2 : linear2) += u[r] * u[r];
  linear.add(value, linear2, length2);
  turning.add(value, angular2, length2);
}

// The facets of the zonotope in M >= 4 rows from every (M - 1)-subset S of the generators:
// the unit normal u spanning the orthogonal complement of g_S (the last column of the Q of
// g_S's Householder QR, the generalised cross product's direction), |det R| the volume g_S spans. Each
// subset adds 2^M |det R| sum_{k > max S} |u.g_k| (= |det g_{S+k}|) to the volume, once per
// M-subset; independent subsets give the facets' values sum_j |u.g_j| - |u.c|.
template <int M>
void subset_facets(const Eigen::Matrix<double, M, kMaxDof>& g, int n,
                   const Eigen::Matrix<double, M, 1>& c, const bool* angular, double& full,
                   Slice& linear, Slice& turning, double& volume) {
  using Vec = Eigen::Matrix<double, M, 1>;
  constexpr int kSize = M - 1;
  if (n < kSize) return;
  double length[kMaxDof];
  for (int i = 0; i < n; ++i) length[i] = g.col(i).norm();
  int subset[kSize];
  for (int s = 0; s < kSize; ++s) subset[s] = s;
  while (true) {
    double span[M * kSize];                // g_S, column-major M x (M - 1): its QR in place
    double tau[kSize];
    double scale = 1.0;
    for (int s = 0; s < kSize; ++s) {
      for (int r = 0; r < M; ++r) span[s * M + r] = g(r, subset[s]);
      scale *= length[subset[s]];
    }
    householder_qr<M, kSize>(span, M, tau);
    double det = 1.0;
    for (int s = 0; s < kSize; ++s) det *= std::abs(span[s * M + s]);
    // u = Q e_M = H_0 ... H_{M-2} e_M, the reflectors applied last first.
    Vec u = Vec::Zero();
    u[M - 1] = 1.0;
    apply_reflectors(span, tau, kSize, M, u.data());
    double spread = 0.0, beyond = 0.0;
    for (int k = 0; k < n; ++k) {
      const double dot = std::abs(u.dot(g.col(k)));
      spread += dot;
      if (k > subset[kSize - 1]) beyond += dot;
    }
    volume += det * beyond;
    if (det > 0.0 && det > kParallel * scale) {
      const double value = spread - std::abs(u.dot(c));
      full = std::min(full, value);
      add_to_slices<M>(u, value, 1.0, angular, linear, turning);
    }
    // The next subset in lexicographic order.
    int s = kSize - 1;
    while (s >= 0 && subset[s] == n - kSize + s) --s;
    if (s < 0) break;
    ++subset[s];
    for (int t = s + 1; t < kSize; ++t) subset[t] = subset[t - 1] + 1;
  }
  volume *= std::ldexp(1.0, M);
}

// h_Z(u) for u = -P v / |P v|, P keeping the rows where `angular` equals `turning`: the largest
// acceleration against the tool's velocity (linear) or turning rate (angular), the other rows
// free. NaN without such rows or below kStill.
template <int M>
double braking(const Eigen::Matrix<double, M, kMaxDof>& g, int n,
               const Eigen::Matrix<double, M, 1>& c, const Eigen::Matrix<double, M, 1>& velocity,
               const bool* angular, bool turning, bool has_rows) {
  using Vec = Eigen::Matrix<double, M, 1>;
  if (!has_rows) return kNaN;
  Vec v = velocity;
  for (int r = 0; r < M; ++r) {
    if (angular[r] != turning) v[r] = 0.0;
  }
  const double speed = v.norm();
  if (speed < kStill) return kNaN;
  const Vec u = -v / speed;
  double spread = 0.0;
  for (int i = 0; i < n; ++i) spread += std::abs(u.dot(g.col(i)));
  return u.dot(c) + spread;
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
  bool angular[M];
  const int turning_rows = angular_rows<M>(model, angular);
  const bool translational = turning_rows == 0;
  // The smallest support value over Z's unit facet normals, the slices' radii, and the volume
  // 2^m sum |det(g_S)|.
  double guaranteed = std::numeric_limits<double>::infinity();
  Slice linear, turning;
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
          const double value = total - std::abs(normal.dot(c));
          guaranteed = std::min(guaranteed, value / std::sqrt(length2));
          if (!translational) add_to_slices<3>(normal, value, length2, angular, linear, turning);
        }
      }
    }
    volume *= 8.0;
  } else if constexpr (M == 2) {
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) volume += std::abs(g(0, i) * g(1, j) - g(1, i) * g(0, j));
      const double length = g.col(i).norm();
      if (length > 0.0) {
        const Vec u = Vec(-g(1, i), g(0, i)) / length;
        const double value = facet_support<2>(g, n, c, u);
        guaranteed = std::min(guaranteed, value);
        if (!translational) add_to_slices<2>(u, value, 1.0, angular, linear, turning);
      }
    }
    volume *= 4.0;
  } else if constexpr (M == 1) {
    guaranteed = facet_support<1>(g, n, c, Vec::Ones());
    if (!translational) add_to_slices<1>(Vec::Ones(), guaranteed, 1.0, angular, linear, turning);
    for (int i = 0; i < n; ++i) volume += 2.0 * std::abs(g(0, i));
  } else {
    subset_facets<M>(g, n, c, angular, guaranteed, linear, turning, volume);
  }
  // A zonotope flatter than the task space (J of lower rank, or no facet to test) holds no
  // ball: its guaranteed accelerations are at most 0 and its volume 0 (never NaN).
  const bool flat = rank < M;
  if (translational) {
    if (!std::isfinite(guaranteed)) guaranteed = 0.0;
    out[o.capability.guaranteed_acceleration] = flat ? std::min(guaranteed, 0.0) : guaranteed;
  } else {
    out[o.capability.guaranteed_acceleration] = linear.figure(turning_rows < M, flat);
  }
  out[o.capability.guaranteed_angular_acceleration] = turning.figure(turning_rows > 0, flat);
  out[o.capability.volume] = flat ? 0.0 : volume;
  const Vec v = data.tool_velocity.template head<M>();
  out[o.capability.max_deceleration] =
      braking<M>(g, n, c, v, angular, false, turning_rows < M);
  out[o.capability.max_angular_deceleration] =
      braking<M>(g, n, c, v, angular, true, turning_rows > 0);
}

}  // namespace

void capability(const Model& model, Data& data, const MediumOffsets& o, int rank,
                double* out) {
  with_sizes(model.dof(), model.task_dim(), [&](auto fixed, auto rows) {
    zonotope<decltype(fixed)::value, decltype(rows)::value>(model, data, o, rank, out);
  });
}

}  // namespace uwarm
