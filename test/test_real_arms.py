"""The bundled real arms: the published files, byte for byte as upstream, load unmodified; the
Alpha 5's hydrodynamics file is the identified data (actual masses with the URDF's extra mass as
added mass, volumes, centres of buoyancy, drag cylinders matching the identified per-axis law,
fresh water), and the real recording replays through it with the driver's names; the Oberon 7's
is what hydro-from-urdf writes (its six-row variant is the same file with the full pose as the
task). The Bravo 7 loads with one warning per <material> in a <collision> and asks for its
missing effort limits in the hydrodynamics file; the bundled one holds the datasheet's masses
and volumes, with cylinders of the datasheet's volumes."""
import copy
import hashlib
import json
import os
import re

import numpy as np
import pytest
import yaml
from test_hydro_from_urdf import UUV, WRAPPER, drag_along_axes

from uwarm_manip import DescriptionError, evaluate
from uwarm_manip.description.hydro_file import hydrodynamics_from_dict, load_hydrodynamics
from uwarm_manip.description.hydro_from_urdf import hydro_from_urdf
from uwarm_manip.description.urdf import arm_from_urdf, load_urdf_arm
from uwarm_manip.description.urdf_reader import read_urdf

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF = os.path.join(ROOT, 'config', 'urdf')
ALPHA5, ALPHA5_HYDRO = (os.path.join(URDF, f) for f in ('alpha5_bluerov.urdf',
                                                        'alpha5_bluerov_hydro.yaml'))
OBERON7, OBERON7_HYDRO = (os.path.join(URDF, f) for f in ('oberon7.urdf', 'oberon7_hydro.yaml'))
OBERON7_POSE_HYDRO = os.path.join(URDF, 'oberon7_pose_hydro.yaml')
BRAVO7_ROUTE, BRAVO7_ROUTE_HYDRO = (os.path.join(URDF, f) for f in ('bravo7.urdf',
                                                                    'bravo7_hydro.yaml'))
DATA = os.path.join(ROOT, 'test', 'data')
BRAVO7 = os.path.join(DATA, 'bravo7', 'erd_bravo7_no_ee.urdf')
DAVE = os.path.join(DATA, 'dave', 'dave_rexrov_oberon7.urdf')
# SHA-256 of the files as published at the commits named in test/data/README.md and docs/urdf.md
UPSTREAM = {ALPHA5: '08af7e97682e47610ffc29ade3c3a9b12cdda06f1300d8e5b0b0732cf499c91b',
            OBERON7: 'cb1e1f329a1bf022490b745f327bddcd7d3b7ef4046d20c8d40070c716bcf72f',
            DAVE: '99ee21ec3a9549cc8b5b45ea9e680505869c11d80bae5b9589f0de732cdc68ef',
            BRAVO7: 'fe061d14ec7e44dc643a1f76a4dd642a40be4ce66238163a912f2c9e48a2f011',
            BRAVO7_ROUTE: 'fe061d14ec7e44dc643a1f76a4dd642a40be4ce66238163a912f2c9e48a2f011'}
# hkolano/UVMS-SysID-with-EAs, MagicNumAlpha.jl: actual mass, URDF mass, volume (L), COB, drag c
IDENTIFIED = {
    'r5m_shoulder_link': (0.194, 0.226, 0.018, (-0.001, -0.003, 0.032), (0.26, 0.26, 0.3)),
    'r5m_upper_arm_link': (0.429, 0.630, 0.203, (0.073, 0.0, -0.002), (0.3, 1.6, 1.6)),
    'r5m_forearm_link': (0.115, 0.147, 0.025, (0.003, 0.001, -0.017), (0.26, 0.3, 0.26)),
    'r5m_wrist_link': (0.333, 0.559, 0.155, (0.0, 0.0, -0.098), (1.8, 1.8, 0.3)),
}


@pytest.mark.parametrize('path', list(UPSTREAM), ids=os.path.basename)
def test_vendored_files_are_the_published_ones(path):
    with open(path, 'rb') as stream:
        assert hashlib.sha256(stream.read()).hexdigest() == UPSTREAM[path]
    folder = os.path.dirname(path)
    assert any(name.startswith('LICENSE') for name in os.listdir(folder))


def alpha5(**kwargs):
    return load_urdf_arm(ALPHA5, ALPHA5_HYDRO, warn=lambda line: None, **kwargs)


