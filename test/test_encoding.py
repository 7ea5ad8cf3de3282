"""uwarm_manip.ros.encoding (the compiled message layer, `ros._codec`): the messages it
serializes from an evaluation buffer against the Python builder of `ros.messages` (the oracle).

Every encoded message, read back with rclpy's deserializer, equals the builder's message for
the same state field by field (numbers to 1e-12 relative: the capability mesh's sums may
round in another order than numpy's BLAS; texts, integers, flags exactly), and its bytes equal
rclpy's serialization of the builder's message except in alignment padding (rclpy leaves
padding bytes and a short tail uninitialized; the layer writes zeros); the markers of a task
with linear and angular rows come from an SVD and equal the builder's to 1e-12. States: the bundled
arms (spatial 6-joint, planar 2-link, the 6-joint arm with the full pose as its task: six rows,
drawn as projections onto the linear and the angular rows; angular-only and mixed 2-row tasks),
hypothesis-generated positions, velocities and
currents, saturated and singular poses; every marker kind (SPHERE, ARROW, TEXT, TRIANGLE_LIST,
LINE_STRIP, DELETE)."""
import dataclasses
import math

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Quaternion
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64
from visualization_msgs.msg import Marker, MarkerArray

from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.files.paths import package_file
from uwarm_manip.model.evaluation import evaluate
from uwarm_manip.ros import _codec
from uwarm_manip.ros.encoding import Encoders, encoders_for
from uwarm_manip.ros.messages import (
    MonitorStatus,
    diagnostic_level,
    diagnostics_message,
    marker_message,
    measure_messages,
)
from uwarm_manip.ros.topics import OutputConfig

STAMP = Time(sec=1234, nanosec=500_000_001)
STATUS = MonitorStatus(received=17, rejected={'nan_position': 2}, last_rejection='bad one',
                       velocity_source='finite_difference', tick_errors=1,
                       last_tick_error='boom', vehicle_inputs=('imu',),
                       vehicle_missing=('imu',), rejected_vehicle={'imu': 3})
REL = 1e-12
HALF_TURN_W = 1e-9              # |w| below this: a half-turn quaternion, either sign


@pytest.fixture(scope='module')
def rov():
    return load_arm(package_file('config/arms/rov_arm_6dof.yaml'))


@pytest.fixture(scope='module')
def pose():
    return load_arm(package_file('config/arms/rov_arm_6dof_pose.yaml'))


@pytest.fixture(scope='module')
def paper():
    return load_arm(package_file('config/arms/paper_2link.yaml'))


@pytest.fixture(scope='module')
def solid():
    return load_arm(package_file('config/arms/paper_2link_solid.yaml'))


def wire(msg):
    """The builder's message as it goes on the wire (float32 fields rounded)."""
    return deserialize_message(serialize_message(msg), type(msg))


def assert_same(got, want, path='msg'):
    """Field-by-field equality of two ROS messages (recursive; floats to REL). A half-turn
    quaternion (w within rounding of 0) may come with either sign: q and -q are the same
    rotation, and which one a conversion gives then depends on the last bit of the matrix."""
    if isinstance(want, Quaternion) and abs(want.w) < HALF_TURN_W and \
            got.x * want.x + got.y * want.y + got.z * want.z < 0.0:
        want = Quaternion(x=-want.x, y=-want.y, z=-want.z, w=-want.w)
    if hasattr(want, 'get_fields_and_field_types'):
        assert type(got) is type(want), path
        for name in want.get_fields_and_field_types():
            assert_same(getattr(got, name), getattr(want, name), f'{path}.{name}')
    elif isinstance(want, (list, tuple)) or (hasattr(want, '__len__') and
                                            not isinstance(want, (str, bytes))):
        assert len(got) == len(want), path
        for k, (a, b) in enumerate(zip(got, want)):
            assert_same(a, b, f'{path}[{k}]')
    elif isinstance(want, float):
        assert (math.isnan(got) and math.isnan(want)) or \
            math.isclose(got, want, rel_tol=REL, abs_tol=REL), (path, got, want)
    else:
        assert got == want, (path, got, want)


