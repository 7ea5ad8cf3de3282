"""Replay of the bundled bags against the library evaluated sample by sample, the MCAP output
against the node's own messages, chunking/pool invariance, velocity estimation, skipped
messages, ROS 1 input, and the plot's bounded series keeper."""
import os
from pathlib import Path

import numpy as np
import pytest
from bag_fixtures import (
    ALPHA5_CSV,
    FETCH_BAG,
    PAPER_ARM,
    PAPER_BAGS,
    ROV_ARM,
    ROV_BAGS,
    csv_column,
    files_in,
    read_csv,
    read_joint_states,
    stamp_ns_of,
)

from uwarm_manip.bag.output import write_joint_state_bag
from uwarm_manip.bag.replay import replay
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.model.evaluation import ELLIPSOIDS, MEDIA, evaluate
from uwarm_manip.model.outputs import KEYS

REL = 1e-10        # CSV has 12 significant digits


def expected_measures(arm, q, qd, current=None):
    """name -> (N,) from single-sample evaluate calls (not the batch path replay uses)."""
    out = {name: [] for name in KEYS}
    for qk, qdk in zip(q, qd):
        e = evaluate(arm, qk, qdk, current=current)
        out['kinematic/measure'].append(float(e.kinematic_measure))
        for medium in MEDIA:
            for kind in ELLIPSOIDS:
                ellipsoid = e.media[medium].ellipsoid(kind)
                out[f'{medium}/{kind}/measure'].append(float(ellipsoid.measure))
            scaled = e.media[medium].scaled
            out[f'{medium}/scaled/saturated'].append(bool(scaled.saturated))
            out[f'{medium}/scaled/min_acceleration'].append(
                0.0 if scaled.saturated else float(np.min(scaled.semi_axes)))
            capability = e.media[medium].capability
            out[f'{medium}/capability/volume'].append(float(capability.volume))
            for name in ('guaranteed_acceleration', 'max_deceleration',
                         'guaranteed_angular_acceleration', 'max_angular_deceleration'):
                value = getattr(capability, name)      # None: absent (an empty CSV cell)
                out[f'{medium}/capability/{name}'].append(np.nan if value is None
                                                          else float(value))
            out[f'{medium}/vehicle_bias_fraction'].append(
                float(e.media[medium].vehicle_bias_fraction))
    return {k: np.array(v) for k, v in out.items()}


def assert_csv_matches(path, arm, stamps, q, qd, current=None, rtol=REL):
    header, rows = read_csv(path)
    assert len(rows) == len(stamps)
    assert [stamp_ns_of(r[0]) for r in rows] == stamps.tolist()
    for j, name in enumerate(arm.joint_names):
        np.testing.assert_allclose(csv_column(header, rows, f'q/{name}'), q[:, j],
                                   rtol=REL, atol=1e-12)
        np.testing.assert_allclose(csv_column(header, rows, f'qd/{name}'), qd[:, j],
                                   rtol=REL, atol=1e-12)
    expected = expected_measures(arm, q, qd, current)
    for name, values in expected.items():
        got = csv_column(header, rows, name)
        if name.endswith('saturated'):
            assert np.array_equal(got.astype(bool), values), name
        else:
            np.testing.assert_array_equal(np.isnan(got), np.isnan(values), err_msg=name)
            scale = np.abs(values[np.isfinite(values)]).max(initial=0.0)
            np.testing.assert_allclose(got, values, rtol=rtol, atol=1e-12 * scale,
                                       err_msg=name)


@pytest.mark.parametrize('bag', PAPER_BAGS + ROV_BAGS, ids=os.path.basename)
def test_bundled_bag_replay_equals_sample_by_sample_library(bag, tmp_path):
    arm = load_arm(PAPER_ARM if 'paper' in bag else ROV_ARM)
    stamps, q, qd = read_joint_states(bag, '/joint_states', arm.joint_names)
    summary = replay(bag, arm, csv=str(tmp_path / 'r.csv'), jobs=1)
    assert summary.samples == len(stamps) and summary.rejected == 0
    assert_csv_matches(tmp_path / 'r.csv', arm, stamps, q, qd)
    assert files_in(tmp_path) == {'r.csv'}


