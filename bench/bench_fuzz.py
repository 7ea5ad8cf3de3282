"""Fuzz of the monitor node: --count (100,000) hostile JointStates and water currents into the
running node at --rate (1 kHz), and what came out.

The node runs as its own process (`python -m uwarm_manip.ros.node` of this tree, as
bench_node.py starts it; config/monitor.yaml, rate_hz 1000, a private DDS domain). This
process publishes a random mix of the kinds the node must survive — valid messages (any joint
order, extra joints with any values, NaN efforts)
and messages with exactly one defect each: no names, 1001-3000 names, a duplicate, arrays of
another length, a missing joint, NaN/inf, a position or velocity beyond the plausibility limits,
positions that difference into an implausible speed — and 5 % water currents (valid, NaN/inf,
beyond max_water_current, a foreign frame) and 10 % vehicle messages on /imu and /odometry
(valid, a quaternion of 1e200 components, NaN/inf, a zero quaternion, beyond the max_vehicle_*
limits up to 1.7e308, stamped in 2038, stamped 10 s back: time going back, which restarts the
estimate: more than the 2 s vehicle timeouts) and 1 % SetParameters requests (byte arrays for
doubles, deletions, wrong types, NaN, out of range, undeclared names, bad frames; and harmless
valid ones), each answered as expected or counted as a mismatch. It listens to every Float64 topic
and /diagnostics. A second phase (--descriptions N, default 60) restarts the node with
robot_description_source: topic (the bundled Alpha 5) and publishes N hostile descriptions one
after the other (not XML, empty, 10,000 joints, 5 MB, a mass of 1e300, a joint loop) while the
arm's JointStates flow at 100 Hz: every one refused and counted, the measures never silent, the
parameter service answering meanwhile.
With --window N (default 150, below the node's queue of 200) the
sender keeps at most N JointStates ahead of what the node's diagnostics say it took, so none is
lost in DDS and the counts must agree exactly; --window 0 sends open loop at --rate (a flood:
what the queue cannot hold is lost before the node). Printed: messages sent and expected
rejected per reason, against the node's own counts in its last diagnostics; crashes (the node
still running, no traceback, exit code 0 at the end, tick errors 0); non-finite Float64 values
received; the longest gap between two measures while valid input kept coming (max stall) and
the measures per second.
"""
import argparse
import math
import os
import random
import re
import subprocess
import sys
import time

from bench_node import NODE, ROOT, end_run, node_env, node_unavailable, spin_probe

KINDS = ('valid', 'valid', 'valid', 'no_names', 'too_many_names', 'duplicate_names',
         'length_mismatch', 'missing_joint', 'non_finite', 'implausible', 'jump')


def _parameter_requests():
    """(name, ParameterValue, accepted) of the hostile and valid SetParameters requests."""
    from rcl_interfaces.msg import ParameterType, ParameterValue

    def value(field, code, payload=None):
        msg = ParameterValue(type=code)
        if field is not None:
            setattr(msg, field, payload)
        return msg
    t = ParameterType
    return [
        ('water_current', value('byte_array_value', t.PARAMETER_BYTE_ARRAY, [b'a', b'b', b'c']),
         False),
        ('water_current', value('byte_array_value', t.PARAMETER_BYTE_ARRAY, [b'1', b'2', b'3']),
         False),
        ('imu_mount', value(None, t.PARAMETER_NOT_SET), False),             # ros2 param delete
        ('rate_hz', value('string_value', t.PARAMETER_STRING, 'fast'), False),
        ('marker_scale', value('double_value', t.PARAMETER_DOUBLE, math.nan), False),
        ('marker_scale', value('double_value', t.PARAMETER_DOUBLE, 1e300), False),
        ('no_such_parameter', value('double_value', t.PARAMETER_DOUBLE, 1.0), False),
        ('base_frame', value('string_value', t.PARAMETER_STRING, 'a b'), False),
        ('imu_mount', value('double_array_value', t.PARAMETER_DOUBLE_ARRAY, [1e300] * 6), False),
        ('media', value('string_array_value', t.PARAMETER_STRING_ARRAY, ['water', 'water']),
         False),
        ('max_vehicle_speed', value('bool_value', t.PARAMETER_BOOL, True), False),
        ('marker_scale', value('double_value', t.PARAMETER_DOUBLE, 0.002), True),
        ('diagnostics_rate_hz', value('integer_value', t.PARAMETER_INTEGER, 50), True),
    ]


