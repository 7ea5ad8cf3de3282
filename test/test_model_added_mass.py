"""Added mass (docs/model.md section 2): strip theory against the fluid kinetic energy integrated by
brute force, the ratio form against the rigid-body inertia written independently."""
import numpy as np
import oracles
import pytest

from uwarm_manip.description.added_mass import strip_added_mass
from uwarm_manip.description.arm import Cylinder
from uwarm_manip.description.arm_file import load_arm


def _energy_matrix(cylinders, density, ca):
    """6x6 matrix of the quadratic form 1/2 nu^T M nu = T(nu) by polarization of T."""
    basis = np.eye(6)
    energy = [oracles.strip_kinetic_energy(cylinders, density, ca, e) for e in basis]
    out = np.zeros((6, 6))
    for k in range(6):
        for m in range(6):
            pair = oracles.strip_kinetic_energy(cylinders, density, ca, basis[k] + basis[m])
            out[k, m] = pair - energy[k] - energy[m] if k != m else 2.0 * energy[k]
    return out


def test_strip_added_mass_matches_fluid_kinetic_energy():
    rng = np.random.default_rng(40)
    cylinders = tuple(Cylinder(rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 3),
                               rng.uniform(0.02, 0.1), 1.0) for _ in range(3))
    got = strip_added_mass(cylinders, 1025.0, 0.9)
    reference = _energy_matrix(cylinders, 1025.0, 0.9)
    assert oracles.relative_error(got, reference) < 1e-12
    for _ in range(5):
        twist = rng.normal(size=6)
        assert 0.5 * twist @ got @ twist == pytest.approx(
            oracles.strip_kinetic_energy(cylinders, 1025.0, 0.9, twist), rel=1e-12)
    assert np.all(np.linalg.eigvalsh(got) > -1e-12 * np.abs(got).max())


def test_strip_added_mass_single_cylinder_closed_form():
    """A cylinder on the x axis from 0 to L: m_a = Ca rho pi r^2 L normal to the axis (none
    along it), coupling v_y-w_z m_a L/2, rotational inertia about y and z m_a L^2/3, none about
    x (strip theory)."""
    length, radius, rho, ca = 0.8, 0.05, 1000.0, 1.0
    got = strip_added_mass((Cylinder([0, 0, 0], [length, 0, 0], radius, 1.0),), rho, ca)
    m_a = ca * rho * np.pi * radius ** 2 * length
    expected = np.zeros((6, 6))
    expected[1, 1] = expected[2, 2] = m_a
    expected[1, 5] = expected[5, 1] = m_a * length / 2.0        # v_y with w_z (x w_z adds to v_y)
    expected[2, 4] = expected[4, 2] = -m_a * length / 2.0       # v_z with w_y (-x w_y)
    expected[4, 4] = expected[5, 5] = m_a * length ** 2 / 3.0
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-13 * m_a)


def test_strip_added_mass_of_the_rov_arm_file():
    arm = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
    for joint in arm.joints:
        link = joint.link
        reference = _energy_matrix(link.cylinders, 1025.0, 1.0)
        assert oracles.relative_error(link.added_mass, reference) < 1e-12, joint.name


def test_ratio_added_mass_is_ratio_times_rigid_inertia():
    arm = load_arm(oracles.arm_path('paper_2link_solid.yaml'))
    for joint in arm.joints:
        link = joint.link
        rigid = oracles.spatial_inertia(link.mass, link.com, link.inertia)
        np.testing.assert_allclose(link.added_mass, 0.1 * rigid, rtol=1e-14, atol=1e-14)
        # about the COM the rigid inertia of a solid rod, L = 1, r = 0.1, along x
        np.testing.assert_allclose(np.diag(link.inertia),
                                   link.mass * np.array([0.01 / 2, 1 / 12 + 0.01 / 4,
                                                         1 / 12 + 0.01 / 4]), rtol=1e-14)