def assert_bytes_match(data, msg):
    """`data` equals rclpy's serialization of `msg` except in alignment padding: every byte
    that differs is a zero of ours in a gap of fewer than 8 bytes that ends at a 4- or
    8-aligned body offset, and rclpy's is longer by at most a few tail bytes."""
    theirs = serialize_message(msg)
    assert 0 <= len(theirs) - len(data) <= 8, (len(data), len(theirs))
    assert data[:4] == b'\x00\x01\x00\x00'                  # CDR little endian
    differing = [i for i in range(len(data)) if data[i] != theirs[i]]
    runs = []
    for i in differing:
        if runs and runs[-1][1] == i:
            runs[-1][1] = i + 1
        else:
            runs.append([i, i + 1])
    for start, stop in runs:
        # extend over our zeros around the run: the whole gap
        while start > 4 and data[start - 1] == 0 and (start - 4) % 4:
            start -= 1
        while stop < len(data) and data[stop] == 0 and (stop - 4) % 4:
            stop += 1
        assert all(b == 0 for b in data[start:stop]), (start, stop)
        assert stop - start < 8 and (stop - 4) % 4 == 0, (start, stop, len(data))


def check_state(evaluation, config, status=STATUS, stamp=STAMP):
    """Every message of one state: decoded equal to the builder's, bytes equal outside
    padding. Returns the oracle's MarkerArray."""
    encoders = Encoders(evaluation, config)
    values = evaluation.values
    want = measure_messages(evaluation, config)
    got = encoders.measures(values)
    assert [t for t, _ in got] == [t for t, _ in want]
    for (_, data), (_, msg) in zip(got, want):
        assert_same(deserialize_message(data, Float64), wire(msg))
        assert_bytes_match(data, msg)
    level, text = diagnostic_level(evaluation, config)
    topic, msg = diagnostics_message(evaluation, stamp, config, status, level, text)
    got_topic, data = encoders.diagnostics(values, stamp, status, level, text)
    assert got_topic == topic
    assert_same(deserialize_message(data, DiagnosticArray), wire(msg))
    assert_bytes_match(data, msg)
    topic, msg = marker_message(evaluation, stamp, config)
    got_topic, data = encoders.markers(values, stamp)
    assert got_topic == topic
    decoded = deserialize_message(data, MarkerArray)
    assert_same(decoded, wire(msg))
    # A task with linear and angular rows draws projections from an SVD (Eigen's here, LAPACK's
    # in the oracle): equal to REL, not to the bit; then the bytes are checked against rclpy's
    # serialization of the decoded message (the layout), the values above.
    projected = len({axis.startswith('r') for axis in evaluation.task_space}) == 2
    assert_bytes_match(data, decoded if projected else msg)
    return msg


def test_bundled_arms_every_marker_kind(rov, paper):
    kinds = set()
    for arm, q, qd in ((rov, np.linspace(-0.5, 0.7, 6), np.linspace(0.3, -0.2, 6)),
                       (paper, np.array([-0.6, 1.2]), np.array([0.4, -0.3])),
                       (paper, np.array([-0.6, 1.2]), np.array([12.0, 12.0]))):   # saturated
        evaluation = evaluate(arm, q, qd)
        for overrides in ({}, {'media': ('water',), 'ellipsoids': ('shifted',)},
                          {'marker_lifetime_s': 0.25, 'marker_scale': 0.01}):
            msg = check_state(evaluation, OutputConfig.for_arm(arm, **overrides))
            kinds |= {(m.type, m.action) for m in msg.markers}
    # air, still, no gravity: no bias, the shifted centre at the tool: the arrow is deleted
    still = evaluate(paper, np.array([0.3, 0.2]), np.zeros(2), gravity=np.zeros(3),
                     current=np.zeros(3))
    kinds |= {(m.type, m.action) for m in check_state(still, OutputConfig.for_arm(paper)).markers}
    assert {(Marker.SPHERE, Marker.ADD), (Marker.ARROW, Marker.ADD),
            (Marker.TEXT_VIEW_FACING, Marker.ADD), (Marker.TRIANGLE_LIST, Marker.ADD),
            (Marker.LINE_STRIP, Marker.ADD)} <= kinds
    assert any(action == Marker.DELETE for _, action in kinds)


