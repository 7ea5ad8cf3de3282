"""uwarm_manip.ros.decoding (the compiled JointState decoder of `ros._codec`) against the
Python route it replaces: rclpy's deserializer followed by the input contract's checks as
`inputs.joint_states.joint_state_to_sample` made them before the compiled decoder existed
(copied below as `oracle_sample`, texts and all, so that a change of either is seen).

Hypothesis-generated JointStates (names of the arm, extras, duplicates; lengths that match or
not; NaN, inf, values beyond the limits; all-NaN velocities) and hostile bytes (every
truncation of a message, sequence lengths beyond the buffer, 10^6 + 1 names, wrong
encapsulation, random bytes): the decoder accepts exactly what the oracle accepts, with the
same values and stamps, and refuses the rest with the same reason and text; bytes that are no
JointState are DamagedMessage, never a crash.
"""
import contextlib
import math
import struct
from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from uwarm_manip.description.arm import LockedJoint
from uwarm_manip.inputs.joint_states import (
    DEFAULT_LIMITS,
    MAX_NAMES,
    InputLimits,
    JointStateError,
    listing,
    time_to_seconds,
)
from uwarm_manip.ros.decoding import DamagedMessage, RawJointStates

ARM = ('shoulder', 'elbow', 'wrist')
EXTRA = ('gripper', 'camera_tilt', 'x' * 60, 'é')
LOCKED = (LockedJoint(name='tilt', state_name='camera_tilt', value=0.1, lower=-0.5, upper=0.5),)


# --------------------------------------------------------------- the oracle (the old Python route)

def _checked(selected, field, names, limit, parameter, unit):
    """`selected` (the arm joints' values of one field) if finite and within `limit`."""
    bad = ~np.isfinite(selected)
    if bad.any():
        which = listing(names[i] for i in np.flatnonzero(bad))
        raise OracleError(field, f'non-finite value for joint(s) {which}', 'non_finite')
    beyond = np.abs(selected) > limit
    if beyond.any():
        k = int(np.flatnonzero(beyond)[0])
        raise OracleError(field, f'{selected[k]:.4g} {unit} for joint {listing([names[k]])} '
                              f'is beyond {parameter} {limit:g}', 'implausible')
    return selected


def oracle_sample(msg, joint_names, limits=DEFAULT_LIMITS):
    """(q, qd or None, stamp seconds) of the arm's `joint_names` from a JointState `msg`.

    qd is None when the message carries no velocities for the arm: an empty `velocity`, or NaN
    for every arm joint (ros2_control's joint_state_broadcaster publishes NaN for a joint
    without a velocity interface; NaN for some arm joints only is refused). Raises
    JointStateError for no names, more than MAX_NAMES names, duplicate names, an array whose
    length differs from `name` (an empty velocity/effort is allowed), a missing arm joint,
    NaN/inf in an arm joint's position or velocity, or one beyond `limits` (InputLimits).
    Efforts are not used (the model computes torques; ros2_control's joint_state_broadcaster
    fills the effort of a joint without an effort interface with NaN), so only their number
    is checked.
    """
    names = msg.name
    count = len(names)
    if not count:
        raise OracleError('name', 'is empty (joints are matched by name)', 'no_names')
    if count > MAX_NAMES:
        raise OracleError('name', f'has {count} names, more than the {MAX_NAMES} accepted',
                              'too_many_names')
    lookup = {name: k for k, name in enumerate(names)}
    if len(lookup) != count:
        duplicates = [n for n, c in Counter(names).items() if c > 1]
        raise OracleError('name', f'duplicate joint name(s) {listing(duplicates)}',
                              'duplicate_names')
    for field in ('position', 'velocity', 'effort'):
        length = len(getattr(msg, field))
        if length != count and not (field != 'position' and length == 0):
            raise OracleError(field, f'has {length} values for {count} names',
                                  'length_mismatch')
    missing = [name for name in joint_names if name not in lookup]
    if missing:
        raise OracleError('name', f'missing joint(s) {listing(missing)}', 'missing_joint')
    index = [lookup[name] for name in joint_names]
    q = _checked(np.asarray(msg.position, dtype=float)[index], 'position', joint_names,
                 limits.joint_position, 'max_joint_position', 'rad | m')
    qd = None
    if len(msg.velocity):
        velocity = np.asarray(msg.velocity, dtype=float)[index]
        if not np.isnan(velocity).all():      # all NaN: no velocity interfaces (ros2_control)
            qd = _checked(velocity, 'velocity', joint_names, limits.joint_speed,
                          'max_joint_speed', 'rad/s | m/s')
    return q, qd, time_to_seconds(msg.header.stamp)


