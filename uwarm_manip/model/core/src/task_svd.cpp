// The SVD of an m x n task map A (m <= kMaxTask = 6 rows, n joints), given as its transpose A^T (n x m).
// A Householder QR A^T = Q R reduces it to the m x m triangle R (A = R^T Q^T), and one-sided
// Jacobi (Hestenes) rotates the rows of R^T until they are mutually orthogonal:
// G R^T = S W^T. Then A = G^T S (Q W)^T: the rows of G are A's left singular vectors, Q W its
// right ones, the row norms its singular values. Householder QR is backward stable and
// one-sided Jacobi accurate to round-off relative to each singular value's own scale
// (Demmel & Veselic 1992), so near a singular pose the result degrades with cond(A), not
// cond(A)^2 as an eigen-decomposition of A A^T would.
#include <cmath>

#include "internal.hpp"

namespace uwarm {

namespace {

// Rows count as orthogonal when |b_p . b_q| <= kOrthogonal |b_p| |b_q|.
constexpr double kOrthogonal = 1e-15;
constexpr int kMaxSweeps = 60;

// [B | G], M x 2M, row-major: one-sided Jacobi (Hestenes) rotates pairs of rows until the rows
// of B are mutually orthogonal, and the same rotations applied to G accumulate them (G_out B_in
// = B_out when G_in = I). A warm start (G_in an approximate left-singular basis, B_in already
// rotated by it) only saves sweeps. The squared norms of B's rows are kept between pairs and
// recomputed from the rows after each rotation (the values a fresh computation per pair gives).
template <int M>
using Rows = double[M][2 * M];

template <int M>
double squared_norm(const double* row) {
  double sum = 0.0;
  for (int c = 0; c < M; ++c) sum += row[c] * row[c];
  return sum;
}

// Rotates rows P and Q of [B | G] so that B's rows P and Q become orthogonal, unless they are
// already (then returns false). The angle: cot 2 theta = zeta = d / g with d = |b_q|^2 - |b_p|^2,
// g = 2 b_p . b_q, and t = tan theta = sign(zeta) / (|zeta| + sqrt(1 + zeta^2)) (the smaller
// root) = sign(d) g / e with e = |d| + sqrt(d^2 + g^2); cos theta = 1 / sqrt(1 + t^2) =
// e / sqrt(e^2 + g^2), sin theta = t cos theta. This form has one division and two square
// roots in its chain of dependent operations (the zeta form: three and two); the zeta form
// (t = 0 when zeta^2 overflows) is kept for squared norms beyond ~1e150, where d^2 overflows.
template <int M, int P, int Q>
bool rotate_pair(Rows<M>& rows, double* norm2) {
  const double alpha = norm2[P], beta = norm2[Q];
  double gamma = 0.0;
  for (int c = 0; c < M; ++c) gamma += rows[P][c] * rows[Q][c];
  if (!(gamma * gamma > kOrthogonal * kOrthogonal * alpha * beta)) return false;
  const double d = beta - alpha, g = 2.0 * gamma;
  const double e = std::abs(d) + std::sqrt(d * d + g * g);
  const double h2 = e * e + g * g;
  double cosine, sine;
  if (std::isfinite(h2)) {
    const double scale = 1.0 / std::sqrt(h2);
    cosine = e * scale;
    sine = std::copysign(scale, d) * g;
  } else {
    const double zeta = d / g;
    const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1.0 + zeta * zeta));
    cosine = 1.0 / std::sqrt(1.0 + t * t);
    sine = cosine * t;
  }
  for (int c = 0; c < 2 * M; ++c) {
    const double bp = rows[P][c], bq = rows[Q][c];
    rows[P][c] = cosine * bp - sine * bq;
    rows[Q][c] = sine * bp + cosine * bq;
  }
  norm2[P] = squared_norm<M>(rows[P]);
  norm2[Q] = squared_norm<M>(rows[Q]);
  return true;
}

// One cyclic sweep: every pair (P, Q), P < Q < M, in row order ((0, 1), (0, 2), ..., (M-2,
// M-1)), each rotated as rotate_pair says; true if any was.
template <int M, int P = 0, int Q = 1>
bool sweep_pairs(Rows<M>& rows, double* norm2) {
  if constexpr (M < 2) {
    return false;
  } else {
    const bool rotated = rotate_pair<M, P, Q>(rows, norm2);
    if constexpr (Q + 1 < M) {
      return sweep_pairs<M, P, Q + 1>(rows, norm2) || rotated;
    } else if constexpr (P + 2 < M) {
      return sweep_pairs<M, P + 1, P + 2>(rows, norm2) || rotated;
    } else {
      return rotated;
    }
  }
}

