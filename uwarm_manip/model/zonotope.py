"""The capability zonotope's boundary for drawing (markers, figures): a 3-D zonotope as the
triangles of its parallelogram faces, a planar one as its polygon. Task coordinates (m/s^2);
c the centre and g_i the generators of `Evaluation.media[m].capability`."""
import numpy as np
from numpy.typing import ArrayLike, NDArray


def zonotope_triangles(center: ArrayLike, generators: ArrayLike,
                       parallel: float = 1e-12) -> NDArray[np.float64]:
    """Surface of the 3-D zonotope c + sum_i [-1, 1] g_i as triangles (T, 3, 3), outward-wound:
    for each non-parallel generator pair (i, j), the two parallelogram faces with normals
    +-u (u = g_i x g_j), each centred at c +- sum_{k != i, j} sign(u.g_k) g_k and spanned by
    g_i and g_j, as two triangles each. Task coordinates (m/s^2)."""
    center = np.asarray(center, dtype=float)
    g = np.asarray(generators, dtype=float)
    i, j = np.triu_indices(len(g), 1)
    normals = np.cross(g[i], g[j])
    lengths = np.linalg.norm(g, axis=1)
    keep = np.linalg.norm(normals, axis=1) > parallel * lengths[i] * lengths[j]
    i, j, normals = i[keep], j[keep], normals[keep]
    # u.g_k and the shifts summed term by term in a fixed order (not by BLAS, whose order and
    # FMA use vary): a generator in the face's plane has u.g_k at rounding level, and its sign
    # must not depend on the machine (the compiled marker layer, ros/codec, sums the same way)
    dots = normals[:, :1] * g[:, 0] + normals[:, 1:2] * g[:, 1] + normals[:, 2:] * g[:, 2]
    signs = np.sign(dots)                                            # (K, n)
    pairs = np.arange(len(i))
    signs[pairs, i] = signs[pairs, j] = 0.0
    shift = np.zeros((len(i), 3))                                    # (K, 3)
    for k in range(len(g)):
        shift += signs[:, k, None] * g[k]
    # corners (-,-), (+,-), (+,+), (-,+) in the (g_i, g_j) plane: counter-clockwise about +u
    a = np.array([-1.0, 1.0, 1.0, -1.0])[None, :, None]
    b = np.array([-1.0, -1.0, 1.0, 1.0])[None, :, None]
    span = a * g[i][:, None, :] + b * g[j][:, None, :]              # (K, 4, 3)
    plus = center + shift[:, None, :] + span
    minus = (center - shift[:, None, :] + span)[:, ::-1]           # reversed: outward on -u
    faces = np.concatenate([plus, minus])                           # (2K, 4, 3)
    return np.concatenate([faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]]).reshape(-1, 3, 3)


def zonogon_polygon(center: ArrayLike, generators: ArrayLike) -> NDArray[np.float64]:
    """Closed boundary (K + 1, 2) of the planar zonotope c + sum_i [-1, 1] g_i: the generators
    turned into the upper half-plane and sorted by angle, walked forward from c - sum g_i and
    back. Task coordinates (m/s^2)."""
    g = np.asarray(generators, dtype=float)
    g = g[np.hypot(g[:, 0], g[:, 1]) > 0.0]
    upper = np.where(((g[:, 1] < 0) | ((g[:, 1] == 0) & (g[:, 0] < 0)))[:, None], -g, g)
    ordered = upper[np.argsort(np.arctan2(upper[:, 1], upper[:, 0]), kind='stable')]
    start = np.asarray(center, dtype=float) - ordered.sum(axis=0)
    steps = np.concatenate([2.0 * ordered, -2.0 * ordered])
    return np.vstack([start, start + np.cumsum(steps, axis=0)])