class OracleError(JointStateError):
    pass


# ------------------------------------------------------------------------------- helpers

def serialized(names, position, velocity=(), effort=(), sec=12, nanosec=345):
    msg = JointState(name=list(names), position=[float(v) for v in position],
                     velocity=[float(v) for v in velocity], effort=[float(v) for v in effort])
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.header.frame_id = 'base'
    return serialize_message(msg)


def same_outcome(data, decoder=None, limits=DEFAULT_LIMITS):
    """The decoder's outcome for `data` equals the oracle's (after rclpy's deserializer)."""
    decoder = decoder or RawJointStates(ARM, LOCKED, limits)
    try:
        msg = deserialize_message(data, JointState)
    except Exception:
        msg = None
    if msg is None:
        with pytest.raises(DamagedMessage):
            decoder.decode(data)
        return 'damaged'
    try:
        want = oracle_sample(msg, ARM, limits)
    except JointStateError as exc:
        with pytest.raises(JointStateError) as got:
            decoder.decode(data)
        assert type(got.value) is JointStateError
        assert (str(got.value), got.value.reason, got.value.field) == \
            (str(exc), exc.reason, exc.field)
        return exc.reason
    sec, nanosec, q, qd, locked = decoder.decode(data)
    assert (sec, nanosec) == (msg.header.stamp.sec, msg.header.stamp.nanosec)
    assert sec + nanosec * 1e-9 == want[2] == time_to_seconds(msg.header.stamp)
    np.testing.assert_array_equal(q, want[0])
    assert (qd is None) == (want[1] is None)
    if qd is not None:
        np.testing.assert_array_equal(qd, want[1])
    lookup = {n: k for k, n in enumerate(msg.name)}
    k = lookup.get('camera_tilt')
    carried = msg.position[k] if k is not None and math.isfinite(msg.position[k]) else math.nan
    expected = LOCKED[0].clamp(carried) if not math.isnan(carried) else math.nan
    assert (math.isnan(locked[0]) and math.isnan(expected)) or locked[0] == expected
    return 'accepted'


# --------------------------------------------------------------------------------- tests

value = st.one_of(st.floats(-2e3, 2e3), st.sampled_from([math.nan, math.inf, -math.inf, 1e300]))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_generated_messages_decode_as_the_oracle(data):
    names = data.draw(st.lists(st.sampled_from(ARM + EXTRA), max_size=7))
    if data.draw(st.booleans()):
        names = list(dict.fromkeys(names))              # mostly distinct names
    count = len(names)
    lengths = [count if data.draw(st.integers(0, 5)) else data.draw(st.integers(0, 9))
               for _ in range(3)]
    position = data.draw(st.lists(value, min_size=lengths[0], max_size=lengths[0]))
    if data.draw(st.booleans()):
        lengths[1] = 0 if data.draw(st.booleans()) else lengths[1]
    velocity = data.draw(st.lists(value, min_size=lengths[1], max_size=lengths[1]))
    if velocity and data.draw(st.booleans()):
        velocity = [math.nan] * len(velocity)           # no velocity interfaces
    effort = data.draw(st.lists(value, min_size=lengths[2], max_size=lengths[2]))
    limits = data.draw(st.sampled_from([DEFAULT_LIMITS, InputLimits(joint_position=3.0,
                                                                    joint_speed=1.5)]))
    same_outcome(serialized(names, position, velocity, effort,
                            sec=data.draw(st.integers(-2**31, 2**31 - 1)),
                            nanosec=data.draw(st.integers(0, 2**32 - 1))), limits=limits)


def test_every_reason_is_reached_with_the_oracles_text():
    cases = {
        'no_names': serialized([], []),
        'duplicate_names': serialized(['elbow', 'shoulder', 'elbow', 'wrist'], [0.0] * 4),
        'length_mismatch': serialized(ARM, [0.0] * 3, [0.0] * 2),
        'missing_joint': serialized(['shoulder', 'wrist'], [0.0] * 2),
        'non_finite': serialized(ARM, [0.0, math.nan, math.inf]),
        'implausible': serialized(ARM, [0.0, 0.0, 0.0], [0.0, 101.0, 0.0]),
        'accepted': serialized(ARM + ('camera_tilt',), [0.1, 0.2, 0.3, 0.9], [1.0] * 4),
    }
    for reason, data in cases.items():
        assert same_outcome(data) == reason
    # the fast path (same names as the last good message) still checks lengths and values
    decoder = RawJointStates(ARM, LOCKED)
    for data in (cases['accepted'], serialized(ARM + ('camera_tilt',), [0.1] * 4, [1.0] * 3),
                 serialized(ARM + ('camera_tilt',), [0.1, math.nan, 0.0, 0.0]),
                 cases['accepted']):
        same_outcome(data, decoder)


