"""`hydro-from-urdf`: the simulator's hydrodynamic parameters, translated with the conventions of
uuv_simulator's underwater_object_plugin and gz-sim's Hydrodynamics (checked here by hand from
those conventions), every value commented; the written file loads with the description
unmodified. On DAVE's RexROV + Oberon 7 (test/data/dave) and on uuv_manipulators' Oberon 7 xacro
parameters (test/data/uuv)."""
import io
import os
import xml.etree.ElementTree as ElementTree
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from uwarm_manip import DescriptionError, evaluate
from uwarm_manip.apps.cli import main
from uwarm_manip.description.hydro_file import load_hydrodynamics
from uwarm_manip.description.hydro_from_urdf import drag_cylinders, hydro_from_urdf, read_plugins
from uwarm_manip.description.urdf import load_urdf_arm
from uwarm_manip.description.urdf_reader import description_text, parse_urdf

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DAVE = os.path.join(ROOT, 'test', 'data', 'dave', 'dave_rexrov_oberon7.urdf')
UUV = os.path.join(ROOT, 'test', 'data', 'uuv')
WRAPPER = os.path.join(UUV, 'oberon7_with_hydro_model.xacro')
ARM_LINKS = ('base', 'shoulder_link', 'upper_arm', 'elbow_link', 'forearm', 'wrist_link')


@pytest.fixture(scope='module')
def dave(tmp_path_factory):
    path = tmp_path_factory.mktemp('dave') / 'dave_hydro.yaml'
    path.write_text(hydro_from_urdf(DAVE, warn=pytest.fail))
    return str(path)


def drag_along_axes(cylinders, density):
    """Per-axis drag coefficient of a set of cylinders for a uniform flow along x, y, z."""
    out = np.zeros(3)
    for c in cylinders:
        span = np.asarray(c.end) - np.asarray(c.start)
        length = np.linalg.norm(span)
        for i in range(3):
            normal = np.eye(3)[i] - np.dot(np.eye(3)[i], span / length) * span / length
            out[i] += density * c.cd * c.radius * length * np.linalg.norm(normal) * normal[i]
    return out


def spatial_shift(matrix, point):
    """A 6x6 matrix about `point` moved to the origin: X^T M X, v_point = v_o - point x w."""
    x = np.eye(6)
    px, py, pz = point
    x[:3, 3:] = -np.array([[0, -pz, py], [pz, 0, -px], [-py, px, 0]])
    return x.T @ matrix @ x


def test_the_uuv_cylinder_model_by_hand(dave):
    """oberon7/upper_arm: cylinder along x, r = smallest <box> side 0.127829, L = largest
    0.616809, rho 1028; L/2r = 2.41 -> Cd 0.87 along, 0.74 across; at the COM."""
    hydro = load_hydrodynamics(dave)
    entry = hydro.links['oberon7/upper_arm']
    r, length, rho = 0.127829, 0.616809, 1028.0
    assert entry.volume == 0.0035867525954892433
    np.testing.assert_array_equal(entry.cob, [0, 0, 0])           # uuv: the link origin
    across = rho * np.pi * r * r * length
    diagonal = np.diag([rho * np.pi * r * r, across, across, 0.0, across * length ** 2 / 12,
                        across * length ** 2 / 12])
    com = np.array([0.312501, 0.017478, -0.000002])
    matrix = np.array(entry.added_mass['matrix'], dtype=float)
    np.testing.assert_allclose(matrix, spatial_shift(diagonal, com), rtol=1e-14, atol=1e-14)
    expected = [0.5 * 0.87 * np.pi * r * r * rho, 0.5 * 0.74 * r * length * rho,
                0.5 * 0.74 * r * length * rho]
    np.testing.assert_allclose(drag_along_axes(entry.cylinders, hydro.density), expected,
                               rtol=1e-13)
    assert hydro.density == 1028.0


