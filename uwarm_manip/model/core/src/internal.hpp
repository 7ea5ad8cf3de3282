// Declarations shared by the core's translation units (not part of the public API).
#pragma once

#include <cmath>
#include <type_traits>

#include "uwarm_manip/core.hpp"

namespace uwarm {

// The kernels of the per-medium work (Cholesky, the task maps' SVDs, the zonotope) are
// templates on the joint count N and the task rows M (1 to kMaxTask). For the common sizes
// (3 to 7 joints with a 3-row task, 6 or 7 joints with a 6-row task) N = n is a compile-time
// constant and their loops over joints have fixed lengths (unrolled, without the branches of
// short variable loops); N = 0 runs the same code with the count known at run time.
// `joints<N>(n)` is the count either way; `with_sizes` calls
// body(std::integral_constant<int, N>(), std::integral_constant<int, M>()) for (n, m).
template <int N>
constexpr int joints(int n) {
  return N > 0 ? N : n;
}

template <int N>
using Fixed = std::integral_constant<int, N>;

template <typename Body>
decltype(auto) with_sizes(int n, int m, Body&& body) {
  switch (m) {
    case 1: return body(Fixed<0>(), Fixed<1>());
    case 2: return body(Fixed<0>(), Fixed<2>());
    case 3:
      switch (n) {
        case 3: return body(Fixed<3>(), Fixed<3>());
        case 4: return body(Fixed<4>(), Fixed<3>());
        case 5: return body(Fixed<5>(), Fixed<3>());
        case 6: return body(Fixed<6>(), Fixed<3>());
        case 7: return body(Fixed<7>(), Fixed<3>());
        default: return body(Fixed<0>(), Fixed<3>());
      }
    case 4: return body(Fixed<0>(), Fixed<4>());
    case 5: return body(Fixed<0>(), Fixed<5>());
    default:
      switch (n) {
        case 6: return body(Fixed<6>(), Fixed<6>());
        case 7: return body(Fixed<7>(), Fixed<6>());
        default: return body(Fixed<0>(), Fixed<6>());
      }
  }
}

// Joint-indexed vectors and matrices of compile-time size N (N = 0: dynamic, at most kMaxDof).
template <int N>
using JointVec = Eigen::Matrix<double, N ? N : Eigen::Dynamic, 1, 0, N ? N : kMaxDof, 1>;

// In-place Householder QR of the n x M column-major block `a` (leading dimension n): on return
// the upper triangle holds R, column k below the diagonal the tail of reflector k (its head is
// 1), tau[k] its factor (H_k = I - tau_k v_k v_k^T). Each reflector meets the remaining columns
// in one pass down the rows. N: the joint count if fixed at compile time (internal.hpp).
template <int N, int M>
inline void householder_qr(double* a, int rows, double* tau) {
  const int n = joints<N>(rows);
  for (int k = 0; k < M; ++k) {
    double* column = a + k * n;
    double tail = 0.0;
    for (int i = k + 1; i < n; ++i) tail += column[i] * column[i];
    const double head = column[k];
    if (tail == 0.0) {                    // already triangular in this column
      tau[k] = 0.0;
      continue;
    }
    const double norm = std::sqrt(head * head + tail);
    const double beta = head >= 0.0 ? -norm : norm;
    const double scale = 1.0 / (head - beta);
    for (int i = k + 1; i < n; ++i) column[i] *= scale;
    tau[k] = (beta - head) / beta;
    column[k] = beta;
    double dot[M];                        // H_k applied to the remaining columns j > k
    for (int j = k + 1; j < M; ++j) dot[j] = a[j * n + k];
    for (int i = k + 1; i < n; ++i) {
      for (int j = k + 1; j < M; ++j) dot[j] += column[i] * a[j * n + i];
    }
    for (int j = k + 1; j < M; ++j) {
      dot[j] *= tau[k];
      a[j * n + k] -= dot[j];
    }
    for (int i = k + 1; i < n; ++i) {
      for (int j = k + 1; j < M; ++j) a[j * n + i] -= dot[j] * column[i];
    }
  }
}

// x <- Q x = H_0 ... H_{count-1} x (the reflectors applied last first): the `count` reflectors
// householder_qr left in the column-major block `reflectors` (leading dimension `length`, the
// length of x).
inline void apply_reflectors(const double* reflectors, const double* tau, int count, int length,
                             double* x) {
  for (int k = count - 1; k >= 0; --k) {
    if (tau[k] == 0.0) continue;
    const double* v = reflectors + k * length;
    double dot = x[k];
    for (int i = k + 1; i < length; ++i) dot += v[i] * x[i];
    dot *= tau[k];
    x[k] -= dot;
    for (int i = k + 1; i < length; ++i) x[i] -= dot * v[i];
  }
}

// Gauss-Legendre nodes of the drag quadrature, used only where the integrand is analytic on a
// Bernstein ellipse of parameter >= kFarEllipse around [0, 1]: error ~ kFarEllipse^(-2 nodes)
// = 6^-24 ~ 5e-19 of the integrand's scale.
constexpr int kGaussNodes = 12;
constexpr double kFarEllipse = 6.0;

// Singular values of J below this fraction of the largest count as lost directions: J's rank,
// its pseudo-inverse and the measures (0 at a singular J) follow from them. The SVD resolves
// singular values to ~1e-16 of the largest, so this keeps every pose with cond(J) < 1e10.
constexpr double kRankTolerance = 1e-10;

// Drag wrenches of every cylinder (body frame of its link, about the link origin), added to
// column `column` of the links' wrench matrices: the exact strip integral or the paper's
// closed form. `density` in kg/m^3.
void add_drag_wrenches(const Model& model, Data& data, double density, DragModel drag,
                       int column);

// SVD of the task map A whose transpose is `map_t` (n x m, overwritten: it holds the QR
// factorization afterwards) into `out` (right singular vectors only when `right`). `warm`:
// start from the left singular vectors already in `out` (those of a similar map: fewer Jacobi
// sweeps, the same accuracy).
void task_svd(Data::MatNM& map_t, Data::TaskSvd& out, bool right, bool warm = false);

// task_svd of two maps of the same size (left vectors only), their Jacobi sweeps in lockstep:
// the same results as two calls, in less time (the rotations' chains of divisions and square
// roots overlap).
void two_task_svds(Data::MatNM& map_a, Data::TaskSvd& out_a, Data::MatNM& map_b,
                   Data::TaskSvd& out_b, bool warm);

// J's QR tells that it is far from singular when cond_F(R) = |R|_F |R^-1|_F (an upper bound
// of cond_2(J)) is below this: no singular value is then near the rank tolerance.
constexpr double kSureFullRank = 1e-2 / kRankTolerance;

// For data.jac (m x n) far from singular by that test: true, `measure` = the product of its
// singular values = |det R|, data.pinv_jdot = J^+ data.jdot_qd = Q R^-T Jdot qd (J^T = Q R).
// Else false (J's SVD decides; also for n < m). Uses data.map.
bool full_rank_jacobian(Data& data, double& measure);

// The ellipsoids and the capability zonotope of one medium (0 water, 1 air) from its mass
// matrix data.mass[medium] and bias data.bias, with data.jac (of rank `rank`), data.jdot_qd,
// data.tool_velocity, J's SVD data.svd, J^+ Jdot qd (data.pinv_jdot) and J J^+ Jdot qd
// (data.range_jdot); writes into `out` and leaves M^-1 J^T in data.solved for `capability`.
// Returns false if M is not positive definite.
bool manipulability(const Model& model, Data& data, int medium, int rank, double* out);

// The capability zonotope of one medium: centre the shifted centre already in `out`,
// generators tau_max_i (J M^-1)[:, i] from data.solved; writes generators, the guaranteed
// linear and angular accelerations (slices), volume, the linear and angular max
// decelerations (NaN where the task lacks those rows). With J of rank < m the zonotope is
// flat: volume 0 and guaranteed accelerations <= 0 (round-off of its flat facets must not hold
// a ball).
void capability(const Model& model, Data& data, const MediumOffsets& offsets, int rank,
                double* out);

}  // namespace uwarm
