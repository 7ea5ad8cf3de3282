"""The monitor in sim time (use_sim_time, a /clock publisher here) and its markers' lifetime,
labels and DELETEALL; `play --clock` publishing the bag's time. In-process, DDS isolated by
conftest.py.

Oracles: the times this test puts on /clock (every stamp the node makes must be one of them,
never 0 and never wall time), the bag's own log times for `play --clock`, and the documented
contract (STALE only after stale_timeout_s of sim time, one DELETEALL per stale episode)."""
import threading

import pytest
import rclpy
from bag_fixtures import PAPER_BAGS
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from test_node import QD, Q, spin_for, spin_until, values_of
from visualization_msgs.msg import Marker, MarkerArray

from uwarm_manip.apps.cli import main
from uwarm_manip.bag.play import BagPlayer, bag_joint_states
from uwarm_manip.ros.node import ManipulabilityMonitor

MARKERS = '/manipulability_monitor/ellipsoids'
STALE_TIMEOUT = 0.5


@pytest.fixture
def sim():
    """(executor, monitor, probe, received) with the monitor on use_sim_time."""
    context = rclpy.Context()
    rclpy.init(context=context)
    monitor = ManipulabilityMonitor(context=context, parameter_overrides=[
        Parameter('use_sim_time', value=True),
        Parameter('arm_file', value='config/arms/rov_arm_6dof.yaml'),
        Parameter('rate_hz', value=50.0), Parameter('stale_timeout_s', value=STALE_TIMEOUT),
        Parameter('marker_rate_hz', value=2.0), Parameter('diagnostics_rate_hz', value=0.0)])
    probe = rclpy.create_node('sim_probe', context=context)
    received = {'/diagnostics': [], MARKERS: []}
    probe.create_subscription(DiagnosticArray, '/diagnostics', received['/diagnostics'].append,
                              100)
    probe.create_subscription(MarkerArray, MARKERS, received[MARKERS].append, 100)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(monitor)
    executor.add_node(probe)
    try:
        yield executor, monitor, probe, received
    finally:
        executor.shutdown()
        monitor.destroy_node()
        probe.destroy_node()
        rclpy.shutdown(context=context)


def publishers(executor, probe):
    """The probe's /clock and /joint_states publishers, once the monitor subscribed."""
    clock = probe.create_publisher(Clock, '/clock', 10)
    joints = probe.create_publisher(JointState, '/joint_states', 10)
    spin_until(executor, lambda: clock.get_subscription_count() > 0
               and joints.get_subscription_count() > 0, what='the monitor subscribed')
    return clock, joints