def test_the_fossen_matrix_is_flipped_from_the_y_z_down_frame(dave):
    """rexrov/base_link: Fossen's body frame has y and z flipped; the matrix is symmetrised
    (its (2, 5) and (5, 2) entries differ: 10.774 and 10.775)."""
    entry = load_hydrodynamics(dave).links['rexrov/base_link']
    m = np.array(entry.added_mass['matrix'], dtype=float)
    assert m[0, 0] == 779.79 and m[0, 1] == 6.8773 and m[1, 3] == -409.44
    assert m[2, 5] == m[5, 2] == pytest.approx(0.5 * (10.774 + 10.775), rel=1e-15)
    np.testing.assert_array_equal(entry.cob, [0.0, 0.0, 0.3])


def test_every_value_is_commented_and_the_implausible_is_said(dave):
    text = Path(dave).read_text()
    for key in ('volume:', 'cob:', 'added_mass:', 'density:'):
        lines = [line for line in text.splitlines() if line.strip().startswith(key)]
        assert lines and all('#' in line for line in lines), key
    assert "/robot/gazebo[1]/plugin[@name='uuv_plugin']/link[@name='oberon7/upper_arm']" in text
    block = text[text.index('  oberon7/upper_arm:'):text.index('  oberon7/elbow_link:')]
    assert "implausible: added mass up to 52.77 kg is 4.2x the link's mass (12.44 kg)" in block
    assert 'uuv takes the smallest <box> side 0.127829 m as the radius' in block
    base = text[text.index('  rexrov/base_link:'):text.index('  rexrov/thruster_0:')]
    assert ('not represented: linear damping [-74.82, -69.48, -728.4, -268.8, -309.77, -105.0]'
            in base)
    assert 'not represented: rotational / cross quadratic damping (diagonal k, m, n [672.0, ' \
           '774.44, 523.27])' in base


def test_the_written_file_loads_with_the_description_unmodified(dave):
    arm = load_urdf_arm(DAVE, dave, 'oberon7/base', 'oberon7/end_effector', warn=pytest.fail)
    assert arm.dof == 6 and set(arm.locked_values) == {'oberon7/finger_left_joint',
                                                       'oberon7/finger_right_joint'}
    result = evaluate(arm, np.full(6, 0.2), np.full(6, 0.1))
    assert np.all(np.diag(result.media['water'].M) > np.diag(result.media['air'].M) - 1e-12)
    assert np.abs(result.media['water'].D).max() > 0


def _translations(path, **kwargs):
    text = description_text(path, **kwargs)
    robot = parse_urdf(text, source=path, warn=pytest.fail)
    return read_plugins(ElementTree.fromstring(text), robot)[0]


