"""Hostile input to the monitor: JointStates and water currents as an attacker or an unlucky
operator would send them, into the node in-process (through DDS) and into replay.

Oracles: for the fuzzed sequences (hypothesis strategies of JointState and Vector3Stamped) each
message has exactly one known defect, so the expected rejection count per reason is known
independently of the node; the state after the hostile messages is compared bit for bit with the
library's `evaluate` of the next valid message (what a fresh node publishes); the input limits
against the compiled core's INPUT_BOUNDS and against an evaluation at the limits (finite).
"""
import json
import math
import time

import numpy as np
import pytest
from bag_fixtures import PAPER_ARM, PAPER_BAGS, ROV_ARM
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from test_node import PREFIX, running_monitor, spin_for, spin_until, values_of

from uwarm_manip.apps.cli import main as cli_main
from uwarm_manip.bag.output import write_joint_state_bag
from uwarm_manip.bag.replay import replay
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.inputs.joint_states import (
    DEFAULT_LIMITS,
    ERROR_CHARS,
    MAX_NAMES,
    REJECT_REASONS,
    JointStateError,
    VelocityEstimator,
)
from uwarm_manip.model._core import INPUT_BOUNDS
from uwarm_manip.model.evaluation import evaluate
from uwarm_manip.model.outputs import scalar_columns, scalar_values, selected
from uwarm_manip.ros.decoding import RawJointStates
from uwarm_manip.ros.parameter_table import BY_NAME
from uwarm_manip.ros.topics import DIAGNOSTICS_TOPIC, scalar_topic

ROV = load_arm(ROV_ARM)
NAMES = list(ROV.joint_names)
L = DEFAULT_LIMITS


def joint_state(names, position, velocity=(), effort=(), stamp_ns=0):
    msg = JointState(name=list(names), position=[float(v) for v in position],
                     velocity=[float(v) for v in velocity], effort=[float(v) for v in effort])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return msg


def joint_state_to_sample(msg, joint_names):
    """(q, qd or None, stamp s) of `msg` as the node takes it: serialized, then the compiled
    decoder (ros.decoding)."""
    sec, nanosec, q, qd, _ = decode(serialize_message(msg), joint_names)
    return q, qd, sec + nanosec * 1e-9


def decode(data, joint_names=NAMES):
    return RawJointStates(joint_names).decode(data)


# ---------------------------------------------------------------- the checks themselves


def test_checks_are_linear_and_an_oversized_message_is_refused_at_once():
    """20 000 names with a duplicate stalled the node for ~4 s (a quadratic duplicate check):
    beyond MAX_NAMES a message is refused before its names are looked at, and within it every
    check is linear (a message of MAX_NAMES names, every one duplicated, well under 5 ms)."""
    huge = serialize_message(joint_state([f'j{k}' for k in range(20_000)] + ['j0'],
                                         [0.0] * 20_001))
    times = []
    for _ in range(3):
        started = time.perf_counter()
        with pytest.raises(JointStateError) as error:
            decode(huge)
        times.append(time.perf_counter() - started)
    assert min(times) < 0.005, times                # ~4 s before
    assert error.value.reason == 'too_many_names'
    assert str(error.value) == (f'JointState.name: has 20001 names, more than the {MAX_NAMES} '
                                f'accepted')
    pairs = [f'joint_{k // 2}' for k in range(MAX_NAMES)]
    data = serialize_message(joint_state(pairs, [0.0] * MAX_NAMES))
    times = []
    for _ in range(5):
        started = time.perf_counter()
        with pytest.raises(JointStateError) as error:
            decode(data)
        times.append(time.perf_counter() - started)
    assert error.value.reason == 'duplicate_names'
    assert min(times) < 0.005, times
    # exactly MAX_NAMES names are accepted
    names = NAMES + [f'extra_{k}' for k in range(MAX_NAMES - len(NAMES))]
    q, _, _ = joint_state_to_sample(joint_state(names, np.arange(MAX_NAMES) * 1e-3), NAMES)
    np.testing.assert_array_equal(q, np.arange(len(NAMES)) * 1e-3)


