"""The monitor's plan checks (issue 22): a JointTrajectory on `plan_topic` is checked from the
latest JointState off the tick thread; its outputs equal the library's check; hostile plans are
refused in the diagnostics and the node goes on; a plan checked while 1 kHz JointStates flow
costs the tick thread nothing."""
import math
import threading
import time

import numpy as np
import oracles
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from test_node import Probe, running_monitor, spin_for, spin_until
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.inputs.plans import plan_from_data
from uwarm_manip.model.plan import check_plan

PREFIX = '/manipulability_monitor'
PLAN_TOPIC = '/arm_controller/joint_trajectory'
EXAMPLE = oracles.ARMS_DIR.replace('arms', 'plans') + '/rov_arm_6dof_sweep.yaml'
ARM = load_arm(oracles.arm_path('rov_arm_6dof.yaml'))
NAMES = list(ARM.joint_state_names)


class PlanProbe(Probe):
    """The monitor probe plus a JointTrajectory publisher and the plan outputs."""

    def __init__(self, topics, context=None, input_prefix=''):
        topics = dict(topics)
        topics.update({f'{PREFIX}/plan/feasible': 'std_msgs/msg/Bool',
                       f'{PREFIX}/plan/slowdown': 'std_msgs/msg/Float64',
                       f'{PREFIX}/plan/worst_torque_ratio': 'std_msgs/msg/Float64',
                       f'{PREFIX}/plan/path': 'visualization_msgs/msg/MarkerArray'})
        super().__init__(topics, context=context, input_prefix=input_prefix)
        self.plans = self.create_publisher(JointTrajectory, PLAN_TOPIC,
                                           QoSProfile(depth=10,
                                                      reliability=ReliabilityPolicy.RELIABLE))

    def plan_statuses(self):
        return [status for msg in self.received['/diagnostics'] for status in msg.status
                if status.name == f'{PREFIX}: plan']

    def connected(self, topics):
        return super().connected(topics) and self.plans.get_subscription_count() > 0


@pytest.fixture(scope='module')
def ros():
    yield from running_monitor([
        Parameter('arm_file', value='config/arms/rov_arm_6dof.yaml'),
        Parameter('plan_topic', value=PLAN_TOPIC),
        Parameter('rate_hz', value=100.0), Parameter('stale_timeout_s', value=30.0),
        Parameter('marker_rate_hz', value=10.0), Parameter('diagnostics_rate_hz', value=5.0)],
        probe_class=PlanProbe)


def _message(data):
    msg = JointTrajectory(joint_names=list(data['joint_names']))
    for p in data['points']:
        t = p['time_from_start']
        seconds = t['sec'] + t['nanosec'] * 1e-9 if isinstance(t, dict) else float(t)
        point = JointTrajectoryPoint(
            positions=[float(v) for v in p['positions']],
            velocities=[float(v) for v in p.get('velocities', [])],
            accelerations=[float(v) for v in p.get('accelerations', [])])
        point.time_from_start.sec = int(seconds)
        point.time_from_start.nanosec = int(round((seconds % 1.0) * 1e9))
        msg.points.append(point)
    return msg


def _example():
    with open(EXAMPLE) as f:
        return yaml.safe_load(f)


def _wait_report(executor, monitor, count, timeout=30.0):
    spin_until(executor, lambda: monitor.plans.checked + monitor.plans.refused >= count,
               timeout=timeout, what=f'plan report {count}')
    spin_for(executor, 0.3)          # its messages on their way to the probe