def test_alpha5_is_the_identified_arm():
    arm = alpha5()
    assert arm.joint_names == ('r5m_joint5', 'r5m_joint4', 'r5m_joint3', 'r5m_joint2')
    assert arm.joint_state_names == ('axis_e', 'axis_d', 'axis_c', 'axis_b')
    assert [j.effort_limit for j in arm.joints] == [9.0] * 4
    assert arm.fluid_density == 997.0 and arm.base_frame == 'vehicle_frame'
    hydro = load_hydrodynamics(ALPHA5_HYDRO)
    robot = read_urdf(ALPHA5, warn=pytest.fail)
    for (name, (actual, urdf_mass, litres, cob, drag)), joint in zip(IDENTIFIED.items(),
                                                                     arm.joints):
        entry = hydro.links[name]
        assert robot.links[name].inertial.mass == urdf_mass
        assert entry.mass == actual and entry.volume == pytest.approx(litres * 1e-3, rel=1e-15)
        np.testing.assert_array_equal(entry.cob, cob)
        np.testing.assert_allclose(drag_along_axes(entry.cylinders, 997.0), drag, rtol=1e-13)
        if name != 'r5m_wrist_link':     # the wrist carries the jaw links too
            assert joint.link.mass == pytest.approx(actual, rel=1e-15)
            # rigid + added = the URDF's inertia (the identified model's), gravity the actual
            total = joint.link.spatial_inertia + joint.link.added_mass
            np.testing.assert_allclose(total, robot.links[name].inertial.spatial_inertia,
                                       rtol=1e-13, atol=1e-18)
            np.testing.assert_allclose(joint.link.added_mass[:3, :3],
                                       (urdf_mass - actual) * np.eye(3), rtol=1e-13, atol=1e-18)
    assert arm.joints[3].link.mass == pytest.approx(0.333 + 0.01 + 0.05 + 0.05, rel=1e-15)


def test_alpha5_gravity_uses_the_actual_mass(tmp_path):
    """Air G: the static torques of the actual masses; with the URDF's masses (the file's
    `mass` keys removed) the shoulder would hold 1.2-1.6x more."""
    arm = alpha5()
    q = np.array([3.2, 1.0, 1.0, 2.0])
    water, air = (evaluate(arm, q, np.zeros(4)).media[m] for m in ('water', 'air'))
    with open(ALPHA5_HYDRO) as stream:
        data = yaml.safe_load(stream)
    for entry in data['links'].values():
        entry.pop('mass', None)
    urdf_masses = tmp_path / 'urdf_masses.yaml'
    urdf_masses.write_text(yaml.safe_dump(data))
    heavier = load_urdf_arm(ALPHA5, str(urdf_masses), warn=lambda line: None)
    ratio = evaluate(heavier, q, np.zeros(4)).media['air'].G[1] / air.G[1]
    assert 1.2 < ratio < 1.6
    assert abs(water.G[1]) < abs(air.G[1])          # buoyancy carries part of the weight


def test_the_real_recording_replays_through_the_real_urdf(tmp_path):
    from bag_fixtures import csv_column, read_csv, read_joint_states

    from uwarm_manip.bag.replay import replay
    bag = os.path.join(ROOT, 'bags', 'alpha5_hinsdale2023_traj003.mcap')
    arm = alpha5()
    table = tmp_path / 'alpha5.csv'
    summary = replay(bag, arm, csv=str(table), quiet=True, jobs=1)
    assert summary.samples == 1554 and summary.rejected == 0
    header, rows = read_csv(table)
    stamps, q, qd = read_joint_states(bag, '/joint_states', arm.joint_state_names)
    np.testing.assert_allclose(csv_column(header, rows, 'q/r5m_joint4'), q[:, 1], rtol=1e-11)
    k = 700
    expected = evaluate(arm, q[k], qd[k]).media['water'].scaled.measure
    assert csv_column(header, rows, 'water/scaled/measure')[k] == pytest.approx(expected,
                                                                                rel=1e-11)


def test_demo_real(tmp_path, capsys):
    from uwarm_manip.apps.cli import main
    assert main(['demo', '--real', '--out', str(tmp_path)]) == 0
    assert sorted(os.listdir(tmp_path)) == sorted(
        [f'alpha5_hinsdale2023_traj003-1.{x}' for x in ('csv', 'mcap', 'png')]
        + ['alpha5_hinsdale2023_traj003-1_vehicle.png'])
    out = capsys.readouterr().out
    assert 'real BlueROV2 + Reach Alpha 5 run' in out
    assert "the vehicle's motion changes the guaranteed acceleration by" in out