def test_rejection_text_is_short_whatever_the_message_holds():
    long_name = 'x' * 1_000_000
    for msg in (joint_state([long_name, long_name], [0.0, 0.0]),
                joint_state([f'{k}' * 500 for k in range(50)] + ['a'] * 2, [0.0] * 52)):
        with pytest.raises(JointStateError) as error:
            joint_state_to_sample(msg, NAMES)
        assert error.value.reason == 'duplicate_names'
        assert len(str(error.value)) <= ERROR_CHARS
        assert str(error.value).startswith('JointState.name: duplicate joint name(s) ')


def test_effort_is_not_used_so_only_its_length_is_checked():
    """ros2_control's joint_state_broadcaster sends NaN effort for a joint without an effort
    interface: such messages are used (docs/node.md says why)."""
    q = np.linspace(-1.0, 1.0, len(NAMES))
    msg = joint_state(NAMES, q, q, [math.nan] * len(NAMES))
    got_q, got_qd, _ = joint_state_to_sample(msg, NAMES)
    np.testing.assert_array_equal(got_q, q)
    np.testing.assert_array_equal(got_qd, q)
    with pytest.raises(JointStateError) as error:
        joint_state_to_sample(joint_state(NAMES, q, q, [0.0]), NAMES)
    assert error.value.reason == 'length_mismatch'


@pytest.mark.parametrize('field, value, text', [
    ('position', 1e300, 'JointState.position: 1e+300 rad | m for joint shoulder_yaw_joint is '
                        'beyond max_joint_position 1000'),
    ('position', -1000.5, 'JointState.position: -1000 rad | m for joint shoulder_yaw_joint is '
                          'beyond max_joint_position 1000'),
    ('velocity', 1e154, 'JointState.velocity: 1e+154 rad/s | m/s for joint shoulder_yaw_joint '
                        'is beyond max_joint_speed 100'),
    ('velocity', -100.001, 'JointState.velocity: -100 rad/s | m/s for joint shoulder_yaw_joint '
                           'is beyond max_joint_speed 100'),
])
def test_values_beyond_the_limits_are_implausible(field, value, text):
    q, qd = np.zeros(len(NAMES)), np.zeros(len(NAMES))
    (q if field == 'position' else qd)[0] = value
    with pytest.raises(JointStateError) as error:
        joint_state_to_sample(joint_state(NAMES, q, qd), NAMES)
    assert (error.value.reason, str(error.value)) == ('implausible', text)
    (q if field == 'position' else qd)[0] = math.copysign(getattr(
        L, 'joint_position' if field == 'position' else 'joint_speed'), value)
    joint_state_to_sample(joint_state(NAMES, q, qd), NAMES)            # at the limit: used


def test_implausible_differences_are_refused_and_differencing_restarts():
    """A jump costs one sample, a single outlier two; the estimate stays the last good one;
    stamps a nanosecond apart (an overflow to inf, before) are refused the same way."""
    est = VelocityEstimator(1)
    est.update(np.array([0.0]), None, 0.0)
    qd, _ = est.update(np.array([0.1]), None, 0.1)
    np.testing.assert_allclose(qd, [1.0])
    with pytest.raises(JointStateError) as error:
        est.update(np.array([50.0]), None, 0.2)                 # 499 rad/s: a jump
    assert error.value.reason == 'implausible'
    assert str(error.value) == ('JointState.position: differences into 499 rad/s | m/s over '
                                '0.1 s, beyond max_joint_speed 100')
    qd, _ = est.update(np.array([50.1]), None, 0.3)               # from the jump on: used
    np.testing.assert_allclose(qd, [1.0], rtol=1e-9)
    with pytest.raises(JointStateError):
        est.update(np.array([900.0]), None, 0.4)                # an outlier ...
    with pytest.raises(JointStateError):
        est.update(np.array([50.2]), None, 0.5)                 # ... and back: two samples
    qd, _ = est.update(np.array([50.3]), None, 0.6)
    np.testing.assert_allclose(qd, [1.0], rtol=1e-9)
    est = VelocityEstimator(1)
    est.update(np.array([0.0]), None, 0.0)
    with pytest.raises(JointStateError) as error:
        est.update(np.array([999.0]), None, 5e-324)
    assert 'differences into inf rad/s' in str(error.value)
    qd, _ = est.update(np.array([999.0]), None, 0.7, max_speed=1e-3)    # dq 0: any limit
    np.testing.assert_array_equal(qd, [0.0])