VEHICLE_KINDS = ('valid', 'valid', 'valid', 'huge_quaternion', 'non_finite', 'zero_quaternion',
                 'beyond', 'future', 'back')


class Hostile:
    """Random hostile inputs with their expected outcome, and the node's differencing reference
    (as in test/test_node_fuzz.py): next() -> ('joint_state', msg, reason or None) or
    ('current', msg, accepted)."""

    def __init__(self, names, base_frame, limits, seed):
        from geometry_msgs.msg import Vector3Stamped
        from sensor_msgs.msg import JointState
        self.JointState, self.Vector3Stamped = JointState, Vector3Stamped
        self.names, self.base_frame, self.limits = list(names), base_frame, limits
        self.rng = random.Random(seed)
        self.stamp_ns = 1_000 * 10**9
        self.reference = None
        self.wide = [f'extra_{k}' for k in range(3000)]
        self.requests = _parameter_requests()

    def _msg(self, names, position, velocity=(), effort=()):
        msg = self.JointState(name=names, position=[float(v) for v in position],
                              velocity=[float(v) for v in velocity],
                              effort=[float(v) for v in effort])
        self.stamp_ns += 500_000
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(self.stamp_ns, 10**9)
        return msg

    def next(self):
        rng, n = self.rng, len(self.names)
        draw = rng.random()
        if draw < 0.05:
            return self._current()
        if draw < 0.15:
            return self._vehicle()
        if draw < 0.16:
            name, value, accepted = rng.choice(self.requests)
            return 'parameter', (name, value), accepted
        kind = rng.choice(KINDS)
        order = list(range(n))
        rng.shuffle(order)
        names = [self.names[i] for i in order]
        q = [rng.uniform(-3, 3) for _ in range(n)]
        qd = [rng.uniform(-2, 2) for _ in range(n)]
        effort = rng.choice([[], [math.nan] * n])
        k = rng.randrange(n)
        bad = rng.choice([math.nan, math.inf, -math.inf])
        if kind == 'valid':
            extra = rng.randrange(3)
            msg = self._msg(names + self.wide[:extra],
                            q + [rng.choice([math.nan, 1e300, 0.0]) for _ in range(extra)],
                            qd + [0.0] * extra, effort + [0.0] * extra if effort else [])
            self.reference = ([q[order.index(i)] for i in range(n)], self.stamp_ns)
            return 'joint_state', msg, None
        if kind == 'no_names':
            return 'joint_state', self._msg([], q), kind
        if kind == 'too_many_names':
            count = rng.randrange(1001, 3001)
            return 'joint_state', self._msg(names + self.wide[:count - n], [0.0] * count), kind
        if kind == 'duplicate_names':
            return 'joint_state', self._msg(names + [names[k]], q + [0.0], qd + [0.0]), kind
        if kind == 'length_mismatch':
            return 'joint_state', self._msg(names, q[:-1] if rng.random() < 0.5 else q,
                                            qd if rng.random() < 0.5 else qd[:-1],
                                            [0.0] * (n + 1)), kind
        if kind == 'missing_joint':
            return 'joint_state', self._msg(names[:k] + names[k + 1:], q[:k] + q[k + 1:]), kind
        if kind == 'non_finite':
            (q if rng.random() < 0.5 else qd)[k] = bad
            return 'joint_state', self._msg(names, q, qd, effort), kind
        if kind == 'implausible':
            if rng.random() < 0.5:
                q[k] = rng.choice([-1, 1]) * self.limits.joint_position * rng.uniform(1.001, 1e6)
            else:
                qd[k] = rng.choice([-1, 1]) * 10 ** rng.uniform(2.001, 308)
            return 'joint_state', self._msg(names, q, qd), kind
        # 'jump': positions only, differencing 10 x faster than max_joint_speed
        if self.reference is None:
            msg = self._msg(self.names, q)
            self.reference = (q, self.stamp_ns)
            return 'joint_state', msg, None
        ref_q, ref_stamp = self.reference
        jumped = list(ref_q)
        dt = (self.stamp_ns + 500_000 - ref_stamp) * 1e-9
        jumped[k] += rng.choice([-1, 1]) * 10 * self.limits.joint_speed * dt
        msg = self._msg(self.names, jumped)
        self.reference = (jumped, self.stamp_ns)
        return 'joint_state', msg, 'implausible'

    def _vehicle(self):
        """('imu' | 'odometry', msg, kind): kind 'valid', 'back' (used: a restart) or the
        defect the node refuses it for."""
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import Imu
        rng = self.rng
        kind = rng.choice(VEHICLE_KINDS)
        imu = rng.random() < 0.5
        msg = Imu() if imu else Odometry()
        stamp_ns = self.stamp_ns
        if kind == 'future':
            stamp_ns = 2_147_483_000 * 10**9
        elif kind == 'back':
            stamp_ns -= 10 * 10**9
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 10**9)
        quaternion = [0.0, 0.0, 0.0, 1.0]
        rates = [rng.uniform(-0.5, 0.5) for _ in range(3)]
        linear = ([rng.uniform(-1, 1) for _ in range(2)] + [9.81 + rng.uniform(-1, 1)] if imu
                  else [rng.uniform(-1, 1) for _ in range(3)])
        if kind == 'huge_quaternion':
            quaternion = [1e200, 0.0, 0.0, 1e200]
        elif kind == 'zero_quaternion':
            quaternion = [0.0] * 4
        elif kind == 'non_finite':
            (rates if rng.random() < 0.5 else linear)[rng.randrange(3)] = rng.choice(
                [math.nan, math.inf, -math.inf])
        elif kind == 'beyond':
            (rates if rng.random() < 0.5 else linear)[rng.randrange(3)] = rng.choice(
                [-1, 1]) * 10 ** rng.uniform(2.7, 308.2)
        if imu:
            o, w, a = msg.orientation, msg.angular_velocity, msg.linear_acceleration
        else:
            o, w, a = (msg.pose.pose.orientation, msg.twist.twist.angular,
                       msg.twist.twist.linear)
        o.x, o.y, o.z, o.w = quaternion
        w.x, w.y, w.z = rates
        a.x, a.y, a.z = linear
        return ('imu' if imu else 'odometry'), msg, kind

    def _current(self):
        rng = self.rng
        msg = self.Vector3Stamped()
        vector = [rng.uniform(-2, 2) for _ in range(3)]
        kind = rng.choice(['valid', 'non_finite', 'beyond', 'foreign_frame'])
        if kind == 'non_finite':
            vector[rng.randrange(3)] = rng.choice([math.nan, math.inf])
        elif kind == 'beyond':
            vector[rng.randrange(3)] = rng.choice([-1, 1]) * 10 ** rng.uniform(1.31, 308)
        msg.header.frame_id = 'elsewhere' if kind == 'foreign_frame' else self.base_frame
        msg.vector.x, msg.vector.y, msg.vector.z = vector
        return 'current', msg, kind == 'valid'