def stamp_of(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_sim_time_staleness_stamps_and_one_deleteall_per_stale_episode(sim):
    executor, monitor, probe, received = sim
    clock, joints = publishers(executor, probe)
    spin_for(executor, 0.5)              # no /clock yet: nothing is published (no stamp 0)
    assert received['/diagnostics'] == [] and received[MARKERS] == []
    published = set()

    def set_clock(seconds):
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = int(seconds), round(seconds % 1 * 1e9)
        clock.publish(msg)
        published.add(round(seconds, 6))
        spin_until(executor, lambda: abs(monitor.get_clock().now().nanoseconds * 1e-9
                                         - seconds) < 1e-6, what=f'the node clock at {seconds}')

    set_clock(1000.0)
    spin_until(executor, lambda: received['/diagnostics'] and received[MARKERS],
               what='STALE and DELETEALL before any input')
    first = received['/diagnostics'][0]
    assert first.status[0].level == DiagnosticStatus.STALE and stamp_of(first) == 1000.0
    assert received[MARKERS][0].markers[0].action == Marker.DELETEALL

    def send(sec):
        published.add(float(sec))           # the JointState stamp the outputs carry
        msg = JointState(name=list(monitor.arm.joint_names), position=Q.tolist(),
                         velocity=QD.tolist())
        msg.header.stamp.sec = sec
        joints.publish(msg)
        spin_until(executor, lambda: any(stamp_of(d) == sec and d.status[0].level
                                         != DiagnosticStatus.STALE
                                         for d in received['/diagnostics']),
                   what=f'diagnostics of the JointState stamped {sec}')

    for episode in range(2):
        base = 1000.0 + 10 * episode
        set_clock(base)                     # staleness counts from the receipt, node clock
        received['/diagnostics'].clear()
        received[MARKERS].clear()
        send(int(base))
        set_clock(base + 0.2 * STALE_TIMEOUT)
        spin_for(executor, 1.5 * STALE_TIMEOUT + 0.2)     # wall time passes, sim time does not
        assert not any(d.status[0].level == DiagnosticStatus.STALE
                       and stamp_of(d) > base for d in received['/diagnostics'])
        set_clock(base + 3.0 * STALE_TIMEOUT)
        spin_until(executor, lambda: sum(d.status[0].level == DiagnosticStatus.STALE
                                         and stamp_of(d) > base
                                         for d in received['/diagnostics']) >= 2,
                   timeout=15.0, what='two STALE diagnostics (repeated while stale)')
        stale = [d for d in received['/diagnostics'] if d.status[0].level == DiagnosticStatus.STALE
                 and stamp_of(d) > base]
        assert all(stamp_of(d) == base + 3.0 * STALE_TIMEOUT for d in stale)
        assert float(values_of(stale[0])['age_s']) == pytest.approx(3.0 * STALE_TIMEOUT, abs=1e-3)
        deletes = [m for m in received[MARKERS] if m.markers[0].action == Marker.DELETEALL
                   and stamp_of(m.markers[0]) > base]
        assert len(deletes) == 1
        assert stamp_of(deletes[0].markers[0]) == base + 3.0 * STALE_TIMEOUT
        for msg in received['/diagnostics'] + received[MARKERS]:
            stamps = [stamp_of(m) for m in msg.markers] if hasattr(msg, 'markers') \
                else [stamp_of(msg)]
            assert all(round(s, 6) in published for s in stamps), stamps


def test_markers_have_a_finite_lifetime_and_labels_with_units(sim):
    executor, monitor, probe, received = sim
    clock, joints = publishers(executor, probe)
    msg = Clock()
    msg.clock.sec = 50
    clock.publish(msg)
    spin_until(executor, lambda: monitor.get_clock().now().nanoseconds > 0, what='the clock')
    state = JointState(name=list(monitor.arm.joint_names), position=Q.tolist(),
                       velocity=QD.tolist())
    state.header.stamp.sec = 50
    joints.publish(state)
    spin_until(executor, lambda: any(m.markers[0].action == Marker.ADD
                                     for m in received[MARKERS]), what='markers')
    markers = next(m for m in received[MARKERS] if m.markers[0].action == Marker.ADD).markers
    expected = max(3 / 2.0, STALE_TIMEOUT)            # three marker periods at 2 Hz
    for marker in markers:
        if marker.action == Marker.ADD:
            assert marker.lifetime.sec + marker.lifetime.nanosec * 1e-9 == pytest.approx(expected)
    labels = [m.text for m in markers if m.type == Marker.TEXT_VIEW_FACING]
    assert len(labels) == 6 and all(text.endswith(' (m/s^2)^3') for text in labels), labels
    assert labels[0].startswith('water inertia_only: ')


def test_play_clock_publishes_the_bag_time():
    bag = PAPER_BAGS[1]
    log_times = [log for log, _ in bag_joint_states(bag, '/joint_states')]
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('clock_probe', context=context)
    clocks, states = [], []
    node.create_subscription(Clock, '/clock',
                             lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), 1000)
    node.create_subscription(JointState, '/joint_states', states.append, 1000)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        player = BagPlayer(node, bag, rate=4.0, clock_hz=200.0)
        spin_until(executor, lambda: player.clock.get_subscription_count() > 0
                   and player.wait_for_subscribers(0.0), what='the player matched')
        worker = threading.Thread(target=player.run)
        worker.start()
        while worker.is_alive():
            executor.spin_once(timeout_sec=0.01)
        spin_for(executor, 0.3)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    assert len(states) == len(log_times)
    assert clocks[0] == log_times[0]
    assert clocks == sorted(clocks) and clocks[-1] <= log_times[-1]
    assert len(clocks) > len(log_times) / 4        # ~200 Hz over the 25 s bag played at 4x
    assert all(c in range(log_times[0], log_times[-1] + 1) for c in clocks)


def test_play_clock_rate_must_be_positive(capsys):
    assert main(['play', PAPER_BAGS[0], '--clock', '-5']) == 2
    assert '--clock: must be a rate' in capsys.readouterr().err