def test_a_plan_is_checked_as_the_library_checks_it(ros):
    executor, monitor, probe = ros
    probe.send(NAMES, [0.0, 0.3, -0.6, 0.0, 0.3, 0.0], [0.0] * 6)
    spin_for(executor, 0.3)
    before = monitor.plans.checked + monitor.plans.refused
    data = _example()
    # a plan that starts 0.5 s after it arrives: from the latest JointState
    for p in data['points']:
        t = p['time_from_start']
        p['time_from_start'] = (t['sec'] + t['nanosec'] * 1e-9 if isinstance(t, dict) else t) + 0.5
    probe.plans.publish(_message(data))
    _wait_report(executor, monitor, before + 1)
    report = monitor.plans.last
    expected = check_plan(ARM, plan_from_data(data, ARM), dt=0.01,
                          start=(np.array([0.0, 0.3, -0.6, 0.0, 0.3, 0.0]), np.zeros(6)),
                          current=ARM.current)
    water = expected.media['water']
    assert report.feasible == water.feasible
    assert report.slowdown == water.slowdown
    assert probe.last(f'{PREFIX}/plan/feasible').data == water.feasible
    assert probe.last(f'{PREFIX}/plan/slowdown').data == water.slowdown
    assert probe.last(f'{PREFIX}/plan/worst_torque_ratio').data == water.worst.ratio
    status = probe.plan_statuses()[-1]
    expected_level = DiagnosticStatus.OK if water.feasible else DiagnosticStatus.WARN
    assert status.level == expected_level
    values = {kv.key: kv.value for kv in status.values}
    assert values['start'] == 'the latest JointState'
    path = probe.last(f'{PREFIX}/plan/path').markers[0]
    assert len(path.points) == len(expected.time) == len(path.colors)
    assert path.header.frame_id == ARM.base_frame


@pytest.mark.parametrize('change, reason', [
    (lambda d: d['joint_names'].__setitem__(0, 'gripper'), 'unknown joint(s) gripper'),
    (lambda d: d['points'][1].__setitem__('time_from_start', 0.0), 'points[1].time_from_start'),
    (lambda d: d['points'][2]['velocities'].__setitem__(0, math.nan), 'points[2].velocities'),
    (lambda d: d['points'].__setitem__(slice(None), [
        {'positions': [0.0] * 6, 'time_from_start': 1e-4 * (k + 1)} for k in range(100_000)]),
     'points: 100000 points'),
])
def test_hostile_plans_are_refused_in_the_diagnostics(ros, change, reason):
    executor, monitor, probe = ros
    before = monitor.plans.checked + monitor.plans.refused
    refused = monitor.plans.refused
    data = _example()
    change(data)
    probe.plans.publish(_message(data))
    _wait_report(executor, monitor, before + 1)
    assert monitor.plans.refused == refused + 1
    status = probe.plan_statuses()[-1]
    assert status.level == DiagnosticStatus.ERROR
    assert status.message.startswith('plan refused: ') and reason in status.message
    assert '\n' not in status.message
    # the node goes on: the next good plan is checked
    probe.plans.publish(_message(_example()))
    _wait_report(executor, monitor, before + 2)
    assert monitor.plans.last.feasible is not None


def test_a_plan_checked_while_1khz_joint_states_flow_drops_no_tick(ros):
    """JointStates at ~1 kHz into the 100 Hz tick; the check runs in the worker process: the
    tick thread drops no more ticks (per second) while a plan is checked than in the windows
    without one (this 2-core VM, shared with other jobs, drops ticks now and then whatever the
    node does; the windows say how many)."""
    executor, monitor, probe = ros
    stop = threading.Event()

    def flood():
        k = 0
        while not stop.is_set():
            probe.send(NAMES, [0.1 * math.sin(1e-3 * k)] * 6, [0.0] * 6,
                       stamp=(2000 + k // 1000, (k % 1000) * 1_000_000))
            k += 1
            time.sleep(0.001)

    thread = threading.Thread(target=flood, daemon=True)
    thread.start()
    try:
        spin_for(executor, 0.5)
        loop = monitor.loop
        data = _example()
        window = []
        for with_plan in (False, True, False, True):
            dropped, ticks = loop.dropped, loop.ticks
            start = time.monotonic()
            if with_plan:
                before = monitor.plans.checked + monitor.plans.refused
                probe.plans.publish(_message(data))
                spin_until(executor, lambda: monitor.plans.checked + monitor.plans.refused
                           > before, timeout=30.0, what='the plan check')
                seconds = time.monotonic() - start
            else:
                seconds = 0.6
                spin_for(executor, seconds)
            window.append((with_plan, loop.dropped - dropped, loop.ticks - ticks, seconds))
    finally:
        stop.set()
        thread.join()
    print('windows (with plan, dropped, ticks, s):', window)
    baseline = max(d / s for p, d, _, s in window if not p)
    for with_plan, dropped, ticks, seconds in window:
        assert ticks > 0                              # the tick went on
        if with_plan:
            assert dropped <= baseline * seconds + 2, window
    assert monitor.plans.last.feasible is not None
