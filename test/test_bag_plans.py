"""Recorded plans beside a run (issue 22): `replay --plan-topic` and `review --plan-topic` check
every JointTrajectory of a bag as `check_plan` does, and a dive's report lists the infeasible
ones."""

import numpy as np
import oracles
import pytest
from bag_fixtures import write_trajectory_bag
from test_cli_plan import ROV, recorded_plans

from uwarm_manip.apps.cli import main
from uwarm_manip.apps.review import run_review
from uwarm_manip.bag.replay import replay
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.inputs.plans import plan_from_data
from uwarm_manip.model.plan import check_plan

PLAN_TOPIC = '/arm_controller/joint_trajectory'
ARM = load_arm(ROV)


@pytest.fixture(scope='module')
def dive(tmp_path_factory):
    path = tmp_path_factory.mktemp('plans') / 'dive.mcap'
    base = 1_700_000_000 * 10**9
    states = [(base + k * 10_000_000, ARM.joint_state_names,
               0.3 * np.sin(0.05 * k + np.arange(ARM.dof))) for k in range(200)]
    write_trajectory_bag(path, recorded_plans(), PLAN_TOPIC, states, first_ns=base + 500_000_000,
                         step_ns=500_000_000)
    return str(path)


def test_replay_checks_every_recorded_plan(dive):
    summary = replay(dive, ARM, plan_topic=PLAN_TOPIC, quiet=True, jobs=1)
    assert summary.samples == 200
    good, fast, unknown = summary.plans
    for outcome, data in ((good, recorded_plans()[0]), (fast, recorded_plans()[1])):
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
