"""URDF route == D-H route: the same physical arm through config/urdf/* (or a URDF generated from
a random D-H arm) gives the same M, C qd, D, G, J, Jdot qd and ellipsoids to round-off; the
shipped URDFs are what scripts/dh_to_urdf.py writes and put the tip where the D-H files say."""
import importlib.util
import json
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from uwarm_manip import evaluate, load_arm
from uwarm_manip.apps.cli import main
from uwarm_manip.description.urdf import load_urdf_arm, read_urdf
from uwarm_manip.model.evaluation import ELLIPSOIDS, MEDIA

# Random arms have random inertias and COMs: the plausibility warnings are expected here.
pytestmark = pytest.mark.filterwarnings(
    'ignore::uwarm_manip.description.load_warnings.DescriptionWarning')

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ARMS = ('paper_2link', 'rov_arm_6dof')
RTOL = 1e-10          # relative to each quantity's largest entry; round-off is ~1e-15


def _generator():
    spec = importlib.util.spec_from_file_location(
        'dh_to_urdf', os.path.join(ROOT, 'scripts', 'dh_to_urdf.py'))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def shipped(stem):
    return (load_arm(os.path.join(ROOT, 'config', 'arms', f'{stem}.yaml')),
            load_urdf_arm(os.path.join(ROOT, 'config', 'urdf', f'{stem}.urdf'),
                          os.path.join(ROOT, 'config', 'urdf', f'{stem}_hydro.yaml')))


def close(a, b, what):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, what
    scale = max(1.0, float(np.abs(a).max(initial=0.0)))
    error = float(np.abs(a - b).max(initial=0.0))
    assert error <= RTOL * scale, f'{what}: differs by {error:.3g} (scale {scale:.3g})'


def shape_matrix(ellipsoid):
    """sum_k s_k^2 u_k u_k^T: the ellipsoid as a quadratic form (sign-free in the axes)."""
    return np.einsum('...ki,...k,...kj->...ij', ellipsoid.axes, ellipsoid.semi_axes ** 2,
                     ellipsoid.axes)


def assert_same_evaluation(ea, eb):
    assert ea.joint_names == eb.joint_names and ea.task_space == eb.task_space
    for name in ('ee_position', 'J', 'Jdot_qd', 'kinematic_measure'):
        close(getattr(ea, name), getattr(eb, name), name)
    for medium in MEDIA:
        ma, mb = ea.media[medium], eb.media[medium]
        for name in ('M', 'C', 'D', 'G', 'bias'):
            close(getattr(ma, name), getattr(mb, name), f'{medium} {name}')
        for kind in ELLIPSOIDS:
            xa, xb = ma.ellipsoid(kind), mb.ellipsoid(kind)
            where = f'{medium} {kind}'
            np.testing.assert_array_equal(xa.saturated, xb.saturated, where)
            for name in ('measure', 'semi_axes', 'center', 'torque_margin'):
                close(getattr(xa, name), getattr(xb, name), f'{where} {name}')
            close(shape_matrix(xa), shape_matrix(xb), f'{where} shape')
            # axes themselves, up to sign (both SVDs of the same matrix to round-off)
            dots = np.abs(np.einsum('...ki,...ki->...k', xa.axes, xb.axes))
            separated = np.abs(np.diff(xa.semi_axes, axis=-1)).min(-1) > 1e-6 * (
                1.0 + xa.semi_axes.max(-1))
            close(dots[separated], np.ones_like(dots[separated]), f'{where} axes')


def random_states(rng, dof, count):
    q = rng.uniform(-np.pi, np.pi, (count, dof))
    qd = rng.normal(0.0, 1.0, (count, dof))
    current = rng.normal(0.0, 0.5, (count, 3))
    return q, qd, current


@pytest.mark.parametrize('stem', ARMS)
def test_shipped_urdf_equals_dh_arm_over_random_states(stem):
    dh, urdf = shipped(stem)
    rng = np.random.default_rng(6)
    q, qd, current = random_states(rng, dh.dof, 300)
    assert_same_evaluation(evaluate(dh, q, qd), evaluate(urdf, q, qd))
    assert_same_evaluation(evaluate(dh, q, qd, current=current),
                           evaluate(urdf, q, qd, current=current))
    assert_same_evaluation(evaluate(dh, q, qd, drag='paper'),
                           evaluate(urdf, q, qd, drag='paper'))