// Cyclic sweeps until one rotates nothing, for K independent sets of rows at once: each set
// gets exactly the rotations it would get alone, and the sets' chains of dependent divisions
// and square roots overlap.
template <int M, int K = 1>
void orthogonalize_rows(Rows<M>* sets) {
  static_assert(M >= 1 && M <= kMaxTask, "task maps have 1 to kMaxTask rows");
  double norm2[K][M];
  bool active[K];
  for (int s = 0; s < K; ++s) {
    for (int r = 0; r < M; ++r) norm2[s][r] = squared_norm<M>(sets[s][r]);
    active[s] = true;
  }
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool any = false;
    for (int s = 0; s < K; ++s) {
      if (!active[s]) continue;
      const bool rotated = sweep_pairs<M>(sets[s], norm2[s]);
      active[s] = rotated;
      any = any || rotated;
    }
    if (!any) break;
  }
}

// The indices 0..count-1 ordered by descending `key`, ties in index order (insertion sort:
// count <= 6).
inline void order_descending(const double* key, int count, int* order) {
  for (int k = 0; k < count; ++k) {
    int slot = k;
    for (; slot > 0 && key[order[slot - 1]] < key[k]; --slot) order[slot] = order[slot - 1];
    order[slot] = k;
  }
}

// The singular values (norms of B's rows, descending) and left singular vectors (rows of G) of
// orthogonalized [B | G] into `out`; the ordering in `order`, the norms in `norms`.
template <int M>
void sorted_left(const Rows<M>& rows, int m, Data::TaskSvd& out, double* norms, int* order) {
  for (int r = 0; r < M; ++r) norms[r] = std::sqrt(squared_norm<M>(rows[r]));
  order_descending(norms, M, order);
  out.left.template topLeftCorner<M, M>().setZero();
  for (int k = 0; k < M; ++k) {
    out.singular[k] = norms[order[k]];
    for (int c = 0; c < m; ++c) out.left(c, k) = rows[order[k]][M + c];
  }
}

// The first half of a tall map's SVD: the QR of map_t in place (reflector factors in `tau`)
// and [G R^T | G] in `rows`, G the start basis (out.left's rows with `warm`, else I).
template <int N, int M>
void start_tall(Data::MatNM& map_t, const Data::TaskSvd& out, bool warm, Rows<M>& rows,
                double* tau) {
  const int n = joints<N>(static_cast<int>(map_t.rows()));
  double* work = map_t.data();             // column-major, leading dimension n: QR in place
  householder_qr<N, M>(work, n, tau);
  for (int j = 0; j < M; ++j) {
    for (int c = 0; c < M; ++c) rows[j][M + c] = warm ? out.left(c, j) : double(c == j);
  }
  for (int j = 0; j < M; ++j) {
    for (int i = 0; i < M; ++i) {          // (G R^T)(j, i) = sum_k G(j, k) R(i, k), k >= i
      double sum = 0.0;
      for (int k = i; k < M; ++k) sum += rows[j][M + k] * work[k * n + i];
      rows[j][i] = sum;
    }
  }
}

// The second half, from the orthogonalized rows: singular values, left singular vectors and,
// with `right`, the right ones Q W.
template <int N, int M>
void finish_tall(const Data::MatNM& map_t, const Rows<M>& rows, const double* tau,
                 Data::TaskSvd& out, bool right) {
  double norms[M];
  int order[M];
  sorted_left<M>(rows, M, out, norms, order);
  if (!right) return;
  const int n = joints<N>(static_cast<int>(map_t.rows()));
  const double* work = map_t.data();
  out.right.setZero(n, M);
  for (int k = 0; k < M; ++k) {
    const int r = order[k];
    if (norms[r] > 0.0) {
      for (int i = 0; i < M; ++i) out.right(i, k) = rows[r][i] / norms[r];
    }
  }
  // Q W: the reflectors applied, last first, to [W; 0], all columns in one pass down the rows.
  for (int k = M - 1; k >= 0; --k) {
    if (tau[k] == 0.0) continue;
    const double* v = work + k * n;
    double dot[M];
    for (int j = 0; j < M; ++j) dot[j] = out.right(k, j);
    for (int i = k + 1; i < n; ++i) {
      for (int j = 0; j < M; ++j) dot[j] += v[i] * out.right(i, j);
    }
    for (int j = 0; j < M; ++j) {
      dot[j] *= tau[k];
      out.right(k, j) -= dot[j];
    }
    for (int i = k + 1; i < n; ++i) {
      for (int j = 0; j < M; ++j) out.right(i, j) -= dot[j] * v[i];
    }
  }
}

template <int N, int M>
void svd_of_tall(Data::MatNM& map_t, Data::TaskSvd& out, bool right, bool warm) {
  Rows<M> rows;
  double tau[M];
  start_tall<N, M>(map_t, out, warm, rows, tau);
  orthogonalize_rows<M>(&rows);
  finish_tall<N, M>(map_t, rows, tau, out, right);
}

// Two tall maps' SVDs (left vectors only) with their Jacobi sweeps in lockstep.
template <int N, int M>
void two_svds_of_tall(Data::MatNM& map_a, Data::TaskSvd& out_a, Data::MatNM& map_b,
                      Data::TaskSvd& out_b, bool warm) {
  Rows<M> rows[2];
  double tau[2][M];
  start_tall<N, M>(map_a, out_a, warm, rows[0], tau[0]);
  start_tall<N, M>(map_b, out_b, warm, rows[1], tau[1]);
  orthogonalize_rows<M, 2>(rows);
  finish_tall<N, M>(map_a, rows[0], tau[0], out_a, false);
  finish_tall<N, M>(map_b, rows[1], tau[1], out_b, false);
}