def test_bundled_bags_are_what_the_generator_says():
    """The paper sweep: tip on the base x axis from 0 to 2 m; velocities the four cases."""
    arm = load_arm(PAPER_ARM)
    cases = [(0.0, 0.0), (0.7, 0.7), (-0.7, -0.7), (0.7, -0.7)]
    for bag, case in zip(PAPER_BAGS, cases):
        _, q, qd = read_joint_states(bag, '/joint_states', arm.joint_names)
        tip = evaluate(arm, q, qd).ee_position
        np.testing.assert_allclose(tip[:, 0], np.linspace(0.0, 2.0, len(q)), atol=1e-12)
        np.testing.assert_allclose(tip[:, 1:], 0.0, atol=1e-12)
        np.testing.assert_array_equal(qd, np.tile(case, (len(q), 1)))
    # the 6-joint motion: velocities are the time derivatives of the positions (central
    # differences agree to O(dt^2)), and the gripper joint is in the messages
    stamps, q, qd = read_joint_states(ROV_BAGS[0], '/joint_states',
                                      load_arm(ROV_ARM).joint_names + ('gripper_jaw_joint',))
    t = stamps * 1e-9
    central = (q[2:] - q[:-2]) / (t[2:] - t[:-2])[:, None]
    np.testing.assert_allclose(central, qd[1:-1], atol=2e-3)
    assert np.ptp(qd[:, 6]) > 0.0


PREFIX = '/manipulability_monitor'
PAPER_MEASURE_TOPICS = [f'{PREFIX}/kinematic/measure'] + [
    f'{PREFIX}/{medium}/{name}' for medium in ('water', 'air')
    for name in ('inertia_only/measure', 'scaled/measure', 'shifted/measure',
                 'scaled/min_acceleration', 'capability/guaranteed_acceleration',
                 'capability/max_deceleration', 'vehicle_bias_fraction')]


def paper_measures(e):
    """The paper arm's measure messages (rclpy's Float64) of one state, from the Evaluation's
    fields read one by one (the minimum acceleration: the smallest semi-axis of the scaled
    ellipsoid, 0 when saturated), in PAPER_MEASURE_TOPICS order."""
    from std_msgs.msg import Float64
    values = [e.kinematic_measure]
    for medium in ('water', 'air'):
        m = e.media[medium]
        values += [m.inertia_only.measure, m.scaled.measure, m.shifted.measure,
                   0.0 if m.scaled.saturated else np.min(m.scaled.semi_axes),
                   m.capability.guaranteed_acceleration, m.capability.max_deceleration,
                   m.vehicle_bias_fraction]
    return [Float64(data=float(v)) for v in values]


