"""`uwarm-manip evaluate`: JSON layout of issue 2, numbers equal to the library's, exit code 2
with a one-line message for bad arguments. A few real subprocess runs of the console script,
the rest in-process through `uwarm_manip.apps.cli.main`."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import oracles
import pytest

from uwarm_manip.apps.cli import main
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import evaluate

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAPER = oracles.arm_path('paper_2link.yaml')
ROV = oracles.arm_path('rov_arm_6dof.yaml')
TOP_KEYS = {'ee_position', 'J', 'Jdot_qd', 'kinematic_measure', 'media'}
MEDIUM_KEYS = {'M', 'C', 'D', 'G', 'F', 'bias', 'inertia_only', 'scaled', 'shifted',
               'capability'}
CAPABILITY_KEYS = {'center', 'generators', 'guaranteed_acceleration', 'volume',
                   'max_deceleration', 'guaranteed_angular_acceleration',
                   'max_angular_deceleration'}
OPTIONAL_KEYS = {'guaranteed_acceleration', 'max_deceleration',
                 'guaranteed_angular_acceleration', 'max_angular_deceleration'}
ELLIPSOID_KEYS = {'measure', 'semi_axes', 'axes', 'center', 'saturated'}


def _command():
    script = os.path.join(os.path.dirname(sys.executable), 'uwarm-manip')
    return [script] if os.path.exists(script) else [sys.executable, '-m', 'uwarm_manip.apps.cli']


def _run(*args):
    env = dict(os.environ)     # PYTHONPATH: the package under test (test/conftest.py)
    return subprocess.run(_command() + ['evaluate', *args], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=60)


def _join(values):
    return ','.join(repr(float(v)) for v in values)


def _check_json_against_library(data, result):
    assert set(data) >= TOP_KEYS
    assert set(data['media']) == {'water', 'air'}
    np.testing.assert_array_equal(data['ee_position'], result.ee_position)
    np.testing.assert_array_equal(data['J'], result.J)
    np.testing.assert_array_equal(data['Jdot_qd'], result.Jdot_qd)
    assert data['kinematic_measure'] == float(result.kinematic_measure)
    for medium, record in data['media'].items():
        terms = result.media[medium]
        assert set(record) >= MEDIUM_KEYS
        for key in ('M', 'C', 'D', 'G', 'F', 'bias'):
            np.testing.assert_array_equal(record[key], getattr(terms, key))
        capability = record['capability']
        assert set(capability) == CAPABILITY_KEYS
        for key in CAPABILITY_KEYS - OPTIONAL_KEYS:
            np.testing.assert_array_equal(capability[key], getattr(terms.capability, key))
        for key in OPTIONAL_KEYS:             # null where absent (None in the library)
            assert capability[key] == getattr(terms.capability, key), key
        for kind in ('inertia_only', 'scaled', 'shifted'):
            ellipsoid, expected = record[kind], terms.ellipsoid(kind)
            assert set(ellipsoid) >= ELLIPSOID_KEYS
            assert ellipsoid['measure'] == float(expected.measure)
            assert ellipsoid['saturated'] is bool(expected.saturated)
            np.testing.assert_array_equal(ellipsoid['semi_axes'], expected.semi_axes)
            np.testing.assert_array_equal(ellipsoid['center'], expected.center)
            axes = np.array(ellipsoid['axes'])
            np.testing.assert_array_equal(axes, expected.axes)
            np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0, rtol=1e-12)
            assert axes.shape == (len(ellipsoid['semi_axes']), len(ellipsoid['center']))


def test_console_script_json_equals_library_with_current():
    q, qd, current = [0.3, -0.5, 0.9, 0.2, -0.7, 0.4], [0.5, -0.2, 0.3, 0.9, -0.4, 0.1], \
        [0.2, -0.1, 0.05]
    run = _run('--arm', ROV, '--q', _join(q), '--qd', _join(qd), '--current', _join(current),
               '--json')
    assert run.returncode == 0, run.stderr
    data = json.loads(run.stdout)
    result = evaluate(load_arm(ROV), np.array(q), np.array(qd), current=current)
    _check_json_against_library(data, result)
    assert data['media']['water']['D'] != data['media']['air']['D']


def test_console_script_table_and_bad_joint_count():
    run = _run('--arm', PAPER, '--q', '0.3,0.5', '--qd', '0.7,0.7')
    assert run.returncode == 0, run.stderr
    assert 'water' in run.stdout and 'air' in run.stdout and 'scaled measure' in run.stdout
    run = _run('--arm', PAPER, '--q', '0.3,0.5,0.1', '--qd', '0.7,0.7')
    assert run.returncode == 2 and run.stdout == ''
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and '--q' in lines[0] and '2 joints' in lines[0] and 'got 3' in lines[0]


def test_in_process_json_equals_library(capsys):
    q, qd = [0.4, -1.1], [0.7, -0.7]
    assert main(['evaluate', '--arm', PAPER, '--q', _join(q), '--qd', _join(qd), '--json']) == 0
    data = json.loads(capsys.readouterr().out)
    _check_json_against_library(data, evaluate(load_arm(PAPER), np.array(q), np.array(qd)))


def test_six_row_task_json_and_table(capsys):
    """The pose arm (x, y, z, rx, ry, rz): every figure in the JSON as the library has it (the
    angular braking figure a number while the wrist turns, null while the arm is still), and
    the table's capability rows for both kinds."""
    pose = oracles.arm_path('rov_arm_6dof_pose.yaml')
    q, qd = [0.1, 0.5, -0.9, 0.2, 0.6, -0.3], [0.0, 0.0, 0.0, 0.0, 0.0, 0.8]
    assert main(['evaluate', '--arm', pose, '--q', _join(q), '--qd', _join(qd), '--json']) == 0
    data = json.loads(capsys.readouterr().out)
    _check_json_against_library(data, evaluate(load_arm(pose), np.array(q), np.array(qd)))
    assert data['task_space'] == ['x', 'y', 'z', 'rx', 'ry', 'rz']
    capability = data['media']['water']['capability']
    assert capability['max_angular_deceleration'] > 0
    assert capability['guaranteed_angular_acceleration'] is not None
    assert main(['evaluate', '--arm', pose, '--q', _join(q), '--qd', _join([0.0] * 6)]) == 0
    table = capsys.readouterr().out
    assert 'task space x, y, z, rx, ry, rz' in table
    assert 'capability guaranteed angular acceleration' in table
    assert 'undefined (tool not turning)' in table and 'undefined (tool still)' in table