def test_the_comparison_sees_a_small_difference(tmp_path):
    """The equivalence check is not vacuous: link 2 of the URDF made 1e-6 heavier is caught."""
    dh, _ = shipped('paper_2link')
    text = Path(os.path.join(ROOT, 'config', 'urdf', 'paper_2link.urdf')).read_text()
    head, tail = text.rsplit('<mass value="', 1)
    mass = float(tail.split('"', 1)[0])
    heavier = f'{head}<mass value="{mass * (1 + 1e-6)!r}{tail[tail.index(chr(34)):]}'
    assert heavier.count('<mass value=') == 2 and heavier != text
    path = tmp_path / 'heavier.urdf'
    path.write_text(heavier)
    urdf = load_urdf_arm(str(path), os.path.join(ROOT, 'config', 'urdf', 'paper_2link_hydro.yaml'))
    q, qd, _ = random_states(np.random.default_rng(0), 2, 20)
    with pytest.raises(AssertionError, match='differs'):
        assert_same_evaluation(evaluate(dh, q, qd), evaluate(urdf, q, qd))


@pytest.mark.parametrize('stem', ARMS)
def test_shipped_arm_header_and_limits(stem):
    dh, urdf = shipped(stem)
    assert urdf.name == dh.name and urdf.base_frame == dh.base_frame
    np.testing.assert_array_equal(urdf.gravity, dh.gravity)
    np.testing.assert_array_equal(urdf.current, dh.current)
    assert urdf.fluid_density == dh.fluid_density and urdf.task_space == dh.task_space
    assert [j.effort_limit for j in urdf.joints] == [j.effort_limit for j in dh.joints]
    assert [j.type for j in urdf.joints] == [j.type for j in dh.joints]
    total = sum(j.link.mass for j in dh.joints)
    assert sum(j.link.mass for j in urdf.joints) == pytest.approx(total, rel=1e-14)
    volume = sum(j.link.volume for j in dh.joints)
    assert sum(j.link.volume for j in urdf.joints) == pytest.approx(volume, rel=1e-14)


def test_zero_pose_by_hand():
    """Tip positions at q = 0 written down from the D-H tables (config/arms comments):
    paper arm straight along x, 2 m; ROV arm 0.05 + 0.42 + 0.35 + 0.12 + 0.08 = 1.02 m out,
    0.15 + 0.05 = 0.20 m up."""
    expected = {'paper_2link': [2.0, 0.0, 0.0], 'rov_arm_6dof': [1.02, 0.0, 0.20]}
    for stem, tip in expected.items():
        _, urdf = shipped(stem)
        result = evaluate(urdf, np.zeros(urdf.dof), np.zeros(urdf.dof))
        np.testing.assert_allclose(result.ee_position, tip, rtol=0, atol=1e-12)
    # and the URDF joint origins of the ROV arm, read off the file
    robot = read_urdf(os.path.join(ROOT, 'config', 'urdf', 'rov_arm_6dof.urdf'))
    origins = [robot.joints[name].origin[:3, 3] for name in (
        'shoulder_yaw_joint', 'shoulder_pitch_joint', 'elbow_pitch_joint', 'forearm_roll_joint',
        'wrist_pitch_joint', 'wrist_roll_joint', 'rov_arm_6dof_tip_joint')]
    # d1 up; a1 out; a2 along the upper arm; a3 and then d4 along the rotated z3 (= -y of link 3
    # after alpha3 = pi/2); nothing for the wrist centre; d6 along z5 (= -y5); tip at the flange
    hand = [[0, 0, 0.15], [0.05, 0, 0], [0.42, 0, 0], [0.05, -0.35, 0], [0, 0, 0],
            [0, -0.12, 0], [0, 0, 0]]
    np.testing.assert_allclose(origins, hand, rtol=0, atol=1e-15)


