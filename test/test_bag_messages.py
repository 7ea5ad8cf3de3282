"""The bag tools' batch message path (`bag.pipeline.produce` -> `ros.encoding.Encoders.batch`:
one compiled call per run of samples, a `MessageBatch`) against the per-sample path (the oracle:
a single-sample `evaluate` of each row, its MonitorStatus made field by field as the node makes
it, `ros.encoding.build_messages`): every message in order, with the same topic, stamp and
bytes, read back equal to the Python builder's (`ros.messages.build_messages`). Chunks of the
bundled arms with saturated and singular poses, a moving base whose inputs go missing, stale
and restart, a locked joint whose value changes between runs, estimated and given velocities,
rejection counts, markers every 3rd sample from an index that is not a multiple of 3. Then
`replay --out` through a worker pool with small chunks writes the same file content as one
process, and the compiled MCAP writer's refusals."""
import os
from pathlib import Path

import numpy as np
import pytest
from bag_fixtures import PAPER_ARM, PAPER_BAGS
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from test_urdf import SPLIT_HYDRO, SPLIT_URDF, build

from uwarm_manip.bag import pipeline
from uwarm_manip.bag.pipeline import Products, pieces, produce
from uwarm_manip.bag.replay import replay
from uwarm_manip.bag.samples import SampleChunk, folded_arm
from uwarm_manip.bag.vehicle import VehicleRows
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.files.paths import package_file
from uwarm_manip.model.evaluation import evaluate
from uwarm_manip.ros import _codec
from uwarm_manip.ros import messages as python_builder
from uwarm_manip.ros.encoding import build_messages
from uwarm_manip.ros.messages import MonitorStatus
from uwarm_manip.ros.topics import OutputConfig, output_topics


def per_sample(arm, chunk, products):
    """[(topic, stamp_ns, bytes, Python-built message)] of `chunk`, sample by sample."""
    out = []
    for row in range(len(chunk)):
        locked = None if chunk.locked is None else chunk.locked[row]
        motion = {}
        if chunk.vehicle is not None:
            motion = dict(gravity=chunk.vehicle.gravity[row],
                          base_twist=chunk.vehicle.base_twist[row],
                          base_accel=chunk.vehicle.base_accel[row])
        evaluation = evaluate(folded_arm(arm, locked), chunk.q[row], chunk.qd[row],
                              current=products.current, **motion)
        stamp_ns = int(chunk.stamp_ns[row])
        index = chunk.first_index + row
        status = MonitorStatus(
            received=index + 1, rejected=chunk.rejections, last_rejection=chunk.last_rejection,
            velocity_source='message' if chunk.qd_from_message[row] else 'finite_difference',
            **(chunk.vehicle.status(row) if chunk.vehicle is not None else {}))
        stamp = Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
        markers = index % products.every == 0
        built = python_builder.build_messages(evaluation, stamp, products.config, status,
                                              markers=markers)
        encoded = build_messages(evaluation, stamp, products.config, status, markers=markers)
        assert [t for t, _ in encoded] == [t for t, _ in built]
        out += [(topic, stamp_ns, data, msg)
                for (topic, data), (_, msg) in zip(encoded, built)]
    return out


def assert_batch_is_per_sample(arm, chunk, products):
    result = produce(arm, chunk, products)
    got = [m for batch in result.messages for m in batch.messages()]
    want = per_sample(arm, chunk, products)
    assert [(t, s) for t, s, _ in got] == [(t, s) for t, s, _, _ in want]
    kinds = {topic: type(msg) for topic, _, _, msg in want}
    for k, ((topic, _, data), (_, _, expected, msg)) in enumerate(zip(got, want)):
        assert data == expected, (k, topic)
        # read back: the Python builder's message (after its own CDR round trip: float32
        # fields); the mesh's sums round in another order than numpy's, so not for markers
        if not topic.endswith('ellipsoids'):
            kind = kinds[topic]
            assert deserialize_message(data, kind) == \
                deserialize_message(serialize_message(msg), kind), (k, topic)
    return got


