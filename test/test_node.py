"""The monitor node in-process (executor + probe node, DDS isolated by conftest.py).

Oracles: the core `evaluate` for the same state (published values must agree to 1e-9), exact
linear motion for velocity by differencing, and the node's own documented contract (rejection
counts, STALE + DELETEALL, refused parameters keep the old value).
"""
import json
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from test_messages import quaternion_rotation
from visualization_msgs.msg import Marker, MarkerArray

from uwarm_manip.model.evaluation import ELLIPSOIDS, MEDIA, evaluate
from uwarm_manip.ros.node import ManipulabilityMonitor
from uwarm_manip.ros.topics import DIAGNOSTICS_TOPIC, message_class, output_topics

PREFIX = '/manipulability_monitor'
MARKERS = f'{PREFIX}/ellipsoids'
TOL = 1e-9


class Probe(Node):
    """Publishes joint_states / water_current and records every message of `topics`."""

    def __init__(self, topics, context=None, input_prefix=''):
        super().__init__('monitor_probe', context=context)
        self.joint_states = self.create_publisher(JointState, f'{input_prefix}/joint_states', 10)
        self.current = self.create_publisher(Vector3Stamped, f'{input_prefix}/water_current', 10)
        self.received = {topic: [] for topic in topics}
        for topic, type_name in topics.items():
            self.create_subscription(message_class(type_name), topic,
                                     lambda msg, t=topic: self.received[t].append(msg), 100)

    def clear(self):
        for messages in self.received.values():
            messages.clear()

    def last(self, topic):
        return self.received[topic][-1] if self.received[topic] else None

    def send(self, names, position, velocity=(), stamp=(100, 0)):
        msg = JointState(name=list(names), position=[float(v) for v in position],
                         velocity=[float(v) for v in velocity])
        msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
        self.joint_states.publish(msg)

    def connected(self, topics):
        return (self.joint_states.get_subscription_count() > 0
                and self.current.get_subscription_count() > 0
                and all(self.count_publishers(t) > 0 for t in topics))

    def diagnostics_for(self, stamp, current=None):
        """The last OK/WARN/ERROR diagnostics whose stamp is `stamp` (sec, nanosec) (and whose
        water_current is `current`, m/s, when given), or None."""
        for msg in reversed(self.received[DIAGNOSTICS_TOPIC]):
            s = msg.header.stamp
            level = msg.status[0].level
            if (s.sec, s.nanosec) == tuple(stamp) and level != DiagnosticStatus.STALE and (
                    current is None
                    or json.loads(values_of(msg)['water_current']) == list(current)):
                return msg
        return None


