"""Recorded plans beside a run (issue 22): `replay --plan-topic` and `review --plan-topic` check
every JointTrajectory of a bag as `check_plan` does, and a dive's report lists the infeasible
ones."""
import os

import numpy as np
import pytest
import yaml

import oracles
from test_cli_plan import EXAMPLE, ROV
from uwarm_manip.apps.cli import main
from uwarm_manip.apps.review import run_review
from uwarm_manip.bag.replay import replay
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.inputs.plans import plan_from_data
from uwarm_manip.model.plan import check_plan

PLAN_TOPIC = '/arm_controller/joint_trajectory'
ARM = load_arm(ROV)


def _plans():
    with open(EXAMPLE) as f:
        good = yaml.safe_load(f)
    fast = yaml.safe_load(yaml.safe_dump(good))
    for p, t in zip(fast['points'], (0.0, 0.3, 0.6)):
        p['time_from_start'] = t
        p['velocities'] = [v * 2.5 for v in p['velocities']]
    unknown = yaml.safe_load(yaml.safe_dump(good))
    unknown['joint_names'][0] = 'jaw'
    return [good, fast, unknown]


def _write_bag(path, plans):
    """An MCAP bag of 200 JointStates of the 6-joint arm at 100 Hz and `plans` (dicts of the
    JointTrajectory fields) on PLAN_TOPIC, one a second."""
    from pathlib import Path

    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    js, traj = types['sensor_msgs/msg/JointState'], types['trajectory_msgs/msg/JointTrajectory']
    point, duration = (types['trajectory_msgs/msg/JointTrajectoryPoint'],
                       types['builtin_interfaces/msg/Duration'])
    header, time = types['std_msgs/msg/Header'], types['builtin_interfaces/msg/Time']
    folder = Path(path).with_suffix('.dir')
    base = 1_700_000_000 * 10**9
    with Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        states = writer.add_connection('/joint_states', js.__msgtype__, typestore=store)
        trajectories = writer.add_connection(PLAN_TOPIC, traj.__msgtype__, typestore=store)
        for k in range(200):
            ns = base + k * 10_000_000
            q = 0.3 * np.sin(0.05 * k + np.arange(ARM.dof))
            msg = js(header=header(stamp=time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id=''),
                     name=list(ARM.joint_state_names), position=q, velocity=np.zeros(ARM.dof),
                     effort=np.zeros(0))
            writer.write(states, ns, store.serialize_cdr(msg, js.__msgtype__))
        for k, data in enumerate(plans):
            points = []
            for p in data['points']:
                t = p['time_from_start']
                seconds = t if not isinstance(t, dict) else t['sec'] + t['nanosec'] * 1e-9
                points.append(point(
                    positions=np.asarray(p['positions'], float),
                    velocities=np.asarray(p.get('velocities', []), float),
                    accelerations=np.asarray(p.get('accelerations', []), float),
                    effort=np.zeros(0),
                    time_from_start=duration(sec=int(seconds),
                                             nanosec=int(round((seconds % 1) * 1e9)))))
            msg = traj(header=header(stamp=time(sec=0, nanosec=0), frame_id=''),
                       joint_names=list(data['joint_names']), points=points)
            writer.write(trajectories, base + (k + 1) * 500_000_000,
                         store.serialize_cdr(msg, traj.__msgtype__))
    os.replace(folder / f'{folder.name}.mcap', path)
    for leftover in folder.iterdir():
        leftover.unlink()
    folder.rmdir()


@pytest.fixture(scope='module')
def dive(tmp_path_factory):
    path = tmp_path_factory.mktemp('plans') / 'dive.mcap'
    _write_bag(path, _plans())
    return str(path)


def test_replay_checks_every_recorded_plan(dive):
    summary = replay(dive, ARM, plan_topic=PLAN_TOPIC, quiet=True, jobs=1)
    assert summary.samples == 200
    good, fast, unknown = summary.plans
    for outcome, data in ((good, _plans()[0]), (fast, _plans()[1])):
        expected = check_plan(ARM, plan_from_data(data, ARM)).media
        assert outcome.feasible_water == expected['water'].feasible
        assert outcome.feasible_air == expected['air'].feasible
        assert outcome.slowdown == pytest.approx(expected['water'].slowdown, rel=1e-8)
    assert good.feasible_water and not fast.feasible_water
    assert unknown.feasible_water is None and 'unknown joint(s) jaw' in unknown.text
    assert [p.infeasible for p in summary.plans] == [False, True, True]


def test_replay_cli_reports_the_plans_beside_the_run(dive, capsys):
    assert main(['replay', dive, '--arm', ROV, '--plan-topic', PLAN_TOPIC, '--jobs', '1']) == 0
    out = capsys.readouterr().out
    assert f'3 plans on {PLAN_TOPIC}, 2 not feasible in water (or refused)' in out
    assert 'plan #1 (log time' in out and 'feasible neither in water nor in air' in out
    assert main(['replay', dive, '--arm', ROV, '--plan-topic', '/nope', '--jobs', '1']) == 2


def test_review_lists_a_dives_infeasible_plans(dive, tmp_path):
    out = tmp_path / 'review'
    result = run_review([dive], ARM, str(out), workers=1, plan_topic=PLAN_TOPIC)
    row = result.rows[0]
    assert row['status'] == 'ok'
    assert row['plans'] == 3 and row['infeasible_plans'] == 2
    lines = row['infeasible_plan_list'].splitlines()
    assert lines[0].startswith('plan #1 ') and lines[1].startswith('plan #2 ')
    report = (out / 'report.html').read_text()
    assert '3 recorded plans, 2 not feasible in water' in report
    assert 'unknown joint(s) jaw' in report
    summary = (out / 'summary.csv').read_text().splitlines()[0]
    assert 'infeasible_plans' in summary
    # the plans are part of a bag's inputs: reviewed again without them, it is evaluated anew
    again = run_review([dive], ARM, str(out), workers=1)
    assert again.evaluated == 1 and 'plans' not in again.rows[0]


def test_a_bag_without_the_plan_topic_has_no_plans_in_review(tmp_path):
    result = run_review([oracles.ARMS_DIR.replace('config/arms', 'bags') +
                         '/rov_arm_6dof_task.mcap'], ARM, str(tmp_path / 'r'), workers=1,
                        plan_topic=PLAN_TOPIC)
    assert result.rows[0]['plans'] == 0 and result.rows[0]['infeasible_plans'] == 0