def vehicle_rows(count, rng):
    """A moving base whose IMU is missing at first, whose odometry goes stale, with restarts."""
    missing = np.array(['imu,odometry'] * 3 + [''] * (count - 6) + ['odometry'] * 3)
    unseen = np.array(['imu,odometry'] * 3 + [''] * (count - 6) + [''] * 3)
    restarts = np.array([0] * (count // 2) + [1] * (count - count // 2))
    last = np.array([''] * (count // 2) + ['time went back 10 s'] * (count - count // 2))
    return VehicleRows(
        gravity=np.tile([0.2, -0.1, -9.8], (count, 1)) + rng.uniform(-0.1, 0.1, (count, 3)),
        base_twist=rng.uniform(-0.3, 0.3, (count, 6)),
        base_accel=rng.uniform(-0.5, 0.5, (count, 6)),
        missing=missing, unseen=unseen, still=np.array([True] * 3 + [False] * (count - 3)),
        restarts=restarts, last_restart=last, inputs=('imu', 'odometry'),
        rejected={'imu': 2, 'odometry': 1})


def chunk_of(q, qd, rng, first_index=7, locked=None, vehicle=None):
    count = len(q)
    return SampleChunk(
        stamp_ns=1_700_000_000 * 10**9 + 2_000_000 * np.arange(count, dtype=np.int64)
        + first_index, q=q, qd=qd, qd_from_message=rng.random(count) < 0.5,
        first_index=first_index, rejections={'nan_position': 3, 'missing_joint': 1},
        last_rejection='joint j2: position is NaN', locked=locked, vehicle=vehicle)


@pytest.mark.parametrize('arm_file', ['rov_arm_6dof.yaml', 'paper_2link.yaml',
                                      'rov_arm_6dof_pose.yaml'])
def test_bundled_arms_with_saturated_singular_poses_and_a_moving_base(arm_file):
    arm = load_arm(package_file(f'config/arms/{arm_file}'))
    rng = np.random.default_rng(5)
    n = arm.dof
    q = np.vstack([rng.uniform(-1.5, 1.5, (8, n)), np.zeros((1, n)),       # singular
                   rng.uniform(-1.5, 1.5, (3, n))])
    qd = np.vstack([rng.uniform(-1, 1, (8, n)), np.zeros((1, n)),
                    np.full((3, n), 12.0)])                                  # saturated
    config = OutputConfig.for_arm(arm)
    products = Products(messages=True, every=3, config=config)
    got = assert_batch_is_per_sample(arm, chunk_of(q, qd, rng), products)
    texts = [deserialize_message(d, python_builder.DiagnosticArray).status[0].message
             for t, _, d in got if t == '/diagnostics']
    assert any(t.startswith('saturated in water') for t in texts)      # the cases are there
    moving = chunk_of(q, qd, rng, first_index=30, vehicle=vehicle_rows(len(q), rng))
    got = assert_batch_is_per_sample(arm, moving, Products(messages=True, every=3,
                                                           config=config,
                                                           current=(0.3, -0.2, 0.1)))
    texts = [deserialize_message(d, python_builder.DiagnosticArray).status[0].message
             for t, _, d in got if t == '/diagnostics']
    assert any('imu missing' in t for t in texts) and any('odometry stale' in t for t in texts)
    other = OutputConfig.for_arm(arm, media=('air',), ellipsoids=('shifted',), warn_measure=1e9)
    assert_batch_is_per_sample(arm, chunk_of(q, qd, rng), Products(messages=True, every=1,
                                                                    config=other))


def test_a_locked_joint_whose_value_changes_between_runs():
    arm = build(SPLIT_URDF, SPLIT_HYDRO)
    assert [j.name for j in arm.locked] == ['finger_joint']
    rng = np.random.default_rng(8)
    q, qd = rng.uniform(-1, 1, (10, 2)), rng.uniform(-1, 1, (10, 2))
    locked = np.array([[0.1]] * 4 + [[0.8]] * 3 + [[-0.5]] * 3)
    chunk = chunk_of(q, qd, rng, first_index=2, locked=locked,
                     vehicle=vehicle_rows(10, rng))
    assert len(list(chunk.runs())) == 3
    products = Products(messages=True, every=3, config=OutputConfig.for_arm(arm))
    assert len(produce(arm, chunk, products).messages) == 3        # one batch a run
    assert_batch_is_per_sample(arm, chunk, products)


def test_a_chunk_cut_into_produce_tasks_makes_the_same_messages():
    """pipeline.pieces (a pool's produce tasks with --out): the pieces' messages, one after
    the other, are the whole chunk's, across locked-joint runs, a moving base and the markers
    drawn at every third bag-wide sample."""
    arm = build(SPLIT_URDF, SPLIT_HYDRO)
    rng = np.random.default_rng(9)
    q, qd = rng.uniform(-1, 1, (10, 2)), rng.uniform(-1, 1, (10, 2))
    locked = np.array([[0.1]] * 4 + [[0.8]] * 3 + [[-0.5]] * 3)
    chunk = chunk_of(q, qd, rng, first_index=2, locked=locked, vehicle=vehicle_rows(10, rng))
    products = Products(messages=True, every=3, config=OutputConfig.for_arm(arm))
    parts = list(pieces(chunk, 4))
    assert [len(p) for p in parts] == [4, 4, 2] and [p.first_index for p in parts] == [2, 6, 10]
    assert [p is chunk for p in pieces(chunk, 10)] == [True]

    def messages(chunks):
        return [m for c in chunks for batch in produce(arm, c, products).messages
                for m in batch.messages()]
    whole = messages([chunk])
    assert messages(parts) == whole and len(whole) > 30


def test_replay_out_with_produce_tasks_smaller_than_a_chunk(tmp_path, monkeypatch):
    """The pool's produce tasks cut from each chunk (MESSAGE_TASK samples) write what one
    process writes."""
    monkeypatch.setattr(pipeline, 'MESSAGE_TASK', 11)
    arm = load_arm(PAPER_ARM)
    one, pool = str(tmp_path / 'one.mcap'), str(tmp_path / 'pool.mcap')
    replay(PAPER_BAGS[1], arm, out=one, every=7, jobs=1, quiet=True)
    cut = []
    real = pipeline.pieces
    monkeypatch.setattr(pipeline, 'pieces', lambda c, n: cut.append(len(c)) or real(c, n))
    replay(PAPER_BAGS[1], arm, out=pool, every=7, jobs=2, chunk_size=50, quiet=True)
    assert cut and max(cut) > 11
    read = {}
    for path in (one, pool):
        with AnyReader([Path(path)]) as reader:
            read[path] = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert read[one] == read[pool] and len(read[one]) > 1000


def test_replay_out_in_a_pool_with_small_chunks_writes_what_one_process_writes(tmp_path):
    arm = load_arm(PAPER_ARM)
    one, pool = str(tmp_path / 'one.mcap'), str(tmp_path / 'pool.mcap')
    replay(PAPER_BAGS[1], arm, out=one, every=7, jobs=1, quiet=True)
    replay(PAPER_BAGS[1], arm, out=pool, every=7, jobs=2, chunk_size=29, quiet=True)
    read = {}
    for path in (one, pool):
        with AnyReader([Path(path)]) as reader:
            assert {c.topic: c.msgtype for c in reader.connections} == \
                output_topics(OutputConfig.for_arm(arm))
            assert reader.message_count == sum(1 for _ in reader.messages())
            read[path] = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert read[one] == read[pool] and len(read[one]) > 1000


def test_the_compiled_mcap_writer_refuses_what_it_cannot_write(tmp_path):
    path = str(tmp_path / 'x.mcap')
    open(path, 'w').close()
    with pytest.raises(FileExistsError):                  # never over an existing file
        _codec.McapFile(path, 'ros2', 'test', 1 << 20)
    os.remove(path)
    writer = _codec.McapFile(path, 'ros2', 'test', 1 << 20)
    schema = writer.add_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
    channel = writer.add_channel('/a', 'cdr', schema, {})
    one = np.array([channel], dtype=np.uint16)
    stamp = np.array([5], dtype=np.int64)
    with pytest.raises(ValueError, match='within the data'):
        writer.write_many(one, stamp, b'1234', np.array([5], dtype=np.uint64))
    with pytest.raises(ValueError, match='unknown channel'):
        writer.write_many(one + 1, stamp, b'1234', np.array([4], dtype=np.uint64))
    with pytest.raises(ValueError, match='one entry a message'):
        writer.write_many(one, stamp[:0], b'1234', np.array([4], dtype=np.uint64))
    writer.write_many(one, stamp, b'1234', np.array([4], dtype=np.uint64))
    writer.close()
    from mcap.reader import make_reader
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == 'ros2'
        assert [(c.topic, m.log_time, m.data) for _, c, m in reader.iter_messages()] == \
            [('/a', 5, b'1234')]


def test_the_replay_qos_written_out_is_the_node_publishers():
    from rclpy.qos import QoSProfile

    from uwarm_manip.bag.output import rosbags_qos
    from uwarm_manip.bag.replay import NODE_QOS, NODE_QOS_DEPTH
    assert rosbags_qos(QoSProfile(depth=NODE_QOS_DEPTH)) == NODE_QOS