def test_oberon7_hydro_is_what_hydro_from_urdf_writes(tmp_path):
    """The reviewed file adds comments, the chain and the URDF's limits; its numbers are the
    translation's."""
    written = tmp_path / 'written.yaml'
    written.write_text(hydro_from_urdf(WRAPPER, package_paths=[UUV]))
    fresh, bundled = load_hydrodynamics(str(written)), load_hydrodynamics(OBERON7_HYDRO)
    assert fresh.density == bundled.density == 1028.0
    assert list(fresh.links) == list(bundled.links)
    for name, entry in fresh.links.items():
        other = bundled.links[name]
        assert (entry.volume, entry.added_mass, entry.cylinders is None) == (
            other.volume, other.added_mass, other.cylinders is None), name
        np.testing.assert_array_equal(entry.cob if entry.cob is not None else [],
                                      other.cob if other.cob is not None else [])
    arm = load_urdf_arm(OBERON7, OBERON7_HYDRO, warn=lambda line: None)
    assert arm.joint_names == ('/azimuth', '/shoulder', '/elbow', '/roll', '/pitch', '/wrist')
    robot = read_urdf(OBERON7, warn=pytest.fail)
    assert [j.effort_limit for j in arm.joints] == [robot.joints[n].effort
                                                    for n in arm.joint_names]
    assert set(arm.locked_values) == {'/finger_left_joint', '/finger_right_joint'}


BRAVO_LINKS = {f'link{k}': {'volume': 0.4e-3, 'added_mass': {'ratio': 0.1}, 'cylinders': []}
               for k in range(1, 8)}
BRAVO_LINKS.update({name: {'volume': 0.0, 'added_mass': {'ratio': 0.0}, 'cylinders': []}
                    for name in ('force_torque_sensor', 'end_effector_ball')})
BRAVO_HYDRO = {'chain': {'base_link': 'link1', 'tip_link': 'contact_point'},
               'joints': {'joint1': {'effort': 20.0}, 'joint4': {'effort': 20.0},
                          'joint6': {'effort': 20.0}},      # test values, not the arm's
               'links': BRAVO_LINKS}


def test_bravo7_loads_as_published_with_warnings_and_efforts_from_the_file():
    lines = []
    robot = read_urdf(BRAVO7, warn=lines.append)
    with open(BRAVO7) as stream:
        text = stream.read()
    inside = re.findall(r'<collision>(?:(?!</collision>).)*?<material', text, re.S)
    assert len(lines) == len(inside) == 3
    assert all('/collision[1]/material: unknown element, ignored' in line for line in lines)
    arm = arm_from_urdf(robot, hydrodynamics_from_dict(copy.deepcopy(BRAVO_HYDRO), 'b.yaml',
                                                       default_name='bravo'))
    assert arm.dof == 6 and [j.effort_limit for j in arm.joints] == [20.0, 9.0, 9.0, 20.0, 9.0,
                                                                      20.0]
    without = copy.deepcopy(BRAVO_HYDRO)
    del without['joints']['joint4']
    with pytest.raises(DescriptionError) as error:
        arm_from_urdf(robot, hydrodynamics_from_dict(without, 'b.yaml', default_name='bravo'))
    assert str(error.value).endswith("joint[@name='joint4']/limit: has no <limit effort=\"...\">:"
                                     " the torque (force) limit is needed for manipulability; "
                                     "give it as joints.joint4.effort in b.yaml")


# Reach Bravo datasheet (REAL_ARMS.md: "Reach Bravo Kinematic and Dynamic Properties V2.0"),
# frames 1-6 = the URDF's link2 ... link7: mass (kg), volume (L)
BRAVO_DATASHEET = {'link2': (1.62, 0.74), 'link3': (2.12, 1.96), 'link4': (1.33, 0.44),
                   'link5': (1.33, 0.59), 'link6': (0.97, 0.39), 'link7': (1.09, 0.53)}


def bravo7_route(**kwargs):
    return load_urdf_arm(BRAVO7_ROUTE, BRAVO7_ROUTE_HYDRO, warn=lambda line: None, **kwargs)