def test_six_row_and_angular_tasks(rov, pose):
    """A six-row task draws every ellipsoid twice (its projections onto the linear rows and,
    in namespaces ending '/angular', onto the angular rows, marker_angular_scale) and both
    projections of the capability; angular-only and mixed tasks likewise."""
    q, qd = np.linspace(-0.5, 0.7, 6), np.linspace(0.3, -0.2, 6)
    namespaces = set()
    for arm in (pose, dataclasses.replace(rov, task_space=('rx', 'ry', 'rz')),
                dataclasses.replace(rov, task_space=('z', 'rx', 'y', 'rz')),
                dataclasses.replace(rov, task_space=('ry', 'x'))):
        evaluation = evaluate(arm, q, qd, current=np.array([0.5, -0.2, 0.1]))
        for overrides in ({}, {'marker_angular_scale': 0.05, 'marker_scale': 0.01},
                          {'media': ('air',), 'ellipsoids': ('shifted',)}):
            msg = check_state(evaluation, OutputConfig.for_arm(arm, **overrides))
            namespaces |= {m.ns for m in msg.markers}
    assert {'water/scaled/angular', 'water/shifted/shift/angular', 'water/capability/angular',
            'water/scaled', 'water/capability', 'air/shifted/angular'} <= namespaces
    for seed in range(20):               # states of the six-row arm, currents, a moving base
        rng = np.random.default_rng(seed)
        evaluation = evaluate(pose, rng.uniform(-3, 3, 6), rng.uniform(-2, 2, 6),
                              current=rng.uniform(-1, 1, 3))
        check_state(evaluation, OutputConfig.for_arm(pose))


def test_saturated_and_singular_poses(rov, paper):
    fast = evaluate(paper, np.array([-0.6, 1.2]), np.array([12.0, 12.0]))
    assert fast.media['water'].scaled.saturated
    labels = [m.text for m in check_state(fast, OutputConfig.for_arm(paper)).markers
              if m.type == Marker.TEXT_VIEW_FACING]
    assert any('SATURATED' in t for t in labels)
    # stretched arms: the Jacobian loses rank, the measures are 0
    for arm in (paper, rov):
        singular = evaluate(arm, np.zeros(arm.dof), np.zeros(arm.dof))
        check_state(singular, OutputConfig.for_arm(arm))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_hypothesis_states(rov, paper, solid, pose, data):
    arm = data.draw(st.sampled_from([rov, paper, solid, pose]))
    angle = st.floats(-3.2, 3.2, allow_nan=False)
    q = np.array(data.draw(st.lists(angle, min_size=arm.dof, max_size=arm.dof)))
    qd = np.array(data.draw(st.lists(st.floats(-15, 15), min_size=arm.dof, max_size=arm.dof)))
    current = np.array(data.draw(st.lists(st.floats(-3, 3), min_size=3, max_size=3)))
    stamp = Time(sec=data.draw(st.integers(0, 2**31 - 1)),
                 nanosec=data.draw(st.integers(0, 999_999_999)))
    check_state(evaluate(arm, q, qd, current=current), OutputConfig.for_arm(arm), stamp=stamp)


def test_a_half_turn_ellipsoid_orientation_may_come_with_either_sign(pose):
    """Found by test_hypothesis_states: at this pose an ellipsoid's rotation is a half turn (w
    within rounding of 0), and the compiled conversion and the Python one, given matrices that
    differ in the last bit, return q and -q, the same rotation."""
    check_state(evaluate(pose, np.array([-1.0, 0, 0, 0, 0, 0]), np.zeros(6)),
                OutputConfig.for_arm(pose), stamp=Time(sec=0, nanosec=0))


@pytest.mark.parametrize('value', [0.0, -0.0, 1.0, 0.1, 1e-4, 1e-5, 1.5e-5, 123456.789, 1e15,
                                   1e16, 1.2345e16, -2.5e-300, 5e-324, 1.7976931348623157e308,
                                   float('inf'), -float('inf'), float('nan'), 100.0, 0.3])
def test_number_text_is_python_repr(paper, value):
    """The diagnostics' number texts are repr(float) and json.dumps, at the formats' edges."""
    evaluation = evaluate(paper, np.array([0.1, 0.2]), np.zeros(2))
    size = evaluation.values.shape[0]
    row = np.zeros(size)
    row[0] = row[1] = value
    encoder = _codec.DiagnosticsEncoder('n', 'h', [('x', 1, 0, 1, ''), ('v', 4, 0, 2, '')], size)
    msg = deserialize_message(encoder.encode(row, 0, 0, 0, '', [], []), DiagnosticArray)
    import json
    assert [kv.value for kv in msg.status[0].values] == [repr(value), json.dumps([value] * 2)]


