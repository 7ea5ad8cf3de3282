// The SVD of an m x n task map A (m <= 3 rows, n joints), given as its transpose A^T (n x m).
// A Householder QR A^T = Q R reduces it to the m x m triangle R (A = R^T Q^T), and one-sided
// Jacobi (Hestenes) rotates the rows of R^T until they are mutually orthogonal:
// G R^T = S W^T. Then A = G^T S (Q W)^T: the rows of G are A's left singular vectors, Q W its
// right ones, the row norms its singular values. Householder QR is backward stable and
// one-sided Jacobi accurate to round-off relative to each singular value's own scale
// (Demmel & Veselic 1992), so near a singular pose the result degrades with cond(A), not
// cond(A)^2 as an eigen-decomposition of A A^T would.
#include <algorithm>
#include <cmath>

#include "internal.hpp"

namespace uwarm {

namespace {

// Rows count as orthogonal when |b_p . b_q| <= kOrthogonal |b_p| |b_q|.
constexpr double kOrthogonal = 1e-15;
constexpr int kMaxSweeps = 60;

// In-place Householder QR of the n x M column-major block `a` (leading dimension n): on return
// the upper triangle holds R, column k below the diagonal the tail of reflector k (its head is
// 1), tau[k] its factor (H_k = I - tau_k v_k v_k^T).
template <int M>
void householder_qr(double* a, int n, double* tau) {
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
    for (int j = k + 1; j < M; ++j) {    // H_k applied to the remaining columns
      double* other = a + j * n;
      double dot = other[k];
      for (int i = k + 1; i < n; ++i) dot += column[i] * other[i];
      dot *= tau[k];
      other[k] -= dot;
      for (int i = k + 1; i < n; ++i) other[i] -= dot * column[i];
    }
  }
}

// One-sided Jacobi on the M rows of `b` (M x M, row r = b.row(r)); accumulates the rotations
// into `g` so that g_out * b_in = b_out when g_in = I. A warm start (g_in an approximate
// left-singular basis, b_in already rotated by it) only saves sweeps.
template <int M>
void orthogonalize_rows(Eigen::Matrix<double, M, M>& b, Eigen::Matrix<double, M, M>& g) {
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < M; ++p) {
      for (int q = p + 1; q < M; ++q) {
        const double alpha = b.row(p).squaredNorm(), beta = b.row(q).squaredNorm();
        const double gamma = b.row(p).dot(b.row(q));
        if (!(gamma * gamma > kOrthogonal * kOrthogonal * alpha * beta)) continue;
        rotated = true;
        const double zeta = (beta - alpha) / (2.0 * gamma);
        const double t = std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1.0 + zeta * zeta));
        const double c = 1.0 / std::sqrt(1.0 + t * t), s = c * t;
        const Eigen::Matrix<double, 1, M> bp = b.row(p), gp = g.row(p);
        b.row(p) = c * bp - s * b.row(q);
        b.row(q) = s * bp + c * b.row(q);
        g.row(p) = c * gp - s * g.row(q);
        g.row(q) = s * gp + c * g.row(q);
      }
    }
    if (!rotated) break;
  }
}

template <int M>
void svd_of_tall(const Data::MatNM& map_t, Data::TaskSvd& out, bool right, bool warm) {
  const int n = static_cast<int>(map_t.rows());
  double work[kMaxDof * M];
  for (int j = 0; j < M; ++j) {
    for (int i = 0; i < n; ++i) work[j * n + i] = map_t(i, j);
  }
  double tau[M];
  householder_qr<M>(work, n, tau);
  Eigen::Matrix<double, M, M> rows = Eigen::Matrix<double, M, M>::Zero();   // R^T
  for (int j = 0; j < M; ++j) {
    for (int i = 0; i <= j; ++i) rows(j, i) = work[j * n + i];
  }
  Eigen::Matrix<double, M, M> g;
  if (warm) {                 // the previous map's left singular vectors, as rows
    g = out.left.template topLeftCorner<M, M>().transpose();
    rows = (g * rows).eval();
  } else {
    g.setIdentity();
  }
  orthogonalize_rows<M>(rows, g);
  double norms[M];
  int order[M];
  for (int r = 0; r < M; ++r) {
    norms[r] = rows.row(r).norm();
    order[r] = r;
  }
  std::sort(order, order + M, [&](int a, int b) { return norms[a] > norms[b]; });
  out.left.setZero();
  if (right) out.right.setZero(n, M);
  for (int k = 0; k < M; ++k) {
    const int r = order[k];
    out.singular[k] = norms[r];
    out.left.col(k).template head<M>() = g.row(r).transpose();
    if (right && norms[r] > 0.0) {
      out.right.col(k).template head<M>() = rows.row(r).transpose() / norms[r];
    }
  }
  if (!right) return;
  // Q W: the reflectors applied, last first, to [W; 0].
  for (int k = M - 1; k >= 0; --k) {
    if (tau[k] == 0.0) continue;
    const double* v = work + k * n;
    for (int j = 0; j < M; ++j) {
      double dot = out.right(k, j);
      for (int i = k + 1; i < n; ++i) dot += v[i] * out.right(i, j);
      dot *= tau[k];
      out.right(k, j) -= dot;
      for (int i = k + 1; i < n; ++i) out.right(i, j) -= dot * v[i];
    }
  }
}

// Fewer joints than task rows (n < m): one-sided Jacobi straight on the m rows of A (n long).
void svd_of_wide(const Data::MatNM& map_t, Data::TaskSvd& out, bool right) {
  const int n = static_cast<int>(map_t.rows()), m = static_cast<int>(map_t.cols());
  Mat3 rows = Mat3::Zero();                 // A's rows, n <= 2 columns used
  for (int r = 0; r < m; ++r) {
    for (int j = 0; j < n; ++j) rows(r, j) = map_t(j, r);
  }
  Mat3 g = Mat3::Identity();
  if (m == 3) {
    orthogonalize_rows<3>(rows, g);
  } else {
    Eigen::Matrix2d small = rows.topLeftCorner<2, 2>(), g2 = Eigen::Matrix2d::Identity();
    orthogonalize_rows<2>(small, g2);
    rows.topLeftCorner<2, 2>() = small;
    g.setIdentity();
    g.topLeftCorner<2, 2>() = g2;
  }
  double norms[kMaxTask];
  int order[kMaxTask];
  for (int r = 0; r < m; ++r) {
    norms[r] = rows.row(r).norm();
    order[r] = r;
  }
  std::sort(order, order + m, [&](int a, int b) { return norms[a] > norms[b]; });
  out.left.setZero();
  if (right) out.right.setZero(n, m);
  for (int k = 0; k < m; ++k) {
    const int r = order[k];
    out.singular[k] = norms[r];
    for (int c = 0; c < m; ++c) out.left(c, k) = g(r, c);
    if (right && norms[r] > 0.0) {
      for (int j = 0; j < n; ++j) out.right(j, k) = rows(r, j) / norms[r];
    }
  }
}

}  // namespace

void task_svd(const Data::MatNM& map_t, Data::TaskSvd& out, bool right, bool warm) {
  const int n = static_cast<int>(map_t.rows()), m = static_cast<int>(map_t.cols());
  if (n < m) return svd_of_wide(map_t, out, right);
  switch (m) {
    case 1: return svd_of_tall<1>(map_t, out, right, warm);
    case 2: return svd_of_tall<2>(map_t, out, right, warm);
    default: return svd_of_tall<3>(map_t, out, right, warm);
  }
}

}  // namespace uwarm