def taken_by_node(out):
    """JointStates the node took (received + rejected) by its last diagnostics."""
    diag = out['diagnostics']
    if diag is None:
        return 0
    values = {kv.key: kv.value for kv in diag.status[0].values}
    return int(values.get('received', 0)) + int(values.get('rejected', 0))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--count', type=int, default=100_000, help='messages to send (100000)')
    parser.add_argument('--rate', type=float, default=1000.0, help='messages per second (1000)')
    parser.add_argument('--seed', type=int, default=16, help='random seed (16)')
    parser.add_argument('--window', type=int, default=150,
                        help='JointStates in flight at most, by the node\'s diagnostics (150; '
                             '0: open loop)')
    parser.add_argument('--descriptions', type=int, default=60,
                        help='hostile robot_description messages of the second phase (60; 0: '
                             'none)')
    args = parser.parse_args(argv)
    problem = node_unavailable('bench_fuzz')
    if problem:
        print(problem, file=sys.stderr)
        return 2
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Float64

    from uwarm_manip.description.arm_file import load_arm
    from uwarm_manip.files.paths import package_file
    from uwarm_manip.inputs.joint_states import DEFAULT_LIMITS, REJECT_REASONS
    from uwarm_manip.ros.topics import FLOAT64, OutputConfig, output_topics

    arm = load_arm(package_file('config/arms/rov_arm_6dof.yaml'))
    env = node_env()
    os.environ.update(env)
    node = subprocess.Popen([*NODE, '--ros-args', '--params-file', 'config/monitor.yaml',
                             '-p', 'rate_hz:=1000.0', '-p', 'stale_timeout_s:=3600.0',
                             '-p', 'diagnostics_rate_hz:=50.0',        # the window's feedback
                             '-p', 'imu_topic:=/imu', '-p', 'odometry_topic:=/odometry',
                             '-p', 'imu_qos_reliability:=reliable',
                             '-p', 'odometry_qos_reliability:=reliable',
                             '-p', 'imu_timeout_s:=2.0', '-p', 'odometry_timeout_s:=2.0'],
                            cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = rclpy.create_node('fuzz_probe', context=context)
    measure_topic = '/manipulability_monitor/kinematic/measure'
    floats = [t for t, kind in output_topics(OutputConfig.for_arm(arm)).items() if kind == FLOAT64]
    out = {'floats': 0, 'non_finite': 0, 'measures': [], 'diagnostics': None}

    def on_float(msg, topic):
        out['floats'] += 1
        if not math.isfinite(msg.data):
            out['non_finite'] += 1
        if topic == measure_topic:
            out['measures'].append(time.monotonic())

    for topic in floats:
        probe.create_subscription(Float64, topic, lambda m, t=topic: on_float(m, t), 1000)
    probe.create_subscription(DiagnosticArray, '/diagnostics',
                              lambda m: out.__setitem__('diagnostics', m), 100)
    joint_states = probe.create_publisher(JointState, '/joint_states', QoSProfile(depth=1000))
    currents = probe.create_publisher(Vector3Stamped, '/water_current', QoSProfile(depth=1000))
    vehicle = {'imu': probe.create_publisher(Imu, '/imu', QoSProfile(depth=1000)),
               'odometry': probe.create_publisher(Odometry, '/odometry', QoSProfile(depth=1000))}
    executor, spinner = spin_probe(probe, context)
    hostile = Hostile(arm.joint_names, arm.base_frame, DEFAULT_LIMITS, args.seed)
    expected = {reason: 0 for reason in REJECT_REASONS}
    sent = {'joint_state': 0, 'current': 0, 'imu': 0, 'odometry': 0, 'parameter': 0}
    answers = []                       # (future, accepted expected)
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.srv import SetParameters
    setter = probe.create_client(SetParameters, '/manipulability_monitor/set_parameters')
    accepted, rejected_current = 0, 0
    refused_vehicle, back = {'imu': 0, 'odometry': 0}, 0
    try:
        deadline = time.monotonic() + 30.0
        while joint_states.get_subscription_count() == 0 or currents.get_subscription_count() == 0 \
                or not all(p.get_subscription_count() for p in vehicle.values()) \
                or not setter.service_is_ready() \
                or not all(probe.count_publishers(t) for t in floats):
            if time.monotonic() > deadline or node.poll() is not None:
                raise RuntimeError('the monitor node did not come up')
            time.sleep(0.05)
        time.sleep(1.0)
        period = 1.0 / args.rate
        started = next_time = time.monotonic()
        for index in range(args.count):
            if index and index % 10_000 == 0:
                print(f'{index} sent, {time.monotonic() - started:.0f} s', flush=True)
            channel, msg, outcome = hostile.next()
            while args.window and taken_by_node(out) < sent['joint_state'] - args.window:
                time.sleep(0.0005)
            sent[channel] += 1
            if channel == 'joint_state':
                joint_states.publish(msg)
                if outcome is None:
                    accepted += 1
                else:
                    expected[outcome] += 1
            elif channel == 'parameter':
                name, value = msg
                request = SetParameters.Request(parameters=[ParameterMsg(name=name, value=value)])
                answers.append((setter.call_async(request), outcome))
            elif channel == 'current':
                currents.publish(msg)
                rejected_current += not outcome
            else:
                vehicle[channel].publish(msg)
                refused_vehicle[channel] += outcome not in ('valid', 'back', 'huge_quaternion')
                back += outcome == 'back'
            next_time += period
            delay = next_time - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -0.05:             # fell behind: no burst to catch up
                next_time = time.monotonic()
        sending = time.monotonic() - started
        hostile.reference = None
        final = hostile._msg(list(arm.joint_names), [0.1] * arm.dof, [0.1] * arm.dof)
        joint_states.publish(final)
        accepted += 1
        stamp = (final.header.stamp.sec, final.header.stamp.nanosec)
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            diag = out['diagnostics']
            if diag is not None and (diag.header.stamp.sec, diag.header.stamp.nanosec) == stamp:
                break
            time.sleep(0.05)
        deadline = time.monotonic() + 30.0
        while not all(future.done() for future, _ in answers) and time.monotonic() < deadline:
            time.sleep(0.05)
        alive = node.poll() is None
    finally:
        stderr = end_run(node, executor, spinner, probe, context)
    values = {kv.key: kv.value for kv in out['diagnostics'].status[0].values} \
        if out['diagnostics'] is not None else {}
    gaps = [b - a for a, b in zip(out['measures'], out['measures'][1:])]
    print(f'monitor fuzz: {args.count} messages at {args.rate:g}/s at most '
          f'({args.count / sending:.0f}/s, {sending:.1f} s), window {args.window or "none"}, '
          f'seed {args.seed}, {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}')
    print(f'sent: {sent["joint_state"]} JointStates ({accepted} valid incl. the final one), '
          f'{sent["current"]} water currents ({rejected_current} hostile), {sent["imu"]} Imu, '
          f'{sent["odometry"]} Odometry ({refused_vehicle["imu"]} + '
          f'{refused_vehicle["odometry"]} to refuse, {back} stamped 10 s back)')
    print(f'{"reason":18s} {"expected":>9s} {"node":>9s}')
    for reason in REJECT_REASONS:
        print(f'{reason:18s} {expected[reason]:9d} {values.get("rejected/" + reason, "-"):>9s}')
    print(f'{"received":18s} {accepted:9d} {values.get("received", "-"):>9s}')
    print(f'{"rejected currents":18s} {rejected_current:9d} '
          f'{values.get("rejected_water_current", "-"):>9s}')
    for kind in ('imu', 'odometry'):
        print(f'{"rejected " + kind:18s} {refused_vehicle[kind]:9d} '
              f'{values.get("rejected_" + kind, "-"):>9s}')
    print(f'{"vehicle restarts":18s} {"<=" + str(back):>9s} '
          f'{values.get("vehicle_restarts", "-"):>9s}  (time going back; two in one tick are one)')
    unanswered = sum(not future.done() for future, _ in answers)
    mismatched = sum(future.done() and future.result().results[0].successful != accepted
                     for future, accepted in answers)
    print(f'{"parameter requests":18s} {sent["parameter"]:9d} sent, '
          f'{sum(not a for _, a in answers)} hostile: {mismatched} answered otherwise than '
          f'expected, {unanswered} unanswered')
    taken = sum(int(values.get(k, 0)) for k in values
                if k.startswith('rejected/')) + int(values.get('received', 0))
    print(f'JointStates that never reached the node (its queue of 200 overflowed): '
          f'{sent["joint_state"] + 1 - taken}')
    crashed = (not alive or node.returncode != 0 or 'Traceback' in stderr
               or values.get('tick_errors') != '0')
    print(f'crashes: {int(crashed)} (node alive to the end: {alive}, exit code '
          f'{node.returncode}, tick_errors {values.get("tick_errors")}, tracebacks '
          f'{stderr.count("Traceback")})')
    print(f'Float64 received: {out["floats"]}, non-finite: {out["non_finite"]}')
    print(f'measures: {len(out["measures"])} ({len(out["measures"]) / sending:.0f}/s), max stall '
          f'(longest gap between two) {max(gaps) * 1e3:.1f} ms, p99 '
          f'{sorted(gaps)[int(0.99 * len(gaps))] * 1e3:.1f} ms' if gaps else 'measures: none')
    summary = [line for line in stderr.splitlines() if 'ticks ' in line]
    print(f'node: {summary[-1] if summary else stderr.strip()[-300:]}')
    failed = crashed or out['non_finite'] or mismatched or unanswered
    if args.descriptions:
        failed = description_phase(args, env) or failed
    return 1 if failed else 0


def _hostile_descriptions(urdf):
    """(label, XML text) of descriptions the node must refuse, `urdf` a valid one to vary."""
    chain = ['<robot name="long"><link name="l0"/>']
    for k in range(10_000):
        chain.append(f'<link name="l{k + 1}"/><joint name="j{k}" type="revolute"><parent '
                     f'link="l{k}"/><child link="l{k + 1}"/><axis xyz="0 0 1"/><limit '
                     f'effort="1" velocity="1" lower="-1" upper="1"/></joint>')
    chain.append('</robot>')
    heavy = re.sub(r'<mass value="[^"]*"', '<mass value="1e300"', urdf, count=1)
    looped = ('<robot name="loop"><link name="a"/><link name="b"/>'
              '<joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>'
              '<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>')
    return [('not XML', 'not xml <<<'), ('empty', ''), ('10,000 joints', ''.join(chain)),
            ('5 MB', urdf + ' ' * 5_000_000), ('a mass of 1e300', heavy),
            ('a joint loop', looped)]


def description_phase(args, env):
    """The second phase (see the module docstring); True when something failed."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.msg import ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64, String

    from uwarm_manip.description.urdf import load_urdf_arm
    from uwarm_manip.files.paths import package_file

    urdf_path = package_file('config/urdf/alpha5_bluerov.urdf')
    hydro = package_file('config/urdf/alpha5_bluerov_hydro.yaml')
    arm = load_urdf_arm(urdf_path, hydro)
    with open(urdf_path) as stream:
        urdf = stream.read()
    node = subprocess.Popen([*NODE, '--ros-args', '-p', 'robot_description_source:=topic',
                             '-p', f'hydrodynamics_file:={hydro}', '-p', 'rate_hz:=100.0',
                             '-p', 'stale_timeout_s:=3600.0', '-p', 'diagnostics_rate_hz:=20.0'],
                            cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = rclpy.create_node('fuzz_descriptions', context=context)
    out = {'measures': [], 'refused': 0, 'diagnostics': 0}

    def on_diagnostics(msg):
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if 'received' in values:
                out['diagnostics'] += 1
                out['refused'] = int(values.get('descriptions_refused', 0))

    probe.create_subscription(Float64, '/manipulability_monitor/kinematic/measure',
                              lambda m: out['measures'].append(time.monotonic()), 1000)
    probe.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 100)
    description = probe.create_publisher(String, '/robot_description', QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    joint_states = probe.create_publisher(JointState, '/joint_states', QoSProfile(depth=100))
    setter = probe.create_client(SetParameters, '/manipulability_monitor/set_parameters')
    executor, spinner = spin_probe(probe, context)
    hostile = _hostile_descriptions(urdf)
    names = list(arm.joint_state_names)
    stamp_ns = [2_000 * 10**9]

    def feed(seconds):
        """JointStates at 100 Hz for `seconds`."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            stamp_ns[0] += 10_000_000
            msg = JointState(name=names, position=[0.1] * len(names),
                             velocity=[0.05] * len(names))
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns[0], 10**9)
            joint_states.publish(msg)
            time.sleep(0.01)

    answers, refused_expected, waits = [], 0, []
    try:
        description.publish(String(data=urdf))
        deadline = time.monotonic() + 60.0
        while not out['measures']:
            if time.monotonic() > deadline or node.poll() is not None:
                raise RuntimeError('the monitor node did not evaluate the Alpha 5')
            feed(0.1)
        started = time.monotonic()
        for k in range(args.descriptions):
            label, text = hostile[k % len(hostile)]
            before = out['refused']
            description.publish(String(data=text))
            refused_expected += 1
            sent = time.monotonic()
            request = SetParameters.Request(parameters=[ParameterMsg(
                name='marker_scale', value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                                          double_value=0.002))])
            answers.append((sent, setter.call_async(request)))
            while out['refused'] <= before and time.monotonic() < sent + 120.0:
                feed(0.05)
            waits.append((time.monotonic() - sent, label))
        feed(1.0)
        elapsed = time.monotonic() - started
        alive = node.poll() is None
    finally:
        stderr = end_run(node, executor, spinner, probe, context)
    gaps = [b - a for a, b in zip(out['measures'], out['measures'][1:])]
    answered = [future.done() and future.result().results[0].successful for _, future in answers]
    slowest = max(waits)
    crashed = not alive or node.returncode != 0 or 'Traceback' in stderr
    print(f'descriptions: {args.descriptions} hostile robot_description messages in '
          f'{elapsed:.1f} s ({", ".join(label for label, _ in hostile)}), JointStates at 100 Hz')
    print(f'refused: expected {refused_expected}, node {out["refused"]}; slowest refusal '
          f'{slowest[0]:.2f} s ({slowest[1]}); parameter requests answered meanwhile '
          f'{sum(answered)}/{len(answers)}')
    print(f'measures: {len(out["measures"])}, max stall {max(gaps) * 1e3:.1f} ms' if gaps
          else 'measures: none')
    print(f'crashes: {int(crashed)} (node alive to the end: {alive}, exit code {node.returncode}, '
          f'tracebacks {stderr.count("Traceback")})')
    return (crashed or out['refused'] != refused_expected or not all(answered)
            or not gaps or max(gaps) > 1.0)


if __name__ == '__main__':
    sys.exit(main())
