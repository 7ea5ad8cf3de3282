"""The closed-form 3x3 eigen-decomposition used for large stacks, against LAPACK and against the
defining identities (A = V^T diag(l) V, V orthonormal), including degenerate spectra."""
import numpy as np
import pytest

from uwarm_manip.symmetric_eigen import CLOSED_FORM_MIN, principal_axes

RNG = np.random.default_rng(7)
ROTATIONS = np.linalg.qr(RNG.normal(size=(CLOSED_FORM_MIN, 3, 3)))[0]


def _check_identities(gram, values, vectors):
    scale = np.abs(gram).max(axis=(-1, -2), keepdims=True) + 1e-300
    rebuilt = np.swapaxes(vectors, -1, -2) @ (values[..., :, None] * vectors)
    assert np.all(np.abs(rebuilt - gram) <= 1e-14 * scale)
    assert np.allclose(vectors @ np.swapaxes(vectors, -1, -2), np.eye(3), atol=1e-14)
    assert np.all(np.diff(values, axis=-1) <= 0.0) and np.all(values >= 0.0)
    reference = np.maximum(np.linalg.eigvalsh(gram)[..., ::-1], 0.0)
    assert np.all(np.abs(values - reference) <= 1e-14 * scale[..., 0])


def test_random_psd_stacks_match_lapack():
    x = RNG.normal(size=(4 * CLOSED_FORM_MIN, 3, 5))
    gram = x @ np.swapaxes(x, -1, -2)
    values, vectors = principal_axes(gram)                       # closed form (large stack)
    _check_identities(gram, values, vectors)
    small_values, small_vectors = principal_axes(gram[:7])       # LAPACK (small stack)
    assert np.allclose(small_values, values[:7], rtol=1e-13)
    assert np.allclose(small_vectors, vectors[:7], atol=1e-11)   # same canonical signs


@pytest.mark.parametrize('spectrum', [[3, 2, 1], [1, 1, 1e-9], [1, 1e-9, 1e-9], [5, 5, 5],
                                      [1, 0, 0], [0, 0, 0], [1e6, 1, 1e-6], [2, 2, 1]])
def test_degenerate_and_ill_conditioned_spectra(spectrum):
    gram = ROTATIONS @ (np.array(spectrum, float)[:, None] * np.swapaxes(ROTATIONS, -1, -2))
    values, vectors = principal_axes(gram)
    assert np.all(np.isfinite(vectors))
    _check_identities(gram, values, vectors)


def test_canonical_sign_largest_component_positive():
    x = RNG.normal(size=(CLOSED_FORM_MIN, 3, 4))
    _, vectors = principal_axes(x @ np.swapaxes(x, -1, -2))
    index = np.argmax(np.abs(vectors), axis=-1)
    assert np.all(np.take_along_axis(vectors, index[..., None], axis=-1) > 0.0)