def test_negative_leading_value_is_accepted(capsys):
    """`--q -0.4,1.1` (a negative first joint angle, the paper's sweep has q1 < 0) must parse:
    argparse only treats '-0.4'-like tokens as values, not '-0.4,1.1'."""
    q, qd = [-0.4, 1.1], [-0.7, -0.7]
    assert main(['evaluate', '--arm', PAPER, '--q', _join(q), '--qd', _join(qd), '--json']) == 0
    data = json.loads(capsys.readouterr().out)
    _check_json_against_library(data, evaluate(load_arm(PAPER), np.array(q), np.array(qd)))
    assert main(['evaluate', '--arm', PAPER, '--q=-0.4,1.1', '--qd=-0.7,-0.7', '--json']) == 0
    assert json.loads(capsys.readouterr().out) == data


def test_paper_drag_option_and_saturated_table(capsys, tmp_path):
    q, qd = [0.4, 1.1], [0.7, 0.7]
    assert main(['evaluate', '--arm', PAPER, '--q', _join(q), '--qd', _join(qd), '--json',
                 '--drag', 'paper']) == 0
    data = json.loads(capsys.readouterr().out)
    paper = evaluate(load_arm(PAPER), np.array(q), np.array(qd), drag='paper')
    np.testing.assert_array_equal(data['media']['water']['D'], paper.media['water'].D)
    weak = tmp_path / 'weak.yaml'
    weak.write_text(Path(PAPER).read_text().replace('effort_limit: 1500.0', 'effort_limit: 10.0'))
    assert main(['evaluate', '--arm', str(weak), '--q', '0.2,0.3', '--qd', '0,0']) == 0
    assert 'SATURATED' in capsys.readouterr().out