def test_too_many_names_is_refused_with_its_count():
    names = [f'j{k}' for k in range(10**6 + 1)]
    data = serialized(names, np.zeros(len(names)))
    with pytest.raises(JointStateError, match=f'has {len(names)} names, more than the '
                                              f'{MAX_NAMES} accepted') as info:
        RawJointStates(ARM).decode(data)
    assert info.value.reason == 'too_many_names'


def test_hostile_bytes_are_damaged_never_a_crash():
    data = serialized(ARM + ('gripper',), [0.1, 0.2, 0.3, 0.0], [0.0] * 4, [0.0] * 4)
    outcomes = Counter(same_outcome(data[:cut]) for cut in range(len(data)))
    assert outcomes['damaged'] > len(data) // 2
    decoder = RawJointStates(ARM)
    # the name sequence's length (after the stamp and the frame id 'base') beyond the buffer
    at = 4 + 8 + 4 + 8
    for length in (5, 2**31 - 1, 2**32 - 1):
        hostile = data[:at] + struct.pack('<I', length) + data[at + 4:]
        with pytest.raises(DamagedMessage):
            decoder.decode(hostile)
    for header in (b'\x00\x02\x00\x00', b'\x01\x00\x00\x00', b'\x00\x0a\x00\x00'):
        with pytest.raises(DamagedMessage, match='not plain CDR'):
            decoder.decode(header + data[4:])


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes(blob):
    with contextlib.suppress(DamagedMessage, JointStateError):
        RawJointStates(ARM).decode(b'\x00\x01\x00\x00' + blob)


def test_many_at_once_equals_one_by_one():
    raws = [serialized(ARM, [0.1, 0.2, 0.3], [0.5, 0.5, 0.5], sec=1, nanosec=k)
            for k in range(5)]
    raws.insert(2, serialized(['shoulder'], [0.0]))
    raws.insert(4, serialized(ARM, [0.1, 0.2, 0.3], sec=2))
    decoder = RawJointStates(ARM, LOCKED)
    accepted, stamp_ns, seconds, q, qd, given, locked, problems = decoder.decode_many(raws)
    assert accepted.tolist() == [0, 1, 3, 4, 5, 6]
    assert [(i, p.reason) for i, p in problems] == [(2, 'missing_joint')]
    for row, index in enumerate(accepted):
        sec, nanosec, q1, qd1, locked1 = decoder.decode(raws[index])
        assert stamp_ns[row] == sec * 10**9 + nanosec and seconds[row] == sec + nanosec * 1e-9
        np.testing.assert_array_equal(q[row], q1)
        assert given[row] == (qd1 is not None)
        if qd1 is not None:
            np.testing.assert_array_equal(qd[row], qd1)
        else:
            assert np.isnan(qd[row]).all()
        assert np.isnan(locked[row]).all() and np.isnan(locked1).all()


# ------------------------------------------------------------------ the decoder under sanitizers