def test_number_texts_of_random_bit_patterns_are_python_repr(paper):
    """repr (json.dumps) of 200,000 doubles from random bit patterns (every exponent, both
    signs, subnormals; NaN and infinities left to the test above) and of random numbers on the
    scales the outputs have."""
    rng = np.random.default_rng(11)
    bits = rng.integers(0, 2**63, 100_000, dtype=np.int64).view(np.float64)
    bits = bits[np.isfinite(bits)] * rng.choice([-1.0, 1.0], bits[np.isfinite(bits)].shape)
    scaled = rng.uniform(-3, 3, 100_000) * 10.0 ** rng.integers(-9, 18, 100_000)
    import json
    for values in (bits, scaled):
        encoder = _codec.DiagnosticsEncoder('n', 'h', [('v', 4, 0, len(values), '')],
                                            len(values))
        msg = deserialize_message(encoder.encode(values, 0, 0, 0, '', [], []), DiagnosticArray)
        assert msg.status[0].values[0].value == json.dumps(values.tolist())


def test_wrong_buffers_are_refused(paper):
    evaluation = evaluate(paper, np.array([0.1, 0.2]), np.zeros(2))
    encoders = Encoders(evaluation, OutputConfig.for_arm(paper))
    with pytest.raises(ValueError, match='evaluation buffer'):
        encoders.markers(evaluation.values[:-1], STAMP)
    with pytest.raises(ValueError, match='offset beyond'):
        _codec.MeasureEncoder([evaluation.values.shape[0]], evaluation.values.shape[0])
    assert encoders_for(evaluation, encoders.config, encoders) is encoders


def test_build_names_the_missing_message_packages(tmp_path, monkeypatch):
    """setup.py's lookup of the message packages (ros/codec/build_info.py) stops with one line
    naming every package it cannot find and where it looked."""
    import importlib.util
    import sys
    from pathlib import Path
    # the source tree's (setup.py loads it by path; an install ships no build_info.py)
    path = Path(__file__).resolve().parents[1] / 'uwarm_manip' / 'ros' / 'codec' / 'build_info.py'
    spec = importlib.util.spec_from_file_location('codec_build_info', path)
    info = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(info)
    assert info.locate()[2]                                  # here: the venv's ROS wheels
    (tmp_path / 'include' / 'std_msgs').mkdir(parents=True)  # headers without the library
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    monkeypatch.setattr(sys, 'prefix', str(tmp_path))
    monkeypatch.setattr(sys, 'executable', str(tmp_path / 'bin' / 'python3'))
    with pytest.raises(LookupError) as error:
        info.locate()
    text = str(error.value)
    assert 'visualization_msgs' in text and 'std_msgs' in text and 'fastcdr' in text
    assert str(tmp_path) in text and '\n' not in text


def test_build_finds_fmt_or_names_it(tmp_path, monkeypatch):
    """{fmt}'s headers: $FMT_INCLUDE_DIR first, then the system's, then a cmeel prefix on
    sys.path; without any, the lookup's error says what to install."""
    import importlib.util
    import sys
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / 'uwarm_manip' / 'ros' / 'codec' / 'build_info.py'
    spec = importlib.util.spec_from_file_location('codec_build_info_fmt', path)
    info = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(info)
    here = info.fmt_include()                              # the venv's cmeel-fmt
    assert here is not None and here in info.locate()[0]
    (tmp_path / 'mine' / 'fmt').mkdir(parents=True)
    (tmp_path / 'mine' / 'fmt' / 'compile.h').write_text('')
    monkeypatch.setenv('FMT_INCLUDE_DIR', str(tmp_path / 'mine'))
    assert info.fmt_include() == str(tmp_path / 'mine')
    monkeypatch.setenv('FMT_INCLUDE_DIR', str(tmp_path / 'none'))
    monkeypatch.setattr(sys, 'path', [str(tmp_path)])
    system = next((d for d in ('/usr/include', '/usr/local/include')
                   if Path(d, 'fmt', 'compile.h').is_file()), None)
    assert info.fmt_include() == system
    if system is None:
        with pytest.raises(LookupError, match='libfmt-dev .rosdep key fmt. or the PyPI wheel '
                                              'cmeel-fmt'):
            info.locate()