def test_mcap_output_is_the_node_messages(tmp_path):
    """Every message of `replay --out`, read back, against messages made here with rclpy's
    classes from a single-sample evaluate of each JointState (read from the bag by the test's
    own reader), the topic names and stamps written out: a mislabelled, reordered, restamped or
    dropped message fails."""
    from pathlib import Path

    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.serialization import deserialize_message
    from rosbags.highlevel import AnyReader
    from std_msgs.msg import Float64
    from visualization_msgs.msg import MarkerArray
    arm = load_arm(PAPER_ARM)
    bag = PAPER_BAGS[1]
    stamps, q, qd = read_joint_states(bag, '/joint_states', arm.joint_names)
    replay(bag, arm, out=str(tmp_path / 'o.mcap'), every=10, jobs=1)
    markers = f'{PREFIX}/ellipsoids'
    recorded = {}
    with AnyReader([Path(tmp_path / 'o.mcap')]) as reader:
        assert sorted(c.topic for c in reader.connections) == \
            sorted(PAPER_MEASURE_TOPICS + ['/diagnostics', markers])
        for con in reader.connections:
            assert con.ext.offered_qos_profiles, con.topic       # QoS metadata recorded
            assert con.msgtype == {'/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
                                   markers: 'visualization_msgs/msg/MarkerArray'}.get(
                                       con.topic, 'std_msgs/msg/Float64')
        order = [(con.topic, log_ns) for con, log_ns, _ in reader.messages()]
        for con, log_ns, raw in reader.messages():
            recorded.setdefault(con.topic, []).append((log_ns, bytes(raw)))
    # one sample's messages after another, in the node's order, at the sample's stamp
    expected_order = []
    for k, stamp in enumerate(stamps.tolist()):
        expected_order += [(topic, stamp) for topic in PAPER_MEASURE_TOPICS + ['/diagnostics']]
        expected_order += [(markers, stamp)] if k % 10 == 0 else []
    assert order == expected_order
    for k, stamp in enumerate(stamps.tolist()):
        e = evaluate(arm, q[k], qd[k])
        for topic, want in zip(PAPER_MEASURE_TOPICS, paper_measures(e)):
            log_ns, data = recorded[topic][k]
            assert log_ns == stamp and deserialize_message(data, Float64) == want, (topic, k)
        time = Time(sec=stamp // 10**9, nanosec=stamp % 10**9)
        diag = deserialize_message(recorded['/diagnostics'][k][1], DiagnosticArray)
        assert diag.header.stamp == time and len(diag.status) == 1
        status = diag.status[0]
        assert (status.name, status.hardware_id) == \
            ('/manipulability_monitor: manipulability', 'paper_2link')
        assert status.level == (DiagnosticStatus.ERROR if e.media['water'].scaled.saturated
                                else DiagnosticStatus.OK)
        values = {kv.key: kv.value for kv in status.values}
        assert values['stamp'] == repr(stamp // 10**9 + (stamp % 10**9) * 1e-9)
        assert values['received'] == str(k + 1) and values['rejected'] == '0'
        assert values['velocity_source'] == 'message'
        assert values['joint_names'] == 'joint1,joint2'
        assert values['water/scaled/measure'] == repr(float(e.media['water'].scaled.measure))
        assert values['q'] == '[' + ', '.join(repr(float(v)) for v in q[k]) + ']'
        if k % 10 == 0:
            log_ns, data = recorded[markers][k // 10]
            drawn = deserialize_message(data, MarkerArray).markers
            assert log_ns == stamp and drawn
            assert {(m.header.stamp.sec, m.header.stamp.nanosec, m.header.frame_id)
                    for m in drawn} == {(time.sec, time.nanosec, 'base_link')}
            assert {'water/scaled', 'air/shifted', 'water/capability'} <= {m.ns for m in drawn}
    assert len(recorded[markers]) == len(range(0, len(stamps), 10))


def test_chunking_and_worker_pool_do_not_change_the_result(tmp_path):
    arm = load_arm(ROV_ARM)
    replay(ROV_BAGS[0], arm, csv=str(tmp_path / 'one.csv'), jobs=1)
    replay(ROV_BAGS[1], arm, csv=str(tmp_path / 'pool.csv'), jobs=2, chunk_size=97)
    header, one = read_csv(tmp_path / 'one.csv')
    header_pool, pool = read_csv(tmp_path / 'pool.csv')
    assert header == header_pool and len(one) == len(pool) == 1500
    # the same text: every sample is evaluated by the same routine whatever the chunk
    assert one == pool


def test_current_option_reaches_the_model(tmp_path):
    arm = load_arm(PAPER_ARM)
    stamps, q, qd = read_joint_states(PAPER_BAGS[0], '/joint_states', arm.joint_names)
    replay(PAPER_BAGS[0], arm, csv=str(tmp_path / 'c.csv'), current=(0.5, 0.0, 0.0), jobs=1)
    assert_csv_matches(tmp_path / 'c.csv', arm, stamps, q, qd, current=[0.5, 0.0, 0.0])
    header, rows = read_csv(tmp_path / 'c.csv')
    still = expected_measures(arm, q, qd)['water/scaled/measure']
    assert not np.allclose(csv_column(header, rows, 'water/scaled/measure'), still)


@pytest.mark.parametrize('jobs, chunk', [(1, 2048), (2, 7)])
def test_missing_velocities_use_backward_differences_and_bad_messages_are_skipped(
        tmp_path, jobs, chunk):
    """Every 4th message carries velocities, the others none (node: backward differences
    against the previous accepted sample); three bad messages are skipped. Small chunks in a
    pool put chunk boundaries everywhere the estimate needs the previous chunk."""
    arm = load_arm(PAPER_ARM)
    t = 1_000_000_000 + 20_000_000 * np.arange(40)
    q = np.column_stack([np.sin(t * 1e-9), np.cos(2 * t * 1e-9)])
    v = np.column_stack([np.cos(t * 1e-9), -2 * np.sin(2 * t * 1e-9)])
    given = np.arange(40) % 4 == 2
    messages = [(s, ('joint2', 'x', 'joint1'), [qk[1], 9.0, qk[0]],
                 [vk[1], 0.0, vk[0]] if g else []) for s, qk, vk, g in zip(t, q, v, given)]
    messages[11] = (t[11], ('joint1', 'joint2'), [np.nan, 0.0], [])          # non-finite
    messages[20] = (t[20], ('joint1',), [0.3], [])                           # missing joint
    messages[33] = (t[33], ('joint1', 'joint2'), [0.1, 0.2], [1.0])          # length mismatch
    write_joint_state_bag(str(tmp_path / 'b.mcap'), messages)
    summary = replay(str(tmp_path / 'b.mcap'), arm, csv=str(tmp_path / 'b.csv'), jobs=jobs,
                     chunk_size=chunk)
    assert summary.rejected == 3 and summary.samples == 37
    keep = np.array([k not in (11, 20, 33) for k in range(40)])
    tk, qk, vk, gk = t[keep], q[keep], v[keep], given[keep]
    expected_qd = np.zeros_like(qk)
    expected_qd[1:] = (qk[1:] - qk[:-1]) / ((tk[1:] - tk[:-1]) * 1e-9)[:, None]
    expected_qd[gk] = vk[gk]
    header, rows = read_csv(tmp_path / 'b.csv')
    for j, name in enumerate(arm.joint_names):
        np.testing.assert_allclose(csv_column(header, rows, f'q/{name}'), qk[:, j], rtol=REL)
        np.testing.assert_allclose(csv_column(header, rows, f'qd/{name}'), expected_qd[:, j],
                                   rtol=1e-9, atol=1e-9)


def test_joint_states_serialized_by_rclpy_are_read(tmp_path):
    """rclpy (Fast-CDR) pads a JointState without efforts with 4 trailing bytes, which rosbags
    alone rejects; a live recording is full of such messages."""
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from uwarm_manip.bag.output import McapBagWriter
    from uwarm_manip.files.atomic import AtomicOutputs
    arm = load_arm(PAPER_ARM)
    stamps, q, qd = read_joint_states(PAPER_BAGS[3], '/joint_states', arm.joint_names)
    with AtomicOutputs() as outputs:
        writer = McapBagWriter(outputs.scratch(tmp_path / 'rclpy.mcap'))
        writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        for stamp, qk, qdk in zip(stamps.tolist(), q, qd):
            msg = JointState(name=list(arm.joint_names), position=qk.tolist(),
                             velocity=qdk.tolist())
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10**9)
            data = serialize_message(msg)
            writer.write('/joint_states', stamp, data)
        writer.close(outputs.add(tmp_path / 'rclpy.mcap'))
    assert len(data) % 8 == 4                   # the padding this test is about
    replay(str(tmp_path / 'rclpy.mcap'), arm, csv=str(tmp_path / 'r.csv'), jobs=1)
    assert_csv_matches(tmp_path / 'r.csv', arm, stamps, q, qd)


def test_real_alpha5_recording(tmp_path):
    """The bundled conversion of the real Alpha 5 recording equals its CSV (same floats, stamps
    = origin + time_secs) and replays like any bag: irregular real timing (0.05-88 ms steps),
    an unmodelled prismatic jaw (axis_a). The arm is a 4-joint stand-in (the first four joints
    of the 6-joint arm named axis_e .. axis_b): this tests the recording, not Alpha 5 dynamics."""
    import yaml

    from uwarm_manip.description.arm_file import arm_from_dict
    bag = os.path.join(os.path.dirname(PAPER_BAGS[0]), 'alpha5_hinsdale2023_traj003.mcap')
    axes = ('axis_a', 'axis_b', 'axis_c', 'axis_d', 'axis_e')
    stamps, q, qd = read_joint_states(bag, '/joint_states', axes)
    data = np.genfromtxt(ALPHA5_CSV, delimiter=',', names=True)
    assert len(data) == len(stamps) == 1554
    np.testing.assert_array_equal(q, np.column_stack([data[f'{a}_pos'] for a in axes]))
    np.testing.assert_array_equal(qd, np.column_stack([data[f'{a}_vel'] for a in axes]))
    np.testing.assert_allclose((stamps - stamps[0]) * 1e-9,
                               data['time_secs'] - data['time_secs'][0], atol=1e-9)
    spec = yaml.safe_load(Path(ROV_ARM).read_text())
    spec['joints'] = spec['joints'][:4]
    for joint, name in zip(spec['joints'], ('axis_e', 'axis_d', 'axis_c', 'axis_b')):
        joint['name'] = name
    arm = arm_from_dict(spec)
    stamps, q, qd = read_joint_states(bag, '/joint_states', arm.joint_names)
    replay(bag, arm, csv=str(tmp_path / 'a.csv'), jobs=2, chunk_size=500)
    # the recording passes near a singularity of the stand-in arm (semi-axes 1153 and 0.056
    # m/s^2): the core's eigh of A A^T then gives batch and single-sample measures that
    # differ by ~1e-9 relative (condition number squared times round-off)
    assert_csv_matches(tmp_path / 'a.csv', arm, stamps, q, qd, rtol=1e-7)


def test_ros1_bag_input(tmp_path):
    """The real Fetch ROS 1 bag, for an arm whose joints carry six of the Fetch arm's names
    (the arm is the 6-joint ROV arm: this tests reading, not the Fetch's dynamics)."""
    text = Path(ROV_ARM).read_text()
    fetch = ['shoulder_pan_joint', 'shoulder_lift_joint', 'upperarm_roll_joint',
             'elbow_flex_joint', 'wrist_flex_joint', 'wrist_roll_joint']
    for old, new in zip(load_arm(ROV_ARM).joint_names, fetch):
        text = text.replace(f'name: {old}', f'name: {new}')
    (tmp_path / 'fetchish.yaml').write_text(text)
    arm = load_arm(str(tmp_path / 'fetchish.yaml'))
    stamps, q, qd = read_joint_states(FETCH_BAG, 'calibration_joint_states', arm.joint_names)
    assert len(stamps) == 61
    replay(FETCH_BAG, arm, topic='/calibration_joint_states', csv=str(tmp_path / 'f.csv'),
           jobs=1)
    assert_csv_matches(tmp_path / 'f.csv', arm, stamps, q, qd)


def test_series_keeper_intervals_and_bounded_memory():
    from uwarm_manip.bag.plot import SeriesKeeper
    rng = np.random.default_rng(3)
    n = 5000
    flags = np.repeat(rng.random(n // 25) < 0.3, 25) & (rng.random(n) < 0.97)
    stamps = 10**9 * np.arange(n)
    keeper = SeriesKeeper(max_points=300)
    start = 0
    while start < n:                      # uneven chunks, boundaries inside stretches
        size = int(rng.integers(1, 400))
        part = slice(start, start + size)
        columns = {f'{m}/{k}/measure': stamps[part] * 1.0 for m in MEDIA for k in ELLIPSOIDS}
        columns.update({f'{m}/scaled/min_acceleration': stamps[part] * 2.0 for m in MEDIA})
        columns.update({f'{m}/capability/guaranteed_acceleration': stamps[part] * 3.0
                        for m in MEDIA})
        columns.update({f'{m}/scaled/saturated': flags[part] for m in MEDIA})
        keeper.add(stamps[part], columns)
        start += size
    assert len(keeper.time) <= 300 and keeper.stride > 1
    np.testing.assert_array_equal(keeper.time, np.arange(0, n, keeper.stride))
    # brute force: a stretch runs from a saturated sample to the next unsaturated one
    expected, open_at = [], None
    for k in range(n):
        if flags[k] and open_at is None:
            open_at = k
        elif not flags[k] and open_at is not None:
            expected.append([float(open_at), float(k)])
            open_at = None
    if open_at is not None:
        expected.append([float(open_at), float(n - 1)])
    assert keeper.stretches('water') == expected


def test_plot_is_written_as_png(tmp_path):
    arm = load_arm(PAPER_ARM)
    replay(PAPER_BAGS[2], arm, plot=str(tmp_path / 'p.png'), jobs=1)
    assert (tmp_path / 'p.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert files_in(tmp_path) == {'p.png'}