def test_decoder_is_clean_under_address_and_undefined_behaviour_sanitizers(tmp_path):
    """`make sanitize`'s fuzz driver (ros/codec/fuzz): the seed corpus and its mutations
    (truncations, byte changes, hostile lengths) through the C++ decoder built with
    AddressSanitizer + UBSan; any report fails, and every refusal kind is reached."""
    import hashlib
    import importlib.util
    import os
    import re
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    from uwarm_manip.model import build_info
    compiler = shutil.which('g++') or shutil.which('c++')
    if compiler is None:
        pytest.skip('no C++ compiler')
    codec = Path(__file__).resolve().parent.parent / 'uwarm_manip' / 'ros' / 'codec'
    spec = importlib.util.spec_from_file_location('codec_build_info', codec / 'build_info.py')
    info = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(info)
    includes, lib_dirs, libraries = info.locate()
    sources = [codec / 'fuzz' / 'fuzz_joint_states.cpp', codec / 'joint_states.cpp']
    flags = ['-std=c++17', *(f'-I{d}' for d in includes), *build_info.SANITIZE_FLAGS]
    links = [*(f'-L{d}' for d in lib_dirs), *(f'-l{lib}' for lib in libraries),
             *info.link_args(lib_dirs)]
    digest = hashlib.sha256(b''.join(p.read_bytes() for p in sources + [codec / 'joint_states.hpp'])
                            + ' '.join(flags + links).encode()).hexdigest()[:16]
    build = Path(__file__).resolve().parent.parent / 'build' / 'codec-test'
    build.mkdir(parents=True, exist_ok=True)
    driver = build / f'fuzz_joint_states-{digest}'
    if not driver.exists():
        partial = build / f'{driver.name}.{os.getpid()}.partial'
        done = subprocess.run([compiler, *flags, *map(str, sources), *links, '-o', str(partial)],
                              capture_output=True, text=True, timeout=1200)
        if done.returncode != 0:
            pytest.skip(f'cannot build with the sanitizers: {done.stderr.strip()[-300:]}')
        partial.rename(driver)
    corpus = tmp_path / 'corpus'
    subprocess.run([sys.executable, str(codec / 'fuzz' / 'make_corpus.py'), str(corpus)],
                   check=True, timeout=300)
    env = dict(os.environ, ASAN_OPTIONS='detect_leaks=1', UBSAN_OPTIONS='print_stacktrace=1')
    done = subprocess.run([str(driver), *sorted(map(str, corpus.glob('*.cdr')))], env=env,
                          capture_output=True, text=True, timeout=600)
    assert 'Sanitizer' not in done.stderr and 'runtime error' not in done.stderr, done.stderr
    assert done.returncode == 0, done.stdout + done.stderr
    found = dict(map(int, pair) for pair in re.findall(r'outcome (\d+) x (\d+)', done.stdout))
    assert set(found) == set(range(9)), done.stdout       # accepted, damaged, every reason


# --------------------------------------------------- the vehicle's inputs and the water current

def _vehicle_outcome(read, data):
    try:
        return read(data)
    except ValueError as exc:
        return str(exc)


number = st.one_of(st.floats(-1e3, 1e3), st.sampled_from([0.0, math.nan, math.inf, -math.inf]))


@settings(max_examples=200, deadline=None)
@given(st.lists(number, min_size=13, max_size=13), st.sampled_from([-1.0, 0.0, 0.5]),
       st.integers(-2**31, 2**31 - 1), st.integers(0, 999_999_999), st.text(max_size=20))
def test_vehicle_messages_decode_as_rclpy_and_the_python_readers(values, covariance, sec,
                                                                 nanosec, frame):
    """Imu, Odometry and Vector3Stamped through the compiled deserializer equal rclpy's
    deserialization followed by inputs.vehicle's readers (samples, stamps and refusals)."""
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu

    from uwarm_manip.inputs import vehicle
    from uwarm_manip.ros import decoding
    imu = Imu()
    imu.header.stamp.sec, imu.header.stamp.nanosec, imu.header.frame_id = sec, nanosec, frame
    o = imu.orientation
    o.x, o.y, o.z, o.w = values[:4]
    imu.orientation_covariance[0] = covariance
    w, a = imu.angular_velocity, imu.linear_acceleration
    w.x, w.y, w.z, a.x, a.y, a.z = values[4:10]
    odometry = Odometry(child_frame_id=frame)
    odometry.header.stamp = imu.header.stamp
    p = odometry.pose.pose.orientation
    p.x, p.y, p.z, p.w = values[9:13]
    t = odometry.twist.twist
    t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z = values[:6]
    stamp = sec + nanosec * 1e-9
    for msg, read, python in ((imu, decoding.imu_sample, vehicle.imu_sample),
                              (odometry, decoding.odometry_sample, vehicle.odometry_sample)):
        data = serialize_message(msg)
        back = deserialize_message(data, type(msg))
        want = _vehicle_outcome(lambda m: (stamp, python(m)), back)
        got = _vehicle_outcome(read, data)
        if isinstance(want, str):
            assert got == want
        else:
            assert got[0] == want[0]
            assert repr(got[1]) == repr(want[1])          # NaN-safe field equality
        assert _vehicle_outcome(read, data[:len(data) // 2]).startswith('not a serialized')
        assert _vehicle_outcome(read, b'\x00\x07\x00\x00' + data[4:]).startswith(
            'not a serialized')
    current = Vector3Stamped()
    current.header.frame_id = frame
    current.vector.x, current.vector.y, current.vector.z = values[:3]
    data = serialize_message(current)
    back = deserialize_message(data, Vector3Stamped)
    assert repr(decoding.current_vector(data)) == \
        repr((back.header.frame_id, (back.vector.x, back.vector.y, back.vector.z)))