def test_bravo7_route_is_the_datasheet_arm():
    """Masses and volumes as the datasheet gives them; each estimated cylinder displaces the
    datasheet's volume (pi r^2 L, to the radius's 3 digits) with its centre of buoyancy at its
    middle and strip added mass rho pi r^2 L across it; efforts as the file derives them; the
    tool at the description's contact point; the full pose as the task."""
    arm = bravo7_route()
    robot = read_urdf(BRAVO7_ROUTE, warn=lambda line: None)
    assert arm.joint_names == tuple(f'joint{k}' for k in range(1, 7))
    assert arm.task_space == ('x', 'y', 'z', 'rx', 'ry', 'rz')
    assert arm.fluid_density == 1025.0
    for joint in arm.joints:
        link = robot.joints[joint.name].child
        mass, litres = BRAVO_DATASHEET[link]
        assert joint.link.mass == pytest.approx(mass, rel=1e-12), link
        assert joint.link.volume == pytest.approx(litres * 1e-3, rel=1e-12), link
        (cylinder,) = joint.link.cylinders
        axis = np.asarray(cylinder.end) - np.asarray(cylinder.start)
        length = np.linalg.norm(axis)
        assert np.pi * cylinder.radius ** 2 * length == pytest.approx(litres * 1e-3, rel=5e-3)
        np.testing.assert_allclose(joint.link.cob, (np.asarray(cylinder.start)
                                                    + np.asarray(cylinder.end)) / 2, atol=1e-12)
        unit = axis / length
        across = 1025.0 * np.pi * cylinder.radius ** 2 * length * (np.eye(3) - np.outer(unit,
                                                                                      unit))
        np.testing.assert_allclose(joint.link.added_mass[:3, :3], across, rtol=1e-9, atol=1e-12)
    # the datasheet's totals over the moving links
    assert sum(BRAVO_DATASHEET[robot.joints[j.name].child][0] for j in arm.joints) == (
        pytest.approx(8.46))
    # torque constant x gear ratio x the stated currents, rounded
    assert [j.effort_limit for j in arm.joints] == [round(0.222 * 120 * 2.25)] * 3 + [
        round(0.209 * 120 * 0.6)] * 3
    np.testing.assert_allclose(arm.tool, [0.0, 0.0, 0.21], atol=1e-12)


def test_bravo7_collision_shapes_give_no_estimate():
    """What bravo7_hydro.yaml says of `hydro-from-urdf --from-geometry`: the description's
    collision meshes give no volume and no cylinder for the arm's links, so the file's cylinders
    had to come from the datasheet's volumes."""
    from uwarm_manip.description.hydro_from_geometry import hydro_from_geometry
    starter = yaml.safe_load(hydro_from_geometry(BRAVO7_ROUTE, warn=lambda line: None))
    for link in BRAVO_DATASHEET:
        assert starter['links'][link] == {'volume': 0.0, 'cylinders': []}, link


@pytest.mark.parametrize('urdf, hydro, low, high', [
    (BRAVO7_ROUTE, BRAVO7_ROUTE_HYDRO, [-3, 0.2, 0.2, -3, 0.2, -3], [3, 3.3, 3.3, 3, 3.3, 3]),
    (OBERON7, OBERON7_POSE_HYDRO, [-1.5] * 6, [1.5] * 6)], ids=['bravo7', 'oberon7_pose'])
def test_six_row_routes_evaluate_with_water_below_air(urdf, hydro, low, high):
    """Finite everywhere (braking figures aside, NaN only while still), and, J being square, the
    inertia-only measure |det(J M^-1 T)| and the capability's volume 2^6 |det(J M^-1 T)| are
    smaller in water, where M gains the (positive semi-definite) added mass (paper, Section
    IV): the determinant oracle computed here from J and M. `low`, `high`: the joints' range
    (the Bravo 7's limits on joints 2, 3, 5)."""
    arm = load_urdf_arm(urdf, hydro, warn=lambda line: None)
    assert arm.task_space == ('x', 'y', 'z', 'rx', 'ry', 'rz') and arm.dof == 6
    rng = np.random.default_rng(21)
    q = rng.uniform(low, high, (20, 6))
    qd = rng.uniform(-0.5, 0.5, (20, 6))
    batch = evaluate(arm, q, qd)
    tau = np.diag([j.effort_limit for j in arm.joints])
    for k in range(20):
        sample = batch.sample(k)
        assert not [f for f in sample.fields if 'deceleration' not in f
                    and not np.isfinite(sample.view(f)).all()]
        dets = {}
        for medium in ('water', 'air'):
            terms = sample.media[medium]
            dets[medium] = abs(np.linalg.det(sample.J @ np.linalg.solve(terms.M, tau)))
            assert terms.ellipsoid('inertia_only').measure == pytest.approx(dets[medium],
                                                                            rel=1e-9)
            assert terms.capability.volume == pytest.approx(2 ** 6 * dets[medium], rel=1e-9)
            assert terms.capability.guaranteed_angular_acceleration is not None
            assert np.isfinite(terms.capability.guaranteed_angular_acceleration)
        assert dets['water'] < dets['air']
        assert np.all(np.linalg.eigvalsh(sample.media['water'].M - sample.media['air'].M)
                      > -1e-12)