def test_shipped_files_are_what_the_generator_writes(tmp_path):
    generator = _generator()
    for stem in ARMS:
        written = generator.convert(os.path.join(ROOT, 'config', 'arms', f'{stem}.yaml'),
                                    str(tmp_path))
        for path in written:
            with open(path, encoding='utf-8') as fresh, open(
                    os.path.join(ROOT, 'config', 'urdf', os.path.basename(path)),
                    encoding='utf-8') as committed:
                assert fresh.read() == committed.read(), f'{path}: run scripts/dh_to_urdf.py'
    assert not [p for p in os.listdir(tmp_path) if p.endswith('.tmp')]


def _random_dh_document(rng, kinds):
    """A random D-H arm file: general placements, full inertia tensors, two cylinders of
    different cd per link (-> the hydro file's cylinders override) and every added-mass form."""
    joints = []
    for i, kind in enumerate(kinds):
        rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        inertia = rotation @ np.diag(rng.uniform(0.01, 0.2, 3)) @ rotation.T
        root = rng.normal(size=(6, 6))
        added = [{'ratio': 0.25}, {'strip': {'ca': 0.8}},
                 {'matrix': (root @ root.T).tolist()}][i % 3]
        joints.append({
            'name': f'j{i}', 'type': kind, 'effort_limit': float(rng.uniform(20, 200)),
            'dh': {k: float(rng.uniform(-0.6, 0.6)) for k in ('a', 'd')}
            | {k: float(rng.uniform(-np.pi, np.pi)) for k in ('alpha', 'theta')},
            'link': {'mass': float(rng.uniform(0.5, 5)), 'com': rng.normal(0, 0.2, 3).tolist(),
                     'inertia': inertia.tolist(), 'volume': float(rng.uniform(0, 3e-3)),
                     'cob': rng.normal(0, 0.2, 3).tolist(), 'added_mass': added,
                     'cylinders': [{'from': rng.normal(0, 0.3, 3).tolist(),
                                    'to': rng.normal(0, 0.3, 3).tolist(),
                                    'radius': float(rng.uniform(0.02, 0.08)), 'cd': cd}
                                   for cd in (0.9, 1.2)]}})
    return {'arm': {'name': 'random_arm', 'base_frame': 'base', 'gravity': [0.3, -1.0, -9.7],
                    'tool': rng.normal(0, 0.1, 3).tolist()},
            'fluid': {'density': 1025.0, 'current': [0.2, -0.1, 0.05]}, 'joints': joints}


@pytest.mark.parametrize('seed,kinds', [
    (1, ('revolute', 'prismatic', 'revolute', 'revolute')),
    (2, ('prismatic', 'revolute', 'revolute', 'prismatic', 'revolute')),
])
def test_generated_urdf_of_random_dh_arm_is_equivalent(tmp_path, seed, kinds):
    rng = np.random.default_rng(seed)
    arm_path = tmp_path / 'random_arm.yaml'
    arm_path.write_text(yaml.safe_dump(_random_dh_document(rng, kinds)))
    urdf_path, hydro_path = _generator().convert(str(arm_path), str(tmp_path))
    dh, urdf = load_arm(arm_path), load_urdf_arm(urdf_path, hydro_path)
    assert yaml.safe_load(Path(hydro_path).read_text())['links']['j0_link'].get('cylinders')
    q, qd, current = random_states(rng, dh.dof, 200)
    assert_same_evaluation(evaluate(dh, q, qd, current=current),
                           evaluate(urdf, q, qd, current=current))
    assert_same_evaluation(evaluate(dh, q, qd), evaluate(urdf, q, qd))


