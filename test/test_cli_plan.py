"""`uwarm-manip plan-check`: the verdict in words, the JSON layout of issue 22, exit codes
(0 feasible in water, 1 not, 2 bad input), the plot written whole or not at all, plans read
from a bag topic."""
import json
import os

import numpy as np
import oracles
import pytest
import yaml
from bag_fixtures import write_trajectory_bag

from uwarm_manip.apps.cli import main
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.inputs.plans import plan_from_data
from uwarm_manip.model.plan import check_plan

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROV = oracles.arm_path('rov_arm_6dof.yaml')
EXAMPLE = os.path.join(ROOT, 'config', 'plans', 'rov_arm_6dof_sweep.yaml')
MEDIUM_KEYS = {'tau', 'torque_ratio', 'feasible', 'first_violation', 'worst', 'slowdown',
               'guaranteed_acceleration', 'scaled_measure', 'lowest_guaranteed_acceleration',
               'lowest_scaled_measure'}


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_the_example_is_feasible_in_still_water_and_not_in_a_current(capsys):
    code, out, _ = _run(capsys, 'plan-check', EXAMPLE, '--arm', ROV)
    assert code == 0
    assert 'feasible in water and in air' in out
    code, out, _ = _run(capsys, 'plan-check', EXAMPLE, '--arm', ROV, '--current', '0.5,0,0')
    assert code == 1
    first = out.splitlines()[0]
    assert 'feasible in air, not in water: joint shoulder_yaw_joint at t = ' in first
    assert '% of its limit; run it 1.09x slower' in first


def test_json_holds_the_library_numbers(capsys):
    code, out, _ = _run(capsys, 'plan-check', EXAMPLE, '--arm', ROV, '--current', '0.5,0,0',
                        '--dt', '0.02', '--json')
    assert code == 1
    record = json.loads(out)
    assert set(record['samples']) == {'time', 'q', 'qd', 'qdd'}
    assert set(record['media']) == {'water', 'air'}
    for part in record['media'].values():
        assert set(part) >= MEDIUM_KEYS
    arm = load_arm(ROV)
    with open(EXAMPLE) as f:
        plan = plan_from_data(yaml.safe_load(f), arm)
    check = check_plan(arm, plan, current=[0.5, 0, 0], dt=0.02)
    np.testing.assert_array_equal(record['samples']['time'], check.time)
    water = record['media']['water']
    np.testing.assert_array_equal(water['tau'], check.media['water'].tau)
    assert water['slowdown'] == check.media['water'].slowdown
    assert water['feasible'] is False and record['media']['air']['feasible'] is True
    assert water['first_violation']['joint'] == 'shoulder_yaw_joint'
    assert water['first_violation']['ratio'] > 1.0


def test_plot_is_written_and_a_bad_target_is_refused_before_any_work(capsys, tmp_path):
    target = tmp_path / 'plan.png'
    code, _, _ = _run(capsys, 'plan-check', EXAMPLE, '--arm', ROV, '--plot', str(target))
    assert code == 0
    assert target.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert sorted(os.listdir(tmp_path)) == ['plan.png']          # no temporaries left
    code, _, err = _run(capsys, 'plan-check', EXAMPLE, '--arm', ROV, '--plot',
                        str(tmp_path / 'missing' / 'x.png'))
    assert code == 2 and '--plot' in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize('change, field', [
    (lambda d: d['joint_names'].__setitem__(0, 'gripper'), 'unknown joint(s) gripper'),
    (lambda d: d['points'][1].__setitem__('time_from_start', 0.0), 'points[1].time_from_start'),
    (lambda d: d['points'][2]['positions'].__setitem__(1, float('nan')),
     'points[2].positions: NaN'),
    (lambda d: d['points'][0]['velocities'].pop(), 'points[0].velocities: 5 values'),
    (lambda d: d.__setitem__('extra', 1), 'unknown key(s) extra'),
])
def test_a_bad_plan_file_exits_2_with_one_line_naming_the_field(capsys, tmp_path, change, field):
    with open(EXAMPLE) as f:
        data = yaml.safe_load(f)
    change(data)
    path = tmp_path / 'bad.json'
    path.write_text(json.dumps(data))
    code, out, err = _run(capsys, 'plan-check', str(path), '--arm', ROV)
    assert code == 2 and not out
    assert field in err and str(path) in err and len(err.strip().splitlines()) == 1


def test_bad_options_exit_2(capsys):
    for argv in (['--dt', '0'], ['--current', '1,2'], ['--gravity', 'x']):
        code, _, err = _run(capsys, 'plan-check', EXAMPLE, '--arm', ROV, *argv)
        assert code == 2 and argv[0] in err
    code, _, err = _run(capsys, 'plan-check', '/nonexistent/plan.yaml', '--arm', ROV)
    assert code == 2 and 'plan.yaml' in err


def recorded_plans():
    """Three plans as a bag would hold them: the example (feasible), the same path 2.5 times
    faster (not feasible in water), one with a joint the arm does not have (refused)."""
    with open(EXAMPLE) as f:
        good = yaml.safe_load(f)
    fast = yaml.safe_load(yaml.safe_dump(good))
    for p, t in zip(fast['points'], (0.0, 0.3, 0.6)):
        p['time_from_start'] = t
        p['velocities'] = [v * 2.5 for v in p['velocities']]
    unknown = yaml.safe_load(yaml.safe_dump(good))
    unknown['joint_names'][0] = 'jaw'
    return [good, fast, unknown]


def test_every_plan_of_a_bag_topic_is_checked(capsys, tmp_path):
    bag = tmp_path / 'plans.mcap'
    write_trajectory_bag(bag, recorded_plans(), '/arm_controller/joint_trajectory')
    code, out, _ = _run(capsys, 'plan-check', str(bag), '--arm', ROV, '--topic',
                        '/arm_controller/joint_trajectory', '--json')
    assert code == 1
    records = json.loads(out)['plans']
    assert len(records) == 3
    assert records[0]['media']['water']['feasible'] is True
    assert records[1]['media']['water']['feasible'] is False
    assert 'unknown joint(s) jaw' in records[2]['refused']
    code, _, err = _run(capsys, 'plan-check', str(bag), '--arm', ROV, '--topic', '/nope')
    assert code == 2 and '/nope' in err