def test_limits_lie_within_the_cores_bounds_and_evaluate_to_finite_numbers():
    for name, core in (('max_joint_position', 'q'), ('max_joint_speed', 'qd'),
                       ('max_water_current', 'current')):
        default, (low, high) = BY_NAME[name].default, BY_NAME[name].range
        assert low <= default <= high == INPUT_BOUNDS[core], name
    rng = np.random.default_rng(16)
    for arm in (ROV, load_arm(PAPER_ARM)):
        count, n = 300, arm.dof
        sign = lambda: rng.choice([-1.0, 1.0], (count, n))     # noqa: E731
        q = sign() * L.joint_position * rng.uniform(0.5, 1.0, (count, n))
        q[0] = L.joint_position
        qd = sign() * L.joint_speed
        current = rng.choice([-1.0, 1.0], (count, 3)) * L.water_current
        scalars = selected(task_space=arm.task_space)        # the figures this task has
        for key, column in scalar_columns(evaluate(arm, q, qd, current=current),
                                          scalars).items():
            assert np.all(np.isfinite(column)), (arm.name, key)


# ---------------------------------------------------------------- the node, through DDS


@pytest.fixture(scope='module')
def fuzz():
    """(executor, monitor, probe, joint_states publisher) for the 6-joint arm at 200 Hz."""
    gen = running_monitor([
        Parameter('arm_file', value='config/arms/rov_arm_6dof.yaml'),
        Parameter('rate_hz', value=200.0), Parameter('stale_timeout_s', value=60.0),
        Parameter('marker_rate_hz', value=0.0), Parameter('diagnostics_rate_hz', value=0.0)])
    executor, monitor, probe = next(gen)
    # a deep queue: a fuzzed burst must arrive whole (the probe's own publisher keeps 10)
    publisher = probe.create_publisher(JointState, '/joint_states', QoSProfile(depth=1000))
    spin_until(executor, lambda: publisher.get_subscription_count() > 0, what='discovery')
    try:
        yield executor, monitor, probe, publisher
    finally:
        gen.close()


class Clock:
    """Stamps for the fuzzed messages, 10 ms apart, and the differencing reference the node
    holds (the last message that carried velocities or restarted differencing)."""

    def __init__(self):
        self.ns = 1_000 * 1_000_000_000
        self.reference = None

    def next(self):
        self.ns += 10_000_000
        return self.ns


CLOCK = Clock()
SENT = [0]
finite = st.floats(-3.0, 3.0, allow_nan=False)
beyond_position = st.floats(L.joint_position * 1.0001, 1e308)
beyond_speed = st.floats(L.joint_speed * 1.0001, 1e308)
non_finite = st.sampled_from([math.nan, math.inf, -math.inf])
TEXT = st.characters(min_codepoint=32, max_codepoint=0x2FFF)     # what a ROS string carries