def test_oberon7_pose_hydro_is_oberon7_hydro_with_the_full_pose():
    """The six-row variant differs from the reviewed file by arm.task_space only."""
    with open(OBERON7_HYDRO) as stream:
        plain = yaml.safe_load(stream)
    with open(OBERON7_POSE_HYDRO) as stream:
        pose = yaml.safe_load(stream)
    assert pose['arm'].pop('task_space') == ['x', 'y', 'z', 'rx', 'ry', 'rz']
    assert pose == plain
    six = load_urdf_arm(OBERON7, OBERON7_POSE_HYDRO, warn=lambda line: None)
    three = load_urdf_arm(OBERON7, OBERON7_HYDRO, warn=lambda line: None)
    assert three.task_space == ('x', 'y', 'z')
    q, qd = np.array([0.3, 0.5, -1.0, 0.2, 0.5, -0.4]), np.array([0.1, -0.2, 0.3, 0.0, 0.2, 0.4])
    a, b = evaluate(six, q, qd), evaluate(three, q, qd)
    np.testing.assert_array_equal(a.J[:3], b.J)


def _readme_section(title):
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as stream:
        text = stream.read()
    start = text.index(f'\n## {title}\n')
    return text[start:text.index('\n## ', start + 1)]


# The README's orientation figures: command -> water (turn, move), air (turn, move), as written
# there (3 significant figures); None where the section quotes no figure (or the task has no
# angular rows: then the JSON has null).
README_FIGURES = {
    'uwarm-manip evaluate --urdf config/urdf/oberon7.urdf --hydro '
    'config/urdf/oberon7_pose_hydro.yaml --q 0,0.5,-1,0,0.5,0 --qd 0,0,0,0,0,0':
        (('16.8', '2.76'), ('56.8', '8.31')),
    'uwarm-manip evaluate --urdf config/urdf/oberon7.urdf --hydro '
    'config/urdf/oberon7_pose_hydro.yaml --q 0,0.5,-1,0,0.5,0 --qd 0,0,0,0,0,0 '
    '--current 0,0.5,0': (('16.0', '2.64'), ('56.8', '8.31')),
    'uwarm-manip evaluate --urdf config/urdf/oberon7.urdf --hydro config/urdf/oberon7_hydro.yaml '
    '--q 0,0.5,-1,0,0.5,0 --qd 0,0,0,0,0,0': ((None, '13.5'), (None, None)),
    'uwarm-manip evaluate --urdf config/urdf/bravo7.urdf --hydro config/urdf/bravo7_hydro.yaml '
    '--q 0,2,2,0,2,0 --qd 0,0,0,0,0,0': (('69.4', '23.0'), ('101', '25.4')),
    'uwarm-manip evaluate --urdf config/urdf/bravo7.urdf --hydro config/urdf/bravo7_hydro.yaml '
    '--q 0,2,2,0,2,0 --qd 0,0,0,0,0,0 --current 0,0.5,0':
        (('66.8', '22.1'), ('101', '25.4')),
}


def _three_digits(value, written):
    """`value` rounds to `written` (three significant figures)."""
    return abs(value - float(written)) <= 0.5 * 10.0 ** (np.floor(np.log10(float(written))) - 2)


def test_readme_orientation_figures_are_what_its_commands_print(capsys, monkeypatch):
    """Every `uwarm-manip evaluate` line of the README's orientation section, run with --json
    from the repository root, gives the figures the section quotes, in their units."""
    from uwarm_manip.apps.cli import main
    section = _readme_section("The tool's orientation")
    commands = [line.strip() for line in section.splitlines()
                if line.strip().startswith('uwarm-manip evaluate')]
    assert sorted(commands) == sorted(README_FIGURES)
    monkeypatch.chdir(ROOT)
    for command, expected in README_FIGURES.items():
        assert main(command.split()[1:] + ['--json']) == 0
        out = json.loads(capsys.readouterr().out)
        for medium, written in zip(('water', 'air'), expected):
            capability = out['media'][medium]['capability']
            got = (capability['guaranteed_angular_acceleration'],
                   capability['guaranteed_acceleration'])
            if 'rx' not in out['task_space']:
                assert got[0] is None
            for value, text, unit in zip(got, written, ('rad/s²', 'm/s²')):
                if text is not None:
                    assert _three_digits(value, text), (command, medium, value, text)
                    assert f'{text} {unit}' in section, text