def spin_until(executor, predicate, timeout=10.0, what='condition'):
    """Spin until predicate() is true; AssertionError naming `what` after `timeout` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.005)
        if predicate():
            return
    raise AssertionError(f'timed out after {timeout} s waiting for {what}')


def spin_for(executor, seconds):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.005)


def record_warnings(monkeypatch, node_class, level='warning'):
    """The list that every message logged at `level` ('warning', 'error') by a `node_class` node
    is appended to from now on (the messages still go to the real logger)."""
    logged = []

    class Logger:
        def __init__(self, real):
            self.real = real

        def __getattr__(self, name):
            method = getattr(self.real, name)
            if name != level:
                return method

            def record(message, **kwargs):
                logged.append(message)
                return method(message, **kwargs)
            return record

    original = node_class.get_logger
    monkeypatch.setattr(node_class, 'get_logger', lambda self: Logger(original(self)))
    return logged


def values_of(diagnostics):
    return {kv.key: kv.value for kv in diagnostics.status[0].values}


def running_monitor(parameters, probe_class=Probe):
    """Generator for a module fixture: (executor, monitor, probe) with the monitor started on
    `parameters` in its own context, the probe (a `probe_class`) subscribed to every output
    topic; torn down
    when the generator is closed. joint_states is reliable unless `parameters` say otherwise:
    these tests send each JointState once (the best-effort default is tested with resending,
    test_node_names.py)."""
    context = rclpy.Context()
    rclpy.init(context=context)
    parameters = [Parameter('joint_states_reliability', value='reliable'), *parameters]
    monitor = ManipulabilityMonitor(context=context, parameter_overrides=parameters)
    topics = output_topics(monitor.settings.output)
    probe = probe_class(topics, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(monitor)
    executor.add_node(probe)
    try:
        spin_until(executor, lambda: probe.connected(topics), what='discovery')
        yield executor, monitor, probe
    finally:                             # also on close(): no monitor may outlive its test
        executor.shutdown()
        monitor.destroy_node()
        probe.destroy_node()
        rclpy.shutdown(context=context)


@pytest.fixture(scope='module')
def ros():
    """(executor, monitor, probe) for the 6-joint arm at 50 Hz, long stale timeout."""
    yield from running_monitor([
        Parameter('arm_file', value='config/arms/rov_arm_6dof.yaml'),
        Parameter('rate_hz', value=50.0), Parameter('stale_timeout_s', value=30.0),
        Parameter('marker_rate_hz', value=0.0), Parameter('diagnostics_rate_hz', value=0.0)])


_stamps = iter(range(1000, 100000))


def next_stamp():
    return (next(_stamps), 250_000_000)


def publish_and_wait(ros, names, q, qd=(), stamp=None, settle=0.15):
    """Publish one JointState, wait for its diagnostics and for the same tick's Float64
    measures (each topic's last value is the diagnostics' value of its key: topics carry no
    stamp, and on a loaded machine one may arrive after the diagnostics), then `settle` s."""
    executor, monitor, probe = ros
    stamp = stamp or next_stamp()
    probe.clear()
    probe.send(names, q, qd, stamp)
    spin_until(executor, lambda: probe.diagnostics_for(stamp) is not None,
               what=f'diagnostics stamped {stamp}')
    config = monitor.settings.output
    floats = [(f'{config.prefix}/{s.key}', s.key) for s in config.topic_scalars]

    def measures_arrived():
        values = values_of(probe.diagnostics_for(stamp))
        return all(values.get(key) in (None, 'null') or (
            probe.received.get(topic) and probe.received[topic][-1].data == float(values[key]))
            for topic, key in floats)

    spin_until(executor, measures_arrived, what=f'the measures of the state stamped {stamp}')
    spin_for(executor, settle)
    return probe.diagnostics_for(stamp)


def assert_published_equal(probe, evaluation):
    assert abs(probe.last(f'{PREFIX}/kinematic/measure').data
               - evaluation.kinematic_measure) <= TOL * max(1.0, evaluation.kinematic_measure)
    for medium in MEDIA:
        for kind in ELLIPSOIDS:
            expected = float(evaluation.media[medium].ellipsoid(kind).measure)
            got = probe.last(f'{PREFIX}/{medium}/{kind}/measure').data
            assert abs(got - expected) <= TOL * max(1.0, abs(expected)), (medium, kind)
        expected = float(evaluation.media[medium].scaled.semi_axes[-1])
        got = probe.last(f'{PREFIX}/{medium}/scaled/min_acceleration').data
        assert abs(got - expected) <= TOL * max(1.0, expected)


Q = np.array([0.3, -0.4, 0.8, 0.1, -0.6, 0.2])
QD = np.array([0.5, -0.3, 0.4, 0.2, 0.6, -0.1])


def test_published_measures_equal_the_library(ros):
    _, monitor, probe = ros
    names = list(monitor.arm.joint_names)
    order = [5, 2, 0, 4, 1, 3]        # any order, plus a gripper joint that is ignored
    diag = publish_and_wait(ros, ['gripper_joint'] + [names[i] for i in order],
                            [0.04] + list(Q[order]), [0.0] + list(QD[order]))
    expected = evaluate(monitor.arm, Q, QD)
    assert_published_equal(probe, expected)
    values = values_of(diag)
    np.testing.assert_allclose(json.loads(values['q']), Q, rtol=0, atol=0)
    assert values['velocity_source'] == 'message'
    assert float(values['water/scaled/measure']) == float(expected.media['water'].scaled.measure)
    markers = probe.last(MARKERS)
    assert markers is not None and markers.markers[0].header.stamp == diag.header.stamp


def test_bad_and_missing_joints_are_counted_and_the_node_keeps_going(ros):
    executor, monitor, probe = ros
    names = list(monitor.arm.joint_names)
    before = dict(monitor.status().rejected)
    probe.send(names[:5], Q[:5], stamp=next_stamp())                     # missing joint
    probe.send(names, list(Q[:5]) + [float('nan')], stamp=next_stamp())  # NaN
    probe.send(names, Q[:4], stamp=next_stamp())                         # length mismatch
    probe.send([], [], stamp=next_stamp())                               # no names
    probe.send(names, Q, QD[:3], stamp=next_stamp())                     # velocity length
    spin_until(executor, lambda: sum(monitor.status().rejected.values())
               >= sum(before.values()) + 5, what='five rejections')
    diag = publish_and_wait(ros, names, Q * 0.5, QD)
    values = values_of(diag)
    for reason, extra in (('missing_joint', 1), ('non_finite', 1), ('length_mismatch', 2),
                          ('no_names', 1)):
        assert int(values[f'rejected/{reason}']) == before[reason] + extra, reason
    assert 'JointState.' in values['last_rejection']
    assert_published_equal(probe, evaluate(monitor.arm, Q * 0.5, QD))


def test_velocity_by_differencing_of_stamped_positions(ros):
    _, monitor, probe = ros
    names = list(monitor.arm.joint_names)
    sec = next_stamp()[0]
    publish_and_wait(ros, names, Q, stamp=(sec, 0), settle=0.0)
    q1 = Q + QD * 0.02
    diag = publish_and_wait(ros, names, q1, stamp=(sec, 20_000_000))
    values = values_of(diag)
    assert values['velocity_source'] == 'finite_difference'
    np.testing.assert_allclose(json.loads(values['qd']), QD, rtol=1e-9)
    assert_published_equal(probe, evaluate(monitor.arm, q1, (q1 - Q) / 0.02))
    # A repeated stamp must not divide by zero: the previous estimate stays.
    diag = publish_and_wait(ros, names, q1 + 0.1, stamp=(sec, 20_000_000))
    np.testing.assert_allclose(json.loads(values_of(diag)['qd']), QD, rtol=1e-9)
    # An out-of-order (older) stamp keeps the estimate too.
    diag = publish_and_wait(ros, names, Q, stamp=(sec, 10_000_000))
    np.testing.assert_allclose(json.loads(values_of(diag)['qd']), QD, rtol=1e-9)


def test_runtime_water_current_changes_values_and_bad_values_are_refused(ros):
    executor, monitor, probe = ros
    names = list(monitor.arm.joint_names)
    publish_and_wait(ros, names, Q, QD)
    still_water = probe.last(f'{PREFIX}/water/scaled/measure').data
    current = [0.8, -0.3, 0.2]
    probe.clear()
    result = monitor.set_parameters([Parameter('water_current', value=current)])[0]
    assert result.successful, result.reason
    spin_until(executor, lambda: probe.last(f'{PREFIX}/water/scaled/measure') is not None,
               what='re-evaluation after the parameter change')
    spin_for(executor, 0.15)
    expected = evaluate(monitor.arm, Q, QD, current=current)
    assert_published_equal(probe, expected)
    assert abs(expected.media['water'].scaled.measure - still_water) > 1e-6 * still_water
    assert json.loads(values_of(probe.last(DIAGNOSTICS_TOPIC))['water_current']) == current
    for name, bad, text in (('water_current', [1.0, 2.0], 'water_current'),
                            ('water_current', [0.0, float('nan'), 0.0], 'water_current'),
                            ('rate_hz', -5.0, ''), ('rate_hz', 'fast', 'rate_hz'),
                            ('media', ['water', 'mud'], 'media'),
                            ('marker_scale', 0.0, ''),
                            ('error_measure', 1.0, 'error_measure')):
        result = monitor.set_parameters([Parameter(name, value=bad)])[0]
        assert not result.successful, (name, bad)
        assert text in result.reason, result.reason
    assert list(monitor.get_parameter('water_current').value) == current
    assert monitor.settings.rate_hz == 50.0 and monitor.settings.output.media == MEDIA
    np.testing.assert_array_equal(monitor.water_current, current)
    # The water_current topic overrides the parameter.
    msg = Vector3Stamped()
    msg.header.frame_id = monitor.arm.base_frame
    msg.vector.x, msg.vector.y, msg.vector.z = 0.0, 0.5, 0.0
    probe.current.publish(msg)
    spin_until(executor, lambda: monitor.water_current[1] == 0.5, what='water_current topic')
    diag = publish_and_wait(ros, names, Q, QD)
    assert values_of(diag)['water_current_source'] == 'topic'
    assert_published_equal(probe, evaluate(monitor.arm, Q, QD, current=[0.0, 0.5, 0.0]))
    msg.header.frame_id = 'some_other_frame'
    probe.current.publish(msg)
    spin_until(executor, lambda: monitor.status().rejected_current == 1,
               what='water_current in a foreign frame rejected')


def test_media_and_ellipsoid_selection_change_the_published_topics(ros):
    executor, monitor, probe = ros
    result = monitor.set_parameters([Parameter('media', value=['water']),
                                     Parameter('ellipsoids', value=['scaled'])])[0]
    assert result.successful, result.reason
    try:
        wanted = output_topics(monitor.settings.output)
        assert f'{PREFIX}/air/scaled/measure' not in wanted
        spin_until(executor, lambda: probe.count_publishers(f'{PREFIX}/air/scaled/measure') == 0,
                   what='air publishers removed')
        diag = publish_and_wait(ros, list(monitor.arm.joint_names), Q, QD)
        assert diag is not None and not probe.received[f'{PREFIX}/air/scaled/measure']
        namespaces = {m.ns for m in probe.last(MARKERS).markers}
        assert namespaces == {'water/scaled', 'water/scaled/label', 'water/capability'}
    finally:
        monitor.set_parameters([Parameter('media', value=list(MEDIA)),
                                Parameter('ellipsoids', value=list(ELLIPSOIDS))])
        spin_until(executor, lambda: probe.connected(output_topics(monitor.settings.output)),
                   what='publishers restored')


def test_marker_pose_and_scale_match_the_ellipsoid(ros):
    _, monitor, probe = ros
    publish_and_wait(ros, list(monitor.arm.joint_names), Q, QD)
    expected = evaluate(monitor.arm, Q, QD, current=monitor.water_current)
    scale = monitor.settings.output.marker_scale
    markers = {(m.ns, m.type): m for m in probe.last(MARKERS).markers}
    for medium in MEDIA:
        for kind in ELLIPSOIDS:
            ellipsoid = expected.media[medium].ellipsoid(kind)
            sphere = markers[(f'{medium}/{kind}', Marker.SPHERE)]
            o = sphere.pose.orientation
            rotation = quaternion_rotation([o.x, o.y, o.z, o.w])
            rebuilt = rotation @ np.diag([sphere.scale.x, sphere.scale.y, sphere.scale.z]) / 2
            # rotation * semi-axes reproduces the ellipsoid's A A^T = axes^T diag(s^2) axes
            gram = ellipsoid.axes.T @ np.diag(ellipsoid.semi_axes ** 2) @ ellipsoid.axes
            np.testing.assert_allclose(rebuilt @ rebuilt.T / scale ** 2, gram,
                                       rtol=1e-9, atol=1e-9 * gram.max())
            p = sphere.pose.position
            np.testing.assert_allclose([p.x, p.y, p.z],
                                       expected.ee_position + ellipsoid.center * scale,
                                       atol=1e-12)


def test_stale_then_fresh_again(ros):
    executor, monitor, probe = ros
    names = list(monitor.arm.joint_names)
    result = monitor.set_parameters([Parameter('stale_timeout_s', value=0.2)])[0]
    assert result.successful
    try:
        publish_and_wait(ros, names, Q, QD, settle=0.0)
        spin_until(executor, lambda: any(d.status[0].level == DiagnosticStatus.STALE
                                         for d in probe.received[DIAGNOSTICS_TOPIC]),
                   what='STALE diagnostics')
        stale = [d for d in probe.received[DIAGNOSTICS_TOPIC]
                 if d.status[0].level == DiagnosticStatus.STALE][0]
        assert 'no valid JointState' in stale.status[0].message
        spin_until(executor, lambda: any(m.markers[0].action == Marker.DELETEALL
                                         for m in probe.received[MARKERS]), what='DELETEALL')
        diag = publish_and_wait(ros, names, Q, QD, settle=0.0)
        assert diag.status[0].level == DiagnosticStatus.OK
    finally:
        monitor.set_parameters([Parameter('stale_timeout_s', value=30.0)])


def test_rate_limited_diagnostics_go_out_at_once_when_the_level_changes(ros):
    executor, monitor, probe = ros
    names = list(monitor.arm.joint_names)
    weak, strong = Q, np.array([0.3, -0.4, 0.3, 0.1, -0.6, 0.2])
    measures = [float(evaluate(monitor.arm, q, QD).media['water'].scaled.measure)
                for q in (weak, strong)]
    assert measures[0] < measures[1]
    warn = float(np.mean(measures))
    # WARN first, diagnostics on every tick; then the rate limit (a new setting re-evaluates
    # the latest state: its WARN may go out then, as the first of the new rate)
    assert monitor.set_parameters([Parameter('warn_measure', value=warn)])[0].successful
    try:
        diag = publish_and_wait(ros, names, weak, QD, settle=0.05)
        assert diag.status[0].level == DiagnosticStatus.WARN
        assert monitor.set_parameters([Parameter('diagnostics_rate_hz', value=0.5)])[0].successful
        diag = publish_and_wait(ros, names, strong, QD, settle=0.05)    # level change: at once
        assert diag.status[0].level == DiagnosticStatus.OK
        probe.clear()
        stamp = next_stamp()
        probe.send(names, strong * 1.01, QD, stamp)                     # same level: held back
        spin_until(executor, lambda: probe.received[f'{PREFIX}/kinematic/measure'],
                   what='the measures of the third state')
        spin_for(executor, 0.2)
        assert probe.diagnostics_for(stamp) is None
    finally:
        monitor.set_parameters([Parameter('diagnostics_rate_hz', value=0.0),
                                Parameter('warn_measure', value=0.0)])


def test_tick_loop_takes_queued_messages_in_order_and_counts_dropped_ticks(ros):
    from uwarm_manip.ros.tick_loop import TickLoop
    executor, monitor, probe = ros
    seen, ticks = [], []

    def slow_tick(now):
        ticks.append((now, len(seen)))
        time.sleep(0.035)                # 3.5 periods at 100 Hz: 2 or 3 deadlines missed

    loop = TickLoop(monitor, JointState, '/joint_states', 50,
                    lambda msg, arrival_ns: seen.append((msg.header.stamp.sec, arrival_ns)),
                    slow_tick, 100.0)
    try:
        spin_until(executor, lambda: probe.joint_states.get_subscription_count() >= 2,
                   what='the loop\'s subscription')
        for k in range(20):
            probe.send(['a'], [0.0], stamp=(50_000 + k, 0))
        loop.start()
        spin_for(executor, 0.5)
    finally:
        loop.stop()
    stamps = [sec for sec, _ in seen if sec >= 50_000]
    assert stamps == list(range(50_000, 50_020))          # every message, in arrival order
    assert ticks and ticks[0][1] >= 20                    # taken before the first tick
    assert all(arrival > 0 for _, arrival in seen)
    # A 35 ms tick at 100 Hz is at least 2.5 periods late: each tick skips >= 2 deadlines (a
    # lower bound whatever the machine's load, since sleep never returns early).
    assert loop.ticks >= 2
    assert loop.dropped >= 2 * (loop.ticks - 1)
    assert len(loop.busy_s()) == loop.ticks and loop.busy_s().min() >= 0.035


def test_tick_loop_survives_a_failing_tick(ros):
    from uwarm_manip.ros.tick_loop import TickLoop
    executor, monitor, _ = ros
    calls = []

    def failing_tick(now):
        calls.append(now)
        if len(calls) <= 3:
            raise RuntimeError('boom')

    loop = TickLoop(monitor, JointState, '/joint_states', 5, lambda msg, t: None,
                    failing_tick, 200.0)
    loop.start()
    try:
        spin_until(executor, lambda: loop.ticks >= 3, what='ticks after the failures')
    finally:
        loop.stop()
    assert loop.errors == 3 and len(calls) >= 6


def test_rate_change_at_runtime_keeps_publishing(ros):
    _, monitor, probe = ros
    assert monitor.set_parameters([Parameter('rate_hz', value=20)])[0].successful   # an int
    try:
        assert monitor.settings.rate_hz == 20.0 and monitor.loop.period == 0.05
        diag = publish_and_wait(ros, list(monitor.arm.joint_names), Q, QD, settle=0.1)
        assert diag is not None
        assert_published_equal(probe, evaluate(monitor.arm, Q, QD, current=monitor.water_current))
    finally:
        monitor.set_parameters([Parameter('rate_hz', value=50.0)])


def test_spin_wait_ticks_as_soon_as_a_message_arrives_after_the_deadline(ros):
    """tick_wait 'spin': a tick whose deadline has passed runs on the next message's arrival
    (a sleeping loop would take it at the next deadline): every message sent between ticks is
    the one a tick evaluates."""
    from uwarm_manip.ros.tick_loop import LATEST_WAIT, TickLoop
    executor, monitor, probe = ros
    taken, delays = [], []

    def on_message(msg, arrival_ns):          # arrival: the rmw receive time, system clock
        taken.append((msg.header.stamp.sec, arrival_ns))

    def on_tick(now):
        if taken and (not delays or taken[-1][0] != delays[-1][0]):
            delays.append((taken[-1][0], (time.time_ns() - taken[-1][1]) * 1e-9))

    loop = TickLoop(monitor, JointState, '/joint_states', 50, on_message, on_tick, 10.0,
                    wait='spin')
    try:
        spin_until(executor, lambda: probe.joint_states.get_subscription_count() >= 2,
                   what="the loop's subscription")
        loop.start()
        for k in range(8):
            spin_for(executor, 0.137)                  # drifts through the tick phases
            probe.send(['a'], [0.0], stamp=(60_000 + k, 0))
        spin_for(executor, 0.2)
    finally:
        loop.stop()
    assert [sec for sec, _ in taken if sec >= 60_000] == list(range(60_000, 60_008))
    waits = [d for sec, d in delays if sec >= 60_000]
    assert len(waits) == 8
    # Each message is evaluated by a tick of its own, soon after it arrived (a loop that stopped
    # ticking waits forever). How soon is a latency figure: bench/bench_node.py measures it
    # (spin vs sleep), a loaded test machine cannot.
    assert LATEST_WAIT >= 0.5
    assert max(waits) < 1.0, waits


def _loop_with_ticks(monitor, rate_hz, wait):
    """A TickLoop on /joint_states at `rate_hz` whose ticks record (monotonic time, the stamp
    (sec) of the latest JointState taken); returns (loop, ticks)."""
    from uwarm_manip.ros.tick_loop import TickLoop
    latest, ticks = [None], []
    loop = TickLoop(monitor, JointState, '/joint_states', 50,
                    lambda msg, _: latest.__setitem__(0, msg.header.stamp.sec),
                    lambda now: ticks.append((now, latest[0])), rate_hz, wait=wait)
    return loop, ticks


def _next_deadline(executor, probe, loop, ticks, wait):
    """Start `loop` once its subscription is matched and return its next deadline (monotonic),
    from a tick seen while no JointState arrives: a sleeping loop ticks at its deadlines, a
    spinning one LATEST_WAIT periods after them."""
    from uwarm_manip.ros.tick_loop import LATEST_WAIT
    spin_until(executor, lambda: probe.joint_states.get_subscription_count() >= 2,
               what="the loop's subscription")
    loop.start()
    seen = len(ticks)
    spin_until(executor, lambda: len(ticks) > seen + 1, what='two ticks')
    return ticks[-1][0] + loop.period * ((1.0 - LATEST_WAIT) if wait == 'spin' else 1.0)


def _send_at(probe, times_stamps):
    """Send a JointState at each (monotonic time, stamp sec)."""
    for at, sec in times_stamps:
        time.sleep(max(0.0, at - time.monotonic()))
        probe.send(['a'], [0.0], stamp=(sec, 0))


def test_a_message_taken_before_the_deadline_is_evaluated_at_the_deadline(ros):
    """tick_wait 'spin', 2 Hz, deadlines D and D + 0.5 s: a JointState at D + 0.05 is evaluated
    on arrival, and one at D + 0.4 at the next deadline, D + 0.5. A loop that waited for a message
    newer than the deadline (at most 0.9 of a period) would evaluate it at D + 0.95."""
    executor, monitor, probe = ros
    loop, ticks = _loop_with_ticks(monitor, 2.0, 'spin')
    try:
        deadline = _next_deadline(executor, probe, loop, ticks, 'spin')
        _send_at(probe, [(deadline + 0.05, 61_000), (deadline + 0.4, 61_001)])
        spin_until(executor, lambda: any(sec == 61_001 for _, sec in ticks),
                   what='the tick that evaluates the second message')
    finally:
        loop.stop()
    evaluated_at = next(now for now, sec in ticks if sec == 61_001)
    assert evaluated_at - deadline < 0.5 + 0.2, evaluated_at - deadline


@pytest.mark.parametrize('wait', ['sleep', 'spin'])
def test_a_due_tick_waits_for_the_next_message_when_it_is_due_sooner(ros, wait):
    """2 Hz ticks, deadlines D + 0.5 k, JointStates 0.25 s apart from D + 0.05 on: at D + 1.0 the
    latest (of D + 0.80) is 0.2 s old and the next is due in 0.05 s, so the tick waits for it
    (InputPace) and evaluates it; a tick at its deadline would evaluate the one of D + 0.80;
    likewise at D + 1.5. (The first period is left out: the slot of the tick before D, which ran
    with nothing new, is still open then, and a catch-up tick takes a message of it.)"""
    executor, monitor, probe = ros
    loop, ticks = _loop_with_ticks(monitor, 2.0, wait)
    try:
        deadline = _next_deadline(executor, probe, loop, ticks, wait)
        _send_at(probe, [(deadline + 0.05 + 0.25 * k, 62_000 + k) for k in range(7)])
        spin_until(executor, lambda: any(sec == 62_006 for _, sec in ticks),
                   what='the tick that evaluates the last message')
    finally:
        loop.stop()
    evaluated = {sec for _, sec in ticks}
    assert {62_004, 62_006} <= evaluated and not {62_003, 62_005} & evaluated, ticks


def test_a_sleeping_tick_waits_for_a_message_due_just_after_its_deadline(ros):
    """tick_wait 'sleep', 2 Hz ticks and JointStates at the same rate, each 0.05 s after a
    deadline (the phase at which a tick that ran at its deadline would publish every state 0.45 s
    late, or nothing when two arrive in one period): once the input's pace is known (two
    messages), each tick waits for the message due just after its deadline and evaluates it
    on arrival."""
    executor, monitor, probe = ros
    loop, ticks = _loop_with_ticks(monitor, 2.0, 'sleep')
    sent = {}
    try:
        deadline = _next_deadline(executor, probe, loop, ticks, 'sleep')
        for k in range(6):
            at = deadline + 0.05 + 0.5 * k
            _send_at(probe, [(at, 63_000 + k)])
            sent[63_000 + k] = at
        spin_until(executor, lambda: any(sec == 63_005 for _, sec in ticks),
                   what='the tick that evaluates the last message')
    finally:
        loop.stop()
    evaluated = {sec: now for now, sec in reversed(ticks) if sec in sent}
    late = {sec: round(evaluated[sec] - sent[sec], 3) for sec in sorted(sent)[2:]}
    assert all(0.0 <= delay < 0.25 for delay in late.values()), late


@pytest.mark.parametrize('wait', ['sleep', 'spin'])
def test_a_late_message_and_the_next_get_a_tick_each(ros, wait):
    """2 Hz ticks, deadlines D + 0.5 k. JointStates 0.05 s after D, D + 0.5 and D + 1.0 (the
    pace), none after D + 1.5 (that tick runs with nothing new and leaves its slot open), then
    the late one at D + 2.05 and the next at D + 2.10: each is the latest of a tick of its own (a
    loop that ticked only on its grid would evaluate the next alone, at D + 2.5); when spinning
    both on arrival (the due tick of D + 2.0 takes the late one, a catch-up tick the next)."""
    executor, monitor, probe = ros
    loop, ticks = _loop_with_ticks(monitor, 2.0, wait)
    sent = {64_000: 0.05, 64_001: 0.55, 64_002: 1.05, 64_003: 2.05, 64_004: 2.10}
    try:
        deadline = _next_deadline(executor, probe, loop, ticks, wait)
        _send_at(probe, [(deadline + at, sec) for sec, at in sent.items()])
        spin_until(executor, lambda: any(sec == 64_004 for _, sec in ticks),
                   what='the tick that evaluates the last message')
    finally:
        loop.stop()
    first_seen = {}
    for now, sec in ticks:
        first_seen.setdefault(sec, now - deadline)
    new = [sec for (_, sec), (_, before) in zip(ticks[1:], ticks) if sec != before
           and sec is not None and sec >= 64_000]
    assert new == sorted(sent), ticks
    if wait == 'spin':
        late = {sec: round(first_seen[sec] - sent[sec], 3) for sec in (64_003, 64_004)}
        assert all(0.0 <= delay < 0.15 for delay in late.values()), late


def test_input_pace_holds_a_tick_only_when_the_next_message_is_due_sooner():
    from uwarm_manip.ros.tick_loop import InputPace
    pace = InputPace()
    assert pace.hold_s(10**9, False, 1.0) == 0.0     # nothing seen: no hold
    pace.note(1_000_000)
    assert pace.hold_s(1_900_000, True, 1.0) == 0.0  # one message: no pace yet
    for k in range(2, 40):                           # 1 ms apart, one duplicate arrival time
        pace.note(k * 1_000_000)
    pace.note(39_000_000)
    assert pace.gap_ns == pytest.approx(1_000_000)
    last = 39_000_000
    # a message in hand 0.3 ms old, the next due in 0.7 ms: tick now
    assert pace.hold_s(last + 300_000, True, 1.0) == 0.0
    # 0.8 ms old, the next due in 0.2 ms: wait for it and a quarter gap more
    assert pace.hold_s(last + 800_000, True, 1.0) == pytest.approx(450e-6)
    assert pace.hold_s(last + 800_000, True, 0.1e-3) == 0.0     # not due within 0.1 ms
    assert pace.hold_s(last + 1_200_000, True, 1.0) == 0.0     # overdue: tick with it now
    # nothing in hand: wait for the next while it is due or at most a quarter gap overdue
    assert pace.hold_s(last + 300_000, False, 1.0) == pytest.approx(950e-6)
    assert pace.hold_s(last + 1_200_000, False, 1.0) == pytest.approx(50e-6)
    assert pace.hold_s(last + 1_300_000, False, 1.0) == 0.0
    assert pace.hold_s(last + 300_000, False, 0.5e-3) == 0.0   # due after the wait allowed
    pace.note(last - 500_000)                        # an older arrival changes nothing
    assert pace.last_ns == last and pace.gap_ns == pytest.approx(1_000_000)
    pace.note(last + 3_000_000)                      # a 3 ms gap, averaged over 16
    assert pace.gap_ns == pytest.approx(1_000_000 + 2_000_000 / 16)


def test_tick_wait_and_cpu_affinity_at_runtime(ros):
    import os
    _, monitor, probe = ros
    names = list(monitor.arm.joint_names)
    cpu = sorted(os.sched_getaffinity(0))[-1]
    assert monitor.set_parameters([Parameter('tick_wait', value='spin'),
                                   Parameter('cpu_affinity', value=cpu)])[0].successful
    try:
        diag = publish_and_wait(ros, names, Q, QD)
        assert diag is not None
        assert_published_equal(probe, evaluate(monitor.arm, Q, QD, current=monitor.water_current))
        assert os.sched_getaffinity(monitor.loop.thread_id) == {cpu}
        for name, bad in (('tick_wait', 'busy'), ('tick_wait', 3), ('cpu_affinity', -2),
                          ('cpu_affinity', os.cpu_count()), ('cpu_affinity', 1.0),
                          ('cpu_affinity', True), ('cpu_affinity', 'any')):
            result = monitor.set_parameters([Parameter(name, value=bad)])[0]
            assert not result.successful, (name, bad)
            assert name in result.reason or 'type' in result.reason, result.reason   # rclpy's
        assert monitor.settings.tick_wait == 'spin' and monitor.settings.cpu == cpu
    finally:
        assert monitor.set_parameters([Parameter('tick_wait', value='sleep'),
                                       Parameter('cpu_affinity', value=-1)])[0].successful
    diag = publish_and_wait(ros, names, Q, 0.5 * QD)
    assert diag is not None and values_of(diag)['qd'] == json.dumps((0.5 * QD).tolist())
    assert os.sched_getaffinity(monitor.loop.thread_id) == os.sched_getaffinity(0)


def test_markers_are_built_only_while_someone_subscribes(ros, monkeypatch):
    import uwarm_manip.ros.monitor_tick as node_module  # the tick thread's functions
    executor, monitor, probe = ros
    names = list(monitor.arm.joint_names)
    built = []                  # per tick: False, and True where markers were built
    ticks, markers = node_module.measure_messages, node_module.marker_message

    def tick(*args, **kwargs):
        built.append(False)
        return ticks(*args, **kwargs)

    def marker(*args, **kwargs):
        built[-1] = True
        return markers(*args, **kwargs)

    monkeypatch.setattr(node_module, 'measure_messages', tick)
    monkeypatch.setattr(node_module, 'marker_message', marker)
    marker_subscription = next(s for s in probe.subscriptions if s.topic_name == MARKERS)
    probe.destroy_subscription(marker_subscription)
    try:
        spin_until(executor, lambda: monitor.publishing.markers.get_subscription_count() == 0,
                   what='the marker subscription gone')
        probe.clear()
        assert publish_and_wait(ros, names, Q, QD) is not None
        assert built and not any(built)                  # marker_rate_hz 0: every tick, if any
    finally:
        probe.create_subscription(MarkerArray, MARKERS,
                                  lambda msg: probe.received[MARKERS].append(msg), 100)
        spin_until(executor, lambda: monitor.publishing.markers.get_subscription_count() == 1,
                   what='the marker subscription back')
    built.clear()
    assert publish_and_wait(ros, names, Q, 0.9 * QD) is not None
    assert any(built)
    spin_until(executor, lambda: probe.last(MARKERS) is not None, what='markers again')


def test_best_effort_subscription_matches_best_effort_publishers():
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    session = running_monitor([
        Parameter('arm_file', value='config/arms/rov_arm_6dof.yaml'),
        Parameter('joint_states_reliability', value='best_effort'),
        Parameter('rate_hz', value=50.0), Parameter('stale_timeout_s', value=30.0)])
    executor, monitor, probe = next(session)
    try:
        best_effort = probe.create_publisher(
            JointState, '/joint_states',
            QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        spin_until(executor, lambda: best_effort.get_subscription_count() > 0,
                   what='a best-effort publisher matched')
        msg = JointState(name=list(monitor.arm.joint_names), position=Q.tolist(),
                         velocity=QD.tolist())
        msg.header.stamp.sec = 4242
        deadline = time.monotonic() + 10.0
        while probe.diagnostics_for((4242, 0)) is None:     # best effort: resend until seen
            assert time.monotonic() < deadline, 'no diagnostics for the best-effort JointState'
            best_effort.publish(msg)
            spin_for(executor, 0.05)
        spin_for(executor, 0.1)
        assert_published_equal(probe, evaluate(monitor.arm, Q, QD, current=monitor.water_current))
    finally:
        session.close()


def test_bad_joint_states_reliability_is_a_start_up_error():
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        with pytest.raises(ValueError, match='joint_states_reliability'):
            ManipulabilityMonitor(context=context, parameter_overrides=[
                Parameter('joint_states_reliability', value='sometimes')])
    finally:
        rclpy.shutdown(context=context)