@st.composite
def hostile_joint_states(draw):
    """('joint_state', kind, builder): builder(clock) -> (JointState, expected reason or None).
    Each kind has exactly one defect (or none: 'valid', with extra joints, any order, and NaN
    efforts, which are not used)."""
    kind = draw(st.sampled_from(['valid', 'valid', 'valid', 'no_names', 'too_many_names',
                                 'duplicate_names', 'length_mismatch', 'missing_joint',
                                 'non_finite', 'implausible', 'jump']))
    n = len(NAMES)
    order = draw(st.permutations(range(n)))
    names = [NAMES[i] for i in order]
    q = draw(st.lists(finite, min_size=n, max_size=n))
    qd = draw(st.lists(finite, min_size=n, max_size=n))
    effort = draw(st.sampled_from([[], [math.nan] * n, [1.0] * n]))
    extra = draw(st.lists(st.text(TEXT, min_size=1, max_size=30).filter(
        lambda s: s not in NAMES), max_size=3, unique=True))
    extra_q = draw(st.lists(st.floats(allow_nan=True), min_size=len(extra),
                            max_size=len(extra)))
    names_all, q_all, qd_all = names + extra, q + extra_q, qd + [0.0] * len(extra)
    effort_all = effort + [0.0] * len(extra) if effort else []
    k = draw(st.integers(0, n - 1))
    if kind == 'too_many_names':
        count = draw(st.integers(MAX_NAMES + 1, 3 * MAX_NAMES))
        names_all = names + [f'extra_{i}' for i in range(count - n)]
        q_all, qd_all, effort_all = [0.0] * count, [], []
    elif kind == 'no_names':
        names_all = []
    elif kind == 'duplicate_names':
        names_all = names_all + [names[k]]
        q_all, qd_all = q_all + [0.0], qd_all + [0.0]
        effort_all = effort_all + [0.0] if effort_all else []
    elif kind == 'length_mismatch':
        field = draw(st.sampled_from(['position', 'velocity', 'effort']))
        cut = draw(st.integers(1, n))
        if field == 'position':
            q_all = q_all[:-cut] if draw(st.booleans()) else q_all + [0.0] * cut
        elif field == 'velocity':           # never all of them: empty means 'no velocities'
            qd_all = qd_all[:-min(cut, n - 1)]
        else:
            effort_all = [0.0] * (len(names_all) + cut)
    elif kind == 'missing_joint':
        del names_all[k], q_all[k], qd_all[k]
        if effort_all:
            del effort_all[k]
    elif kind == 'non_finite':
        (q_all if draw(st.booleans()) else qd_all)[k] = draw(non_finite)
    elif kind == 'implausible':
        if draw(st.booleans()):
            q_all[k] = draw(beyond_position) * draw(st.sampled_from([-1.0, 1.0]))
        else:
            qd_all[k] = draw(beyond_speed) * draw(st.sampled_from([-1.0, 1.0]))
    sign = draw(st.sampled_from([-1.0, 1.0]))

    def build(clock):
        stamp = clock.next()
        if kind == 'jump':          # positions only, differencing 10 x faster than the limit
            if clock.reference is None:
                clock.reference = (np.array(q), stamp)
                return joint_state(names, q, stamp_ns=stamp), None
            ref_q, ref_stamp = clock.reference
            dt = (stamp - ref_stamp) * 1e-9
            jumped = ref_q.copy()
            jumped[order[0]] += sign * 10.0 * L.joint_speed * dt
            clock.reference = (jumped, stamp)               # differencing restarts here
            return joint_state(NAMES, jumped, stamp_ns=stamp), 'implausible'
        msg = joint_state(names_all, q_all, qd_all, effort_all, stamp)
        expected = None if kind == 'valid' else kind
        if expected is None:
            clock.reference = (np.array([q[order.index(i)] for i in range(n)]), stamp)
        return msg, expected

    return 'joint_state', kind, build


@st.composite
def hostile_currents(draw):
    """('current', kind, Vector3Stamped, accepted): valid (within the limit, frame '' or the
    arm's base frame), non-finite, beyond max_water_current, or in a foreign frame."""
    kind = draw(st.sampled_from(['valid', 'non_finite', 'beyond', 'foreign_frame']))
    vector = draw(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3))
    if kind == 'non_finite':
        vector[draw(st.integers(0, 2))] = draw(non_finite)
    elif kind == 'beyond':
        vector[draw(st.integers(0, 2))] = (draw(st.floats(L.water_current * 1.0001, 1e308))
                                           * draw(st.sampled_from([-1.0, 1.0])))
    msg = Vector3Stamped()
    msg.header.frame_id = (draw(st.text(TEXT, min_size=1, max_size=20).filter(
        lambda s: s != ROV.base_frame)) if kind == 'foreign_frame'
        else draw(st.sampled_from(['', ROV.base_frame])))
    msg.vector.x, msg.vector.y, msg.vector.z = vector
    return 'current', kind, msg, kind == 'valid'