def test_cli_evaluate_urdf_gives_the_arm_file_numbers(capsys):
    common = ['--q', '0.3,-0.4,0.5,0.2,-0.7,1.1', '--qd', '0.5,-0.3,0.8,1.0,-0.6,0.4',
              '--current', '0.3,0.1,-0.2', '--json']
    assert main(['evaluate', '--arm', os.path.join(ROOT, 'config/arms/rov_arm_6dof.yaml')]
                + common) == 0
    by_dh = json.loads(capsys.readouterr().out)
    assert main(['evaluate', '--urdf', os.path.join(ROOT, 'config/urdf/rov_arm_6dof.urdf'),
                 '--hydro', os.path.join(ROOT, 'config/urdf/rov_arm_6dof_hydro.yaml')]
                + common) == 0
    by_urdf = json.loads(capsys.readouterr().out)

    def walk(a, b, where):
        if isinstance(a, dict):
            assert set(a) == set(b), where
            for key in a:
                walk(a[key], b[key], f'{where}.{key}')
        elif isinstance(a, list) and a and isinstance(a[0], str) or isinstance(a, (str, bool)):
            assert a == b, where
        elif a is None or b is None:       # an absent figure (no angular task rows): null
            assert a is None and b is None, where
        elif 'axes' not in where:          # axes: sign-free comparison is done above
            close(a, b, where)
    walk(by_dh, by_urdf, 'json')


@pytest.mark.parametrize('argv,message', [
    (['--urdf', 'config/urdf/paper_2link.urdf'], '--urdf needs --hydro'),
    (['--arm', 'config/arms/paper_2link.yaml', '--hydro', 'x.yaml'], '--hydro goes with --urdf'),
    (['--arm', 'config/arms/paper_2link.yaml', '--tip-link', 'link2'], '--tip-link goes with'),
    (['--arm', 'config/arms/paper_2link.yaml', '--urdf', 'config/urdf/paper_2link.urdf',
      '--hydro', 'config/urdf/paper_2link_hydro.yaml'], 'not both'),
    ([], 'give --arm FILE, or --urdf FILE --hydro FILE'),
    (['--urdf', 'config/urdf/paper_2link.urdf', '--hydro', 'config/urdf/paper_2link_hydro.yaml',
      '--tip-link', 'nope'], "tip_link 'nope' is not a link of robot 'paper_2link'"),
    (['--urdf', 'missing.urdf', '--hydro', 'config/urdf/paper_2link_hydro.yaml'],
     'missing.urdf: cannot read'),
])
def test_cli_arm_selection_errors(capsys, monkeypatch, argv, message):
    monkeypatch.chdir(ROOT)
    assert main(['evaluate', *argv, '--q', '0,0', '--qd', '0,0']) == 2
    err = capsys.readouterr().err
    assert message in err and err.count('\n') == 1, err


def test_cli_base_and_tip_link_select_a_shorter_chain(capsys, monkeypatch):
    """--tip-link link2 ends the chain at joint 2's axis: the tip is 1 m shorter."""
    monkeypatch.chdir(ROOT)
    args = ['evaluate', '--urdf', 'config/urdf/paper_2link.urdf',
            '--hydro', 'config/urdf/paper_2link_hydro.yaml', '--q', '0,0', '--qd', '0,0',
            '--json', '--tip-link']
    assert main(args + ['link2']) == 0
    np.testing.assert_allclose(json.loads(capsys.readouterr().out)['ee_position'], [1, 0, 0],
                               atol=1e-15)


def test_arm_options_helper_serves_any_sub_command():
    """add_arm_arguments + load_arm_from_args on a fresh parser (how replay / check use them)."""
    import argparse

    from uwarm_manip.apps.cli import add_arm_arguments, load_arm_from_args
    parser = argparse.ArgumentParser()
    add_arm_arguments(parser)
    args = parser.parse_args(['--urdf', os.path.join(ROOT, 'config/urdf/rov_arm_6dof.urdf'),
                              '--hydro', os.path.join(ROOT, 'config/urdf/rov_arm_6dof_hydro.yaml'),
                              '--tip-link', 'wrist_pitch_link'])
    arm = load_arm_from_args(args)
    assert arm.dof == 5 and arm.joint_names[-1] == 'wrist_pitch_joint'
    args = parser.parse_args(['--arm', os.path.join(ROOT, 'config/arms/paper_2link.yaml')])
    assert load_arm_from_args(args).joint_names == ('joint1', 'joint2')