// Fewer joints than task rows (n < m <= 6): one-sided Jacobi straight on the m rows of A (n
// long, zero-padded to m).
template <int M>
void svd_of_wide(const Data::MatNM& map_t, Data::TaskSvd& out, bool right) {
  const int n = static_cast<int>(map_t.rows());
  Rows<M> rows;                            // [A | I]
  for (int r = 0; r < M; ++r) {
    for (int j = 0; j < M; ++j) rows[r][j] = j < n ? map_t(j, r) : 0.0;
    for (int c = 0; c < M; ++c) rows[r][M + c] = double(r == c);
  }
  orthogonalize_rows<M>(&rows);
  double norms[M];
  int order[M];
  sorted_left<M>(rows, M, out, norms, order);
  if (!right) return;
  out.right.setZero(n, M);
  for (int k = 0; k < M; ++k) {
    const int r = order[k];
    if (norms[r] > 0.0) {
      for (int j = 0; j < n; ++j) out.right(j, k) = rows[r][j] / norms[r];
    }
  }
}

// The products of a full-row-rank J (m x n, n >= m) from the QR of J^T = Q R when R shows
// that J is far from singular (see full_rank_jacobian in internal.hpp).
template <int N, int M>
bool full_rank_products(Data& data, double& measure) {
  const int n = joints<N>(static_cast<int>(data.jac.cols()));
  data.map = data.jac.transpose();
  double* work = data.map.data();
  double tau[M];
  householder_qr<N, M>(work, n, tau);
  const auto r = [&](int i, int k) { return work[k * n + i]; };   // R, upper triangle
  double inverse[M][M] = {};               // R^-1, upper triangle, by back substitution
  double norm2 = 0.0, inverse_norm2 = 0.0;
  for (int k = M - 1; k >= 0; --k) {
    if (!(r(k, k) != 0.0)) return false;
    inverse[k][k] = 1.0 / r(k, k);
    for (int i = k - 1; i >= 0; --i) {
      double sum = 0.0;
      for (int j = i + 1; j <= k; ++j) sum += r(i, j) * inverse[j][k];
      inverse[i][k] = -sum / r(i, i);
    }
    for (int i = 0; i <= k; ++i) {
      norm2 += r(i, k) * r(i, k);
      inverse_norm2 += inverse[i][k] * inverse[i][k];
    }
  }
  if (!(norm2 * inverse_norm2 < kSureFullRank * kSureFullRank)) return false;
  measure = 1.0;
  for (int k = 0; k < M; ++k) measure *= r(k, k);
  measure = std::abs(measure);
  // J^+ = J^T (J J^T)^-1 = Q R^-T: J^+ Jdot qd = Q [R^-T Jdot qd; 0], the reflectors applied
  // last first.
  double* x = data.pinv_jdot.data();
  for (int i = 0; i < n; ++i) x[i] = 0.0;
  for (int i = 0; i < M; ++i) {
    for (int k = 0; k <= i; ++k) x[i] += inverse[k][i] * data.jdot_qd[k];
  }
  apply_reflectors(work, tau, M, n, x);
  return true;
}

}  // namespace

bool full_rank_jacobian(Data& data, double& measure) {
  const int n = static_cast<int>(data.jac.cols()), m = static_cast<int>(data.jac.rows());
  if (n < m) return false;
  return with_sizes(n, m, [&](auto fixed, auto rows) {
    return full_rank_products<decltype(fixed)::value, decltype(rows)::value>(data, measure);
  });
}

void task_svd(Data::MatNM& map_t, Data::TaskSvd& out, bool right, bool warm) {
  const int n = static_cast<int>(map_t.rows()), m = static_cast<int>(map_t.cols());
  if (n < m) {
    return with_sizes(0, m, [&](auto, auto rows) {
      svd_of_wide<decltype(rows)::value>(map_t, out, right);
    });
  }
  return with_sizes(n, m, [&](auto fixed, auto rows) {
    svd_of_tall<decltype(fixed)::value, decltype(rows)::value>(map_t, out, right, warm);
  });
}

void two_task_svds(Data::MatNM& map_a, Data::TaskSvd& out_a, Data::MatNM& map_b,
                   Data::TaskSvd& out_b, bool warm) {
  const int n = static_cast<int>(map_a.rows()), m = static_cast<int>(map_a.cols());
  if (n < m) {
    task_svd(map_a, out_a, false, warm);
    task_svd(map_b, out_b, false, warm);
    return;
  }
  return with_sizes(n, m, [&](auto fixed, auto rows) {
    two_svds_of_tall<decltype(fixed)::value, decltype(rows)::value>(map_a, out_a, map_b, out_b,
                                                                    warm);
  });
}

}  // namespace uwarm