def test_the_uuv_xacro_parameters_translate_like_dave():
    """uuv_manipulators' own parameter files (expanded from test/data/uuv) give the same
    translation as DAVE's expanded description, link by link."""
    dave = _translations(DAVE)
    uuv = _translations(WRAPPER, xacro_args={'namespace': 'oberon7'}, package_paths=[UUV])
    assert sorted(uuv) == sorted(f'oberon7/{n}' for n in ARM_LINKS)
    for name, link in uuv.items():
        other = dave[name]
        assert link.volume == pytest.approx(other.volume, rel=1e-12)
        np.testing.assert_allclose(link.added, other.added, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(link.drag, other.drag, rtol=1e-12)
        np.testing.assert_allclose(link.centre, other.centre, rtol=1e-12)


GZ_URDF = '''<robot name="gz">
  <link name="base"/>
  <link name="rod"><inertial><origin xyz="0.2 0 0"/><mass value="3.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
    <collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.4"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="1" lower="-1" upper="1"/></joint>
  <gazebo><plugin filename="gz-sim-hydrodynamics-system" name="gz::sim::systems::Hydrodynamics">
    <link_name>rod</link_name>
    <xDotU>-0.2</xDotU><yDotV>-2.0</yDotV><zDotW>-2.0</zDotW><mDotQ>-0.03</mDotQ>
    <nDotR>-0.03</nDotR><xUabsU>-0.5</xUabsU><yVabsV>-9.0</yVabsV><zWabsW>-9.0</zWabsW>
    <nR>-4.0</nR>
  </plugin></gazebo>
</robot>'''


def test_gz_sim_hydrodynamics_by_hand(tmp_path):
    urdf = tmp_path / 'gz.urdf'
    urdf.write_text(GZ_URDF)
    hydro_path = tmp_path / 'gz_hydro.yaml'
    hydro_path.write_text(hydro_from_urdf(str(urdf)))
    text = hydro_path.read_text()
    hydro = load_hydrodynamics(str(hydro_path))
    entry = hydro.links['rod']
    assert hydro.density == 1000.0                                 # gz Buoyancy's default
    assert entry.volume == pytest.approx(np.pi * 0.04 ** 2 * 0.4, rel=1e-14)
    np.testing.assert_allclose(entry.cob, [0.2, 0, 0], atol=1e-16)
    np.testing.assert_allclose(np.array(entry.added_mass['matrix'], dtype=float),
                               np.diag([0.2, 2.0, 2.0, 0.0, 0.03, 0.03]), rtol=1e-15)
    np.testing.assert_allclose(drag_along_axes(entry.cylinders, 1000.0), [0.5, 9.0, 9.0],
                               rtol=1e-13)
    assert 'not represented: linear / plain quadratic damping <nR> -4' in text
    arm = load_urdf_arm(str(urdf), str(hydro_path))
    assert arm.dof == 1


def test_drag_cylinders_match_a_per_axis_law_and_say_when_they_cannot():
    cylinders, achieved = drag_cylinders([0.3, 1.6, 1.6], np.zeros(3), [0.15, 0.04, 0.04], 997)
    np.testing.assert_allclose(achieved, [0.3, 1.6, 1.6], rtol=1e-15)
    assert len(cylinders) == 3
    _, achieved = drag_cylinders([3.0, 1.0, 1.0], np.zeros(3), [0.1] * 3, 1000)
    np.testing.assert_allclose(achieved, [3.0, 1.5, 1.5])   # y and z cannot stay 1 with x 3


def test_errors_are_one_line(tmp_path):
    plain = tmp_path / 'plain.urdf'
    plain.write_text(GZ_URDF.replace('<gazebo>', '<!--').replace('</gazebo>', '-->'))
    with pytest.raises(DescriptionError, match=r'plain.urdf: no uuv underwater_object_plugin or '
                                           r'gz-sim Hydrodynamics block names a link'):
        hydro_from_urdf(str(plain))
    bad = tmp_path / 'bad.urdf'
    bad.write_text(GZ_URDF.replace('<yVabsV>-9.0', '<yVabsV>-9.0x'))
    with pytest.raises(DescriptionError) as error:
        hydro_from_urdf(str(bad))
    assert str(error.value) == (f"{bad}: /robot/gazebo[1]/plugin[@name='gz::sim::systems::"
                                "Hydrodynamics']/yVabsV: '-9.0x' must be 1 finite number(s)")


def test_cli(tmp_path):
    out = tmp_path / 'o7.yaml'
    stdout, stderr = io.StringIO(), io.StringIO()
    with redirect_stdout(stdout), redirect_stderr(stderr):
        code = main(['hydro-from-urdf', WRAPPER, '--package-path', UUV, '-o', str(out)])
    assert code == 0 and stdout.getvalue() == ''
    assert stderr.getvalue().startswith(f'wrote {out}')
    arm = load_urdf_arm(os.path.join(ROOT, 'config', 'urdf', 'oberon7.urdf'), str(out),
                        '/base', '/end_effector', warn=pytest.fail)
    assert arm.joint_names[0] == '/azimuth'
    with redirect_stdout(stdout), redirect_stderr(stderr):
        assert main(['hydro-from-urdf', str(tmp_path / 'none.urdf')]) == 2