def float_topics(probe):
    return [t for t in probe.received if t.startswith(PREFIX) and not t.endswith('ellipsoids')]


@settings(max_examples=30, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                 HealthCheck.data_too_large])
@given(inputs=st.lists(st.one_of(hostile_joint_states(), hostile_currents()), min_size=1,
                       max_size=30),
       final_q=st.lists(finite, min_size=6, max_size=6),
       final_qd=st.lists(finite, min_size=6, max_size=6))
def test_hostile_inputs_never_silence_the_node(fuzz, inputs, final_q, final_qd):
    """Never a crash, exact rejection counts in /diagnostics, no NaN on a Float64 topic, and the
    next valid message gives the bits of the library's evaluate (a fresh node's output)."""
    executor, monitor, probe, publisher = fuzz
    SENT[0] += len(inputs) + 1
    before = monitor.status()
    expected = dict(before.rejected)
    received, rejected_current = before.received, before.rejected_current
    current = np.array(monitor.water_current)
    probe.clear()
    for item in inputs:
        if item[0] == 'joint_state':
            msg, reason = item[2](CLOCK)
            publisher.publish(msg)
            if reason is None:
                received += 1
            else:
                expected[reason] += 1
        else:           # one at a time: the node keeps the last 10 (a low-rate topic)
            _, _, msg, accepted = item
            probe.current.publish(msg)
            if accepted:
                current = np.array([msg.vector.x, msg.vector.y, msg.vector.z])
            else:
                rejected_current += 1
            spin_until(executor, lambda: monitor.status().rejected_current == rejected_current
                       and np.array_equal(monitor.water_current, current),
                       what='the water current taken')

    def all_taken():
        status = monitor.status()
        return (status.received == received and dict(status.rejected) == expected
                and status.rejected_current == rejected_current
                and np.array_equal(monitor.water_current, current))
    spin_until(executor, all_taken, what='every fuzzed message taken')
    stamp = CLOCK.next()
    CLOCK.reference = (np.array(final_q), stamp)
    publisher.publish(joint_state(NAMES, final_q, final_qd, stamp_ns=stamp))
    key = divmod(stamp, 1_000_000_000)
    spin_until(executor, lambda: probe.diagnostics_for(key) is not None, what='the final tick')
    spin_for(executor, 0.1)
    values = values_of(probe.diagnostics_for(key))
    for reason in REJECT_REASONS:
        assert int(values[f'rejected/{reason}']) == expected[reason], reason
    assert int(values['received']) == received + 1
    assert int(values['rejected_water_current']) == rejected_current
    assert len(values['last_rejection']) <= ERROR_CHARS
    assert int(values['tick_errors']) == 0
    for topic in float_topics(probe):
        data = [m.data for m in probe.received[topic]]
        assert all(math.isfinite(v) for v in data), topic
    evaluation = evaluate(monitor.arm, np.array(final_q), np.array(final_qd), current=current)
    config = monitor.settings.output
    for scalar, value in zip(config.topic_scalars,
                             scalar_values(evaluation, config.topic_scalars).tolist()):
        last = probe.last(scalar_topic(config, scalar.key))
        if value == value:
            assert last is not None and last.data == value, scalar.key
    assert json.loads(values['water_current']) == current.tolist()


