"""Eigen-decomposition of stacks of small symmetric PSD matrices (the ellipsoid Gram matrices).

`principal_axes(gram)` returns descending eigenvalues (clipped at 0) and unit eigenvectors as rows,
each row's sign fixed so that its largest-magnitude component is positive: a deterministic result
whatever the method. Small stacks use LAPACK (`numpy.linalg.eigh`); large stacks of 3x3 matrices
use a closed form evaluated on component arrays, which numpy runs several times faster than one
LAPACK call per matrix:
- the eigenvalue farthest from the other two comes from the trigonometric formula, and its vector
  is the longest cross product of two rows of A - lambda I (conditioned by that largest gap);
- the other two come from one Jacobi rotation of the 2x2 block left in the orthogonal complement;
- eigenvalues are the Rayleigh quotients of the orthonormal vectors (backward error ~eps ||A||).
Both methods agree to round-off wherever the eigenvectors are determined (distinct eigenvalues).
"""
import numpy as np

# Stacks of at least this many 3x3 matrices take the closed form.
CLOSED_FORM_MIN = 256


def principal_axes(gram):
    """Eigenvalues (..., m), descending and >= 0, and eigenvectors as rows (..., m, m) of
    symmetric positive semi-definite matrices `gram` (..., m, m)."""
    m = gram.shape[-1]
    if m == 3 and gram.size >= 9 * CLOSED_FORM_MIN:
        values, vectors = _closed_form_3x3(gram.reshape(-1, 3, 3))
        return np.maximum(values, 0.0).reshape(gram.shape[:-1]), vectors.reshape(gram.shape)
    values, vectors = np.linalg.eigh(gram)
    values, vectors = values[..., ::-1], np.swapaxes(vectors[..., ::-1], -1, -2)
    return np.maximum(values, 0.0), _canonical_sign(vectors)


def _canonical_sign(rows):
    """Flip each row whose largest-magnitude component is negative (max < -min)."""
    flip = rows.max(axis=-1, keepdims=True) < -rows.min(axis=-1, keepdims=True)
    return np.where(flip, -rows, rows)


def _cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _scaled(u, factor):
    return (u[0] * factor, u[1] * factor, u[2] * factor)


def _closed_form_3x3(stack):
    """(K,3,3) symmetric -> eigenvalues (K,3) descending, eigenvectors as rows (K,3,3) with
    canonical signs."""
    a00, a01, a02 = (np.ascontiguousarray(stack[:, 0, k]) for k in range(3))
    a11, a12, a22 = (np.ascontiguousarray(stack[:, i, k]) for i, k in ((1, 1), (1, 2), (2, 2)))

    def times_a(x):
        return (a00 * x[0] + a01 * x[1] + a02 * x[2], a01 * x[0] + a11 * x[1] + a12 * x[2],
                a02 * x[0] + a12 * x[1] + a22 * x[2])

    # Trigonometric eigenvalues of B = (A - q I) / p; keep the best separated one.
    q = (a00 + a11 + a22) / 3.0
    b00, b11, b22 = a00 - q, a11 - q, a22 - q
    p = np.sqrt((b00 * b00 + b11 * b11 + b22 * b22
                 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0)
    inv_p = np.where(p > 0.0, 1.0 / np.where(p > 0.0, p, 1.0), 0.0)
    det = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) \
        + a02 * (a01 * a12 - b11 * a02)
    phi = np.arccos(np.clip(0.5 * det * inv_p ** 3, -1.0, 1.0)) / 3.0
    largest = q + 2.0 * p * np.cos(phi)
    smallest = q + 2.0 * p * np.cos(phi + 2.0 * np.pi / 3.0)
    middle = 3.0 * q - largest - smallest
    value = np.where(largest - middle >= middle - smallest, largest, smallest)

    # Its eigenvector: the longest cross product of two rows of A - value I.
    rows = ((a00 - value, a01, a02), (a01, a11 - value, a12), (a02, a12, a22 - value))
    best = _cross(rows[0], rows[1])
    best_norm = _dot(best, best)
    for i, k in ((0, 2), (1, 2)):
        candidate = _cross(rows[i], rows[k])
        norm = _dot(candidate, candidate)
        longer = norm > best_norm
        best = tuple(np.where(longer, c, b) for c, b in zip(candidate, best))
        best_norm = np.where(longer, norm, best_norm)
    found = best_norm > 0.0                      # else all eigenvalues equal: any basis will do
    inv_norm = np.where(found, 1.0 / np.sqrt(np.where(found, best_norm, 1.0)), 0.0)
    first = (np.where(found, best[0] * inv_norm, 1.0), best[1] * inv_norm, best[2] * inv_norm)

    # The orthogonal complement and its 2x2 block, diagonalized by one Jacobi rotation.
    use_x = np.abs(first[0]) < 0.9
    u = _cross(first, (use_x * 1.0, 1.0 - use_x, 0.0 * use_x))
    u = _scaled(u, 1.0 / np.sqrt(_dot(u, u)))
    w = _cross(first, u)
    a_u, a_w = times_a(u), times_a(w)
    angle = 0.5 * np.arctan2(2.0 * _dot(u, a_w), _dot(u, a_u) - _dot(w, a_w))
    c, s = np.cos(angle), np.sin(angle)
    second = tuple(c * ui + s * wi for ui, wi in zip(u, w))
    third = tuple(c * wi - s * ui for ui, wi in zip(u, w))

    # Rayleigh quotients, canonical signs and descending order, all on component arrays.
    pairs = []
    for vector in (first, second, third):
        flip = np.maximum(np.maximum(vector[0], vector[1]), vector[2]) \
            < -np.minimum(np.minimum(vector[0], vector[1]), vector[2])
        sign = 1.0 - 2.0 * flip
        pairs.append((_dot(vector, times_a(vector)), _scaled(vector, sign)))
    for i, k in ((0, 1), (1, 2), (0, 1)):                  # a sorting network for three
        swap = pairs[i][0] < pairs[k][0]
        (vi, xi), (vk, xk) = pairs[i], pairs[k]
        pairs[i] = (np.where(swap, vk, vi), tuple(np.where(swap, b, a) for a, b in zip(xi, xk)))
        pairs[k] = (np.where(swap, vi, vk), tuple(np.where(swap, a, b) for a, b in zip(xi, xk)))
    values = np.empty((len(q), 3))
    vectors = np.empty((len(q), 3, 3))
    for k, (value, vector) in enumerate(pairs):
        values[:, k] = value
        for axis in range(3):
            vectors[:, k, axis] = vector[axis]
    return values, vectors
