"""`hydro-from-urdf --from-geometry` (issue 23, "A dry description"): a starter hydrodynamics
file from the collision shapes of a description without simulator hydrodynamics, on Reach's own
Alpha 5 description (test/data/reach, xacro with --package-path). Volumes, centroids and the
strip added mass are checked by hand from the shapes in the vendored xacro files; the file
evaluates; every estimate carries a comment. A default strip added mass applies to the links
that have cylinders instead of failing on the others."""
import math
import os
from pathlib import Path

import numpy as np
import pytest

from uwarm_manip import evaluate
from uwarm_manip.apps.cli import main
from uwarm_manip.description.errors import ArmFileError
from uwarm_manip.description.hydro_file import load_hydrodynamics
from uwarm_manip.description.urdf import load_urdf_arm

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REACH = os.path.join(ROOT, 'test', 'data', 'reach')
ALPHA5 = os.path.join(REACH, 'reach_description', 'description', 'alpha_5', 'standard_jaws',
                      'alpha_5.config.xacro')
RHO = 1025.0


@pytest.fixture(scope='module')
def starter(tmp_path_factory):
    path = tmp_path_factory.mktemp('alpha5') / 'alpha5_hydro.yaml'
    assert main(['hydro-from-urdf', '--from-geometry', ALPHA5, '--package-path', REACH,
                 '-o', str(path)]) == 0
    return str(path)


def test_the_starter_file_evaluates_on_reachs_alpha5(starter):
    arm = load_urdf_arm(ALPHA5, starter, warn=lambda line: None, package_paths=[REACH])
    assert [j.name for j in arm.joints] == ['axis_e', 'axis_d', 'axis_c', 'axis_b']
    result = evaluate(arm, q=[0.5, 1.0, 1.0, 0.5], qd=[0.1, -0.2, 0.3, 0.1])
    water = result.media['water']
    assert math.isfinite(water.scaled.measure) and water.scaled.measure > 0
    assert math.isfinite(water.capability.guaranteed_acceleration)


def test_volumes_and_centroids_are_those_of_the_collision_shapes(starter):
    links = load_hydrodynamics(starter).links
    r = 0.020                           # urdf.xacro: every arm cylinder has radius 0.020
    assert links['m2_link'].volume == pytest.approx(math.pi * r * r * (0.145 + 0.040 + 0.040),
                                                    rel=1e-12)
    centroid = (0.145 * np.array([-0.02, 0, -0.0725]) + 0.040 * np.zeros(3)
                + 0.040 * np.array([-0.040, 0, -0.1453])) / 0.225
    np.testing.assert_allclose(links['m2_link'].cob, centroid, rtol=0, atol=1e-15)
    assert links['rs1_130_link'].volume == pytest.approx(0.012 * 0.03 * 0.09, rel=1e-12)
    np.testing.assert_allclose(links['rs1_130_link'].cob, [0.0, -0.008, 0.045])
    assert links['rs1_130_link'].cylinders == ()           # a box: no drag cylinder
    assert 'm3_inline_link' not in links and 'base_link' not in links   # fixed to the root


def test_the_strip_added_mass_of_a_collision_cylinder_by_hand(starter):
    """m1_link: one cylinder r 0.02 along z from 0 to 0.1, Ca 1: per metre rho Ca pi r^2 across
    (x, y), none along; about the origin the rotational terms across are m' L^3 / 3."""
    hydro = load_hydrodynamics(starter)
    entry = hydro.links['m1_link']
    added = hydro.added_mass(entry, np.zeros((6, 6)), entry.cylinders)
    per_metre, length = RHO * math.pi * 0.02 ** 2, 0.1
    np.testing.assert_allclose(np.diag(added)[:3], [per_metre * length] * 2 + [0.0],
                               rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(np.diag(added)[3:5], [per_metre * length ** 3 / 3] * 2,
                               rtol=1e-12)
    jaw = hydro.links['rs1_130_link']
    np.testing.assert_array_equal(hydro.added_mass(jaw, np.zeros((6, 6)), ()), np.zeros((6, 6)))


def test_every_estimate_carries_a_comment(starter):
    lines = Path(starter).read_text().splitlines()
    valued = [line for line in lines if line.strip().startswith(('volume:', 'cob:', 'fluid:',
                                                                 'chain:', 'cylinders:',
                                                                 'added_mass:'))]
    assert len(valued) > 20
    for line in valued:
        assert '#' in line, line
    assert 'chain: {base_link: world, tip_link: rs1_124_link}' in Path(starter).read_text()


def test_a_default_strip_applies_to_the_links_with_cylinders_only(tmp_path):
    """Before: "strip added mass needs the link to have cylinders" for the jaws' boxes. An
    explicit strip on a link without cylinders is still an error."""
    hydro = tmp_path / 'hydro.yaml'
    body = ''.join(f'  {name}: {{volume: 1.0e-5}}\n' for name in
                   ('m2_1_1_link', 'm2_link', 'm2_1_3_link', 'm1_link', 'rs1_124_link'))
    hydro.write_text('fluid: {density: 1025.0}\nchain: {base_link: world, tip_link: '
                     'rs1_124_link}\ndefaults: {cd: 1.0, added_mass: {strip: {ca: 1.0}}}\nlinks:\n'
                     + body + '  push_rod: {volume: 0.0}\n  tcp: {volume: 0.0}\n'
                     '  rs1_130_link: {volume: 1.0e-5, cylinders: []}\n'
                     '  rs1_139_link: {volume: 1.0e-5, cylinders: []}\n')
    arm = load_urdf_arm(ALPHA5, str(hydro), warn=lambda line: None, package_paths=[REACH])
    assert arm.dof == 4
    hydro.write_text(hydro.read_text().replace(
        '  rs1_139_link: {volume: 1.0e-5, cylinders: []}',
        '  rs1_139_link: {volume: 1.0e-5, cylinders: [], added_mass: {strip: {ca: 1.0}}}'))
    with pytest.raises(ArmFileError, match=r'links\.rs1_139_link\.added_mass\.strip: strip '
                                           r'added mass needs the link to have cylinders'):
        load_urdf_arm(ALPHA5, str(hydro), warn=lambda line: None, package_paths=[REACH])