def test_a_huge_current_as_parameter_or_message_is_refused_and_the_node_goes_on(fuzz):
    """(1e300, 0, 0) silenced the node (every tick failed): now it never gets in."""
    executor, monitor, probe, publisher = fuzz
    current = np.array(monitor.water_current)
    result = monitor.set_parameters([Parameter('water_current', value=[1e300, 0.0, 0.0])])[0]
    assert not result.successful
    assert result.reason == ('water_current: the water current has a component of 1e+300 m/s, '
                             'beyond max_water_current 20 m/s')
    before = monitor.status().rejected_current
    msg = Vector3Stamped()
    msg.vector.x = 1e300
    probe.current.publish(msg)
    spin_until(executor, lambda: monitor.status().rejected_current == before + 1,
               what='the huge current rejected')
    np.testing.assert_array_equal(monitor.water_current, current)
    q = np.full(6, 0.2)
    stamp = CLOCK.next()
    CLOCK.reference = (q, stamp)
    probe.clear()
    publisher.publish(joint_state(NAMES, q, q, stamp_ns=stamp))
    key = divmod(stamp, 1_000_000_000)
    spin_until(executor, lambda: probe.diagnostics_for(key) is not None, what='a tick')
    assert 'water/scaled/measure' in values_of(probe.diagnostics_for(key))     # evaluated
    result = monitor.set_parameters([Parameter('max_water_current', value=1e300)])[0]
    assert not result.successful and 'max_water_current' in result.reason


def test_limits_can_be_changed_at_runtime(fuzz):
    executor, monitor, probe, publisher = fuzz
    assert monitor.set_parameters([Parameter('max_joint_speed', value=1)])[0].successful
    try:
        before = monitor.status().rejected['implausible']
        publisher.publish(joint_state(NAMES, np.zeros(6), np.full(6, 1.5),
                                      stamp_ns=CLOCK.next()))
        spin_until(executor, lambda: monitor.status().rejected['implausible'] == before + 1,
                   what='a velocity beyond the lowered limit rejected')
        assert 'beyond max_joint_speed 1' in monitor.status().last_rejection
    finally:
        assert monitor.set_parameters([Parameter('max_joint_speed', value=100.0)])[0].successful


def test_a_parameter_named_empty_is_refused(fuzz):
    """rclpy's own check lets an undeclared '' through (any() of the names is False for '')."""
    _, monitor, _, _ = fuzz
    result = monitor.set_parameters([Parameter('', value=1.0)])[0]
    assert not result.successful
    assert result.reason == "a parameter name must not be empty ('')"
    assert not monitor.has_parameter('')


def test_a_failing_tick_publishes_error_diagnostics_and_the_next_input_recovers(fuzz,
                                                                            monkeypatch):
    import uwarm_manip.ros.monitor_tick as node_module  # the tick thread's functions
    executor, monitor, probe, publisher = fuzz
    calls = []
    real = node_module.evaluate

    def failing_once(*args, **kwargs):
        calls.append(1)
        if len(calls) == 1:
            raise np.linalg.LinAlgError('Eigenvalues did not converge')
        return real(*args, **kwargs)

    monkeypatch.setattr(node_module, 'evaluate', failing_once)
    errors = monitor.status().tick_errors
    probe.clear()
    q = np.full(6, 0.1)
    publisher.publish(joint_state(NAMES, q, q, stamp_ns=CLOCK.next()))

    def error_diagnostics():
        return [m for m in probe.received[DIAGNOSTICS_TOPIC]
                if m.status[0].level == DiagnosticStatus.ERROR
                and m.status[0].message.startswith('evaluation failed')]
    spin_until(executor, lambda: error_diagnostics(), what='ERROR diagnostics')
    status = error_diagnostics()[0].status[0]
    assert status.message == (f'evaluation failed ({errors + 1} tick(s) so far): '
                              f'LinAlgError: Eigenvalues did not converge')
    assert values_of(error_diagnostics()[0])['tick_errors'] == str(errors + 1)
    stamp = CLOCK.next()
    CLOCK.reference = (q, stamp)
    publisher.publish(joint_state(NAMES, q, q, stamp_ns=stamp))
    key = divmod(stamp, 1_000_000_000)
    spin_until(executor, lambda: probe.diagnostics_for(key) is not None, what='recovery')
    diag = probe.diagnostics_for(key)
    assert not diag.status[0].message.startswith('evaluation failed')
    assert values_of(diag)['tick_errors'] == str(errors + 1)
    assert 'water/scaled/measure' in values_of(diag)
    assert probe.last(f'{PREFIX}/kinematic/measure').data == evaluate(
        monitor.arm, q, q, current=monitor.water_current).kinematic_measure