@pytest.mark.parametrize('args, words', [
    (['--q', '0.1', '--qd', '0,0'], ['--q', '2 joints', 'got 1']),
    (['--q', '0.1,0.2', '--qd', '0,0,0'], ['--qd', '2 joints', 'got 3']),
    (['--q', 'a,b', '--qd', '0,0'], ['--q', 'numbers', "'a,b'"]),
    (['--q', '0.1,0.2', '--qd', '0,zero'], ['--qd', 'numbers']),
    (['--q', '', '--qd', '0,0'], ['--q', 'numbers']),
    (['--q', '0.1,0.2', '--qd', '0,0', '--current', '1,2'], ['--current', '3 values']),
    (['--q', '0.1,0.2', '--qd', '0,0', '--current', 'x,y,z'], ['--current', 'numbers']),
    (['--q', 'nan,0.2', '--qd', '0,0'], ['--q']),
    (['--q', '0.1,0.2', '--qd', 'inf,0'], ['--qd']),
    (['--q', '0.1,0.2', '--qd', '0,0', '--current', '0,1e999,0'], ['--current']),
    # finite, but beyond the core's bounds: its StateError, named by option (issue 23)
    (['--q', '1e155,0', '--qd', '0,0'], ['--q: q holds 1e+155', 'bound']),
    (['--q', '0,0', '--qd', '0,-1e155'], ['--qd: qd holds -1e+155', 'bound']),
    (['--q', '0,0', '--qd', '0,0', '--current', '1e155,0,0'], ['--current: current', 'm/s']),
    (['--q', '0,0', '--qd', '0,0', '--gravity', '0,0,1e155'], ['--gravity: gravity']),
    (['--q', '0,0', '--qd', '0,0', '--base-twist', '0,0,0,0,0,1e155'],
     ['--base-twist: base_twist']),
    (['--q', '0,0', '--qd', '0,0', '--base-accel', '1e155,0,0,0,0,0'],
     ['--base-accel: base_accel']),
])
def test_bad_numbers_exit_2_with_one_line(capsys, args, words):
    assert main(['evaluate', '--arm', PAPER] + args) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith('uwarm-manip evaluate: error: ')
    for word in words:
        assert word in lines[0], lines[0]


def test_console_script_gives_a_model_refusal_as_one_line_not_a_traceback():
    process = _run('--arm', PAPER, '--q', '0,0', '--qd', '0,0', '--current', '1e155,0,0')
    assert process.returncode == 2 and process.stdout == ''
    assert process.stderr.splitlines() == [
        "uwarm-manip evaluate: error: --current: current holds 1e+155, beyond the model's "
        "bound of +-100 m/s (no arm operates there)"]


def test_a_model_error_no_handler_names_still_exits_2_with_one_line(capsys, monkeypatch):
    from uwarm_manip.apps import cli
    from uwarm_manip.model.errors import ModelBuildError

    def refuse(*args, **kwargs):
        raise ModelBuildError('the core holds at most 12 joints, got 13')
    monkeypatch.setattr(cli, 'evaluate', refuse)
    assert main(['evaluate', '--arm', PAPER, '--q', '0,0', '--qd', '0,0']) == 2
    assert capsys.readouterr().err.splitlines() == [
        'uwarm-manip evaluate: error: the core holds at most 12 joints, got 13']


def test_missing_and_bad_arm_files_exit_2(capsys, tmp_path):
    missing = tmp_path / 'no_such_arm.yaml'
    assert main(['evaluate', '--arm', str(missing), '--q', '0,0', '--qd', '0,0']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(missing) in err[0] and 'cannot read' in err[0]
    bad = tmp_path / 'bad.yaml'
    bad.write_text(Path(PAPER).read_text().replace('radius: 0.1 ', 'radius: -0.1 ', 1))
    assert main(['evaluate', '--arm', str(bad), '--q', '0,0', '--qd', '0,0']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0]
    assert 'joints[0].link.cylinder.radius' in err[0] and 'positive' in err[0]


def test_missing_required_argument_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(['evaluate', '--arm', PAPER, '--q', '0,0'])
    assert info.value.code == 2
    assert '--qd' in capsys.readouterr().err


def test_vehicle_options_reach_the_model_and_still_tool_is_null_not_nan(capsys):
    q, qd = [0.3, 0.5], [0.0, 0.0]
    twist, accel, gravity = [0.5, 0.0, 0.0, 0.0, 0.0, 0.2], [-1.0, 0.3, 0.0, 0.0, 0.0, 0.1], \
        [0.0, -9.7, 1.4]
    assert main(['evaluate', '--arm', PAPER, '--q', _join(q), '--qd', _join(qd), '--json',
                 '--base-twist', _join(twist), '--base-accel', _join(accel),
                 '--gravity', _join(gravity)]) == 0
    text = capsys.readouterr().out
    assert 'NaN' not in text and 'Infinity' not in text
    data = json.loads(text)
    result = evaluate(load_arm(PAPER), np.array(q), np.array(qd), base_twist=twist,
                      base_accel=accel, gravity=gravity)
    _check_json_against_library(data, result)
    assert data['base_twist'] == twist and data['base_accel'] == accel
    assert data['gravity'] == gravity
    assert data['media']['water']['capability']['max_deceleration'] is None
    assert main(['evaluate', '--arm', PAPER, '--q', '0,0', '--qd', '0,0', '--base-twist',
                 '1,2,3']) == 2
    assert '--base-twist: expected 6 values' in capsys.readouterr().err