def test_a_flood_of_costly_messages_does_not_stop_the_ticks(fuzz):
    """Messages that cost more to take than they take to arrive (thousands of names each, on
    a busy machine) kept the tick thread taking forever: now it takes for at most one period,
    then ticks."""
    from uwarm_manip.ros.tick_loop import TickLoop
    _, monitor, probe, _ = fuzz
    ticks = []
    loop = TickLoop(monitor, JointState, '/flood', 200, lambda msg, t: time.sleep(0.002),
                    ticks.append, 100.0)
    flood = probe.create_publisher(JointState, '/flood', QoSProfile(depth=1000))
    msg = joint_state(NAMES, np.zeros(6))
    loop.start()
    try:
        wait_until = time.monotonic() + 10.0
        while flood.get_subscription_count() == 0 and time.monotonic() < wait_until:
            time.sleep(0.01)
        started = time.monotonic()
        while time.monotonic() - started < 1.5:          # ~1 kHz for 1.5 s, 2 ms to take each
            flood.publish(msg)
            time.sleep(0.0005)
        flooded = [t for t in ticks if t > started + 0.5]
    finally:
        loop.stop()
        probe.destroy_publisher(flood)
    assert len(flooded) >= 20, len(flooded)          # ~100 Hz: at least a fifth of them


# ---------------------------------------------------------------- replay applies the same limits


def test_replay_refuses_a_current_beyond_the_limit(capsys, tmp_path):
    code = cli_main(['replay', PAPER_BAGS[0], '--arm', PAPER_ARM,
                     '--current', '1e300,0,0', '--csv', str(tmp_path / 'out.csv')])
    err = capsys.readouterr().err
    assert code == 2
    assert err == ('uwarm-manip replay: error: --current: the current has a component of '
                   '1e+300 m/s, beyond max_water_current 20 m/s\n')


def test_replay_and_the_node_reject_the_same_messages(tmp_path, fuzz):
    """One hostile bag (velocities 1e300, positions beyond the limit, a position jump without
    velocities, NaN) through replay and, message by message, through the node: the same
    rejection counts, and replay's samples are the accepted ones."""
    executor, monitor, _, publisher = fuzz
    stamps = [5_000_000_000 + k * 10_000_000 for k in range(12)]
    q = np.zeros(6)
    rows = [(stamps[0], NAMES, q, np.zeros(6)),
            (stamps[1], NAMES, q, [1e300, 0, 0, 0, 0, 0]),              # implausible
            (stamps[2], NAMES, q + 0.01, ()),                             # 1 rad/s: used
            (stamps[3], NAMES, q + 5.0, ()),                              # 499 rad/s: jump
            (stamps[4], NAMES, q + 5.01, ()),                             # used
            (stamps[5], NAMES, [2e3, 0, 0, 0, 0, 0], np.zeros(6)),       # implausible
            (stamps[6], NAMES, [math.nan, 0, 0, 0, 0, 0], np.zeros(6)),  # non_finite
            (stamps[7], NAMES[:5], q[:5], ()),                            # missing_joint
            (stamps[8], NAMES, q, np.zeros(6))]
    bag = tmp_path / 'hostile.mcap'
    write_joint_state_bag(str(bag), rows)
    summary = replay(str(bag), ROV, csv=str(tmp_path / 'out.csv'), quiet=True)
    assert (summary.samples, summary.rejected) == (4, 5)
    csv_rows = (tmp_path / 'out.csv').read_text().splitlines()[1:]
    assert [r.split(',')[0] for r in csv_rows] == [f'{s // 10**9}.{s % 10**9:09d}' for s in
                                                   (stamps[0], stamps[2], stamps[4], stamps[8])]
    before = dict(monitor.status().rejected)
    for stamp, names, position, velocity in rows:
        publisher.publish(joint_state(names, position, velocity, stamp_ns=stamp))
    want = dict(before, implausible=before['implausible'] + 3, non_finite=before['non_finite'] + 1,
                missing_joint=before['missing_joint'] + 1)
    spin_until(executor, lambda: dict(monitor.status().rejected) == want,
               what='the node rejecting what replay rejected')
    CLOCK.reference = (q, stamps[8])

