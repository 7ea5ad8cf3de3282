"""Reading a bag's JointStates (bag.source, bag.mcap_chunks): MCAP bags chunk by chunk with the
mcap library, the rest through rosbags, one compiled decoder for all.

Oracle: rosbags' own reader (`AnyReader.messages`, with its start/stop seek), which yields the
same messages' bytes in log-time order; for ROS 1, rosbags' deserializer of the original bytes
(`bag_fixtures.read_joint_states`). Every MCAP case is read both ways and must agree byte for
byte, message for message, in every [start, stop) range and on damaged bags.
"""
import os
from pathlib import Path

import numpy as np
import pytest
from bag_fixtures import FETCH_BAG, PAPER_BAGS, ROV_ARM, ROV_BAGS, read_joint_states
from mcap.writer import CompressionType, Writer
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer

from uwarm_manip.bag.errors import BagReadError
from uwarm_manip.bag.mcap_chunks import McapChunk
from uwarm_manip.bag.samples import decode_raw
from uwarm_manip.bag.source import JOINT_STATE_TYPE, JointStateSource, cdr_messages, typestore
from uwarm_manip.description.arm_file import load_arm

ROV = load_arm(ROV_ARM)
NAMES = list(ROV.joint_state_names)


def rosbags_messages(path, topic='/joint_states', start=None, stop=None):
    """The oracle: (log ns, bytes) of `topic` from rosbags' reader."""
    with AnyReader([Path(path)]) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [bytes(raw) for _, _, raw in reader.messages(connections=connections,
                                                             start=start, stop=stop)]


def source_messages(source, start=None, stop=None):
    units = list(source.raw_chunks(start, stop))
    return units, [raw for unit in units for raw in cdr_messages(unit, source.path, source.cdr)]


def joint_state(store, stamp_ns, q):
    types = store.types
    msg = types[JOINT_STATE_TYPE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=stamp_ns // 10**9,
                                                       nanosec=stamp_ns % 10**9),
            frame_id=''),
        name=NAMES + ['gripper'], position=np.append(q, 0.5), velocity=np.zeros(0),
        effort=np.zeros(0))
    return bytes(store.serialize_cdr(msg, JOINT_STATE_TYPE))


def write_mcap(path, log_times, chunk_size=4000, other_topic=False):
    """A bare MCAP file of JointStates logged at `log_times` (in that order, stamped at their
    index: the order they are read in shows), in chunks of about `chunk_size` bytes, with the
    mcap library; `other_topic`: every third message on /other_joint_states instead."""
    store = typestore()
    text, _ = store.generate_msgdef(JOINT_STATE_TYPE, ros_version=2)
    rng = np.random.default_rng(len(log_times))
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        writer.start('ros2', 'test')
        schema = writer.register_schema(JOINT_STATE_TYPE, 'ros2msg', text.encode())
        channels = [writer.register_channel(topic, 'cdr', schema)
                    for topic in ('/joint_states', '/other_joint_states')]
        for k, log_ns in enumerate(log_times):
            channel = channels[1] if other_topic and k % 3 == 2 else channels[0]
            writer.add_message(channel, int(log_ns), joint_state(store, 10**9 + k,
                                                                 rng.uniform(-1, 1, 6)),
                               int(log_ns))
        writer.finish()


@pytest.mark.parametrize('bag', [ROV_BAGS[0], *PAPER_BAGS[:1]])
def test_bundled_mcap_bags_read_chunk_by_chunk_as_rosbags_reads_them(bag):
    topic_names = NAMES if bag == ROV_BAGS[0] else ['joint1', 'joint2']
    with JointStateSource(bag, '/joint_states', topic_names) as source:
        units = list(source.raw_chunks())
        assert source.mcap_files == [bag]
        assert all(isinstance(u, McapChunk) for u in units)
        fast = [raw for u in units for raw in cdr_messages(u, bag)]
        first, end = source.log_span
        source.mcap_files = None
        assert fast == [raw for u in source.raw_chunks() for raw in u] == rosbags_messages(bag)
        assert len(fast) == source.message_count
        edges = np.linspace(first, end, 7).astype(np.int64).tolist()
        for start, stop in [(None, edges[2]), (edges[1], edges[4]), (edges[5], None),
                            (edges[3], edges[3] + 1), (first, first + 1)]:
            source.mcap_files = [bag]
            fast = [raw for u in source.raw_chunks(start, stop) for raw in cdr_messages(u, bag)]
            source.mcap_files = None
            slow = [raw for u in source.raw_chunks(start, stop) for raw in u]
            assert fast == slow == rosbags_messages(bag, start=start, stop=stop)


@pytest.mark.parametrize('per_unit', [1, 50, 2048])
def test_many_chunks_other_topics_and_ranges_at_chunk_edges(tmp_path, per_unit):
    """One chunk a unit, a few chunks a unit (about 50 messages), one unit: the same bytes."""
    path = tmp_path / 'chunks.mcap'
    log_times = 10**9 + np.arange(600) * 1_000_000
    write_mcap(path, log_times, other_topic=True)
    with JointStateSource(path, '/joint_states', NAMES, chunk_size=per_unit) as source:
        units = list(source.raw_chunks())
        assert all(isinstance(u, McapChunk) for u in units)
        chunks = sum(len(u.offsets) for u in units)
        assert chunks > 10 and len(units) == {1: chunks, 50: len(units), 2048: 1}[per_unit]
        if per_unit == 50:
            assert 1 < len(units) < chunks
            sizes = [len(cdr_messages(u, source.path)) for u in units]
            assert min(sizes[:-1]) >= 40 and max(sizes) < 100, sizes      # estimated
        fast = [raw for u in units for raw in cdr_messages(u, source.path)]
        assert fast == rosbags_messages(path) and len(fast) == source.message_count == 400
        rng = np.random.default_rng(3)
        for _ in range(40):
            start, stop = sorted(rng.choice(log_times, 2).tolist())
            stop += int(rng.integers(0, 2))
            fast = [raw for u in source.raw_chunks(start, stop)
                    for raw in cdr_messages(u, source.path)]
            assert fast == rosbags_messages(path, start=start, stop=stop), (start, stop)
        decoded = [decode_raw(u, NAMES, (), source.path) for u in units]
        assert sum(d.read for d in decoded) == 400 == sum(len(d) for d in decoded)


def test_a_source_reads_each_mcap_summary_once(tmp_path, monkeypatch):
    """A range task asks for the chunks three times (the first message, the overlap, the
    range): the file's summary is read once, and the units are those of a fresh read."""
    from uwarm_manip.bag import mcap_chunks
    path = tmp_path / 'chunks.mcap'
    log_times = 10**9 + np.arange(300) * 1_000_000
    write_mcap(path, log_times)
    reads = []
    make_reader = mcap_chunks.make_reader
    monkeypatch.setattr(mcap_chunks, 'make_reader', lambda s: reads.append(s) or make_reader(s))
    ranges = [(None, None), (log_times[100], log_times[200]), (log_times[250], None)]
    with JointStateSource(path, '/joint_states', NAMES, chunk_size=20) as source:
        got = [list(source.raw_chunks(start, stop)) for start, stop in ranges]
    assert len(reads) == 1
    for (start, stop), units in zip(ranges, got):
        assert units == mcap_chunks.topic_chunks([str(path)], '/joint_states',
                                                 JOINT_STATE_TYPE, start, stop, 20)
    assert len(reads) == 1 + len(ranges)


def test_messages_out_of_log_time_order(tmp_path):
    """Within a chunk, messages logged out of order come sorted (stably, equal times in file
    order); chunks overlapping in time are read through rosbags: in log-time order both ways."""
    inside = tmp_path / 'inside.mcap'
    times = (10**9 + np.arange(300) * 1_000_000).reshape(-1, 10)[:, ::-1].ravel().copy()
    times[::7] = times[::7] // 2_000_000 * 2_000_000            # some equal log times
    write_mcap(inside, times, chunk_size=10**6)
    with JointStateSource(inside, '/joint_states', NAMES) as source:
        units = list(source.raw_chunks())
        assert len(units) == 1 and isinstance(units[0], McapChunk)
        assert cdr_messages(units[0], source.path) == rosbags_messages(inside)
    across = tmp_path / 'across.mcap'
    times = 10**9 + np.arange(300) * 1_000_000
    times[150] = 10**9 + 5_000_000             # a late message logged early, in a later chunk
    write_mcap(across, times)
    with JointStateSource(across, '/joint_states', NAMES) as source:
        units = list(source.raw_chunks())
        assert not any(isinstance(u, McapChunk) for u in units)      # rosbags' merge
        assert [raw for u in units for raw in u] == rosbags_messages(across)


@pytest.mark.parametrize('compression', [None, 'file', 'message'])
def test_rosbag2_directory_with_mcap_storage(tmp_path, compression):
    """Uncompressed, and compressed file by file (rosbags decompresses the file, mcap reads
    it), the chunks are read with mcap; compressed message by message, through rosbags."""
    from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
    store = typestore()
    folder = tmp_path / 'rosbag2_mcap'
    writer = Rosbag2Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
    if compression:
        writer.set_compression(CompressionMode[compression.upper()], CompressionFormat.ZSTD)
    with writer:
        connection = writer.add_connection('/joint_states', JOINT_STATE_TYPE, typestore=store)
        for k in range(50):
            writer.write(connection, 10**9 + k * 10**7,
                         joint_state(store, 10**9 + k * 10**7, np.full(6, k * 0.01)))
    with JointStateSource(folder, '/joint_states', NAMES) as source:
        units, fast = source_messages(source)
        if compression == 'message':
            assert source.mcap_files is None and all(isinstance(u, list) for u in units)
        else:
            assert len(source.mcap_files) == 1 and source.mcap_files[0].endswith('.mcap')
            assert all(isinstance(u, McapChunk) for u in units)
        assert fast == rosbags_messages(folder) and len(fast) == 50


def test_sqlite3_and_ros1_bags_are_read_through_rosbags():
    with JointStateSource(ROV_BAGS[1], '/joint_states', NAMES) as sqlite:
        assert sqlite.mcap_files is None
        units, raws = source_messages(sqlite)
        assert all(isinstance(u, list) for u in units)
        assert raws == rosbags_messages(ROV_BAGS[1]) == rosbags_messages(ROV_BAGS[0])


def test_ros1_joint_states_are_converted_to_cdr_and_decoded_by_the_compiled_decoder():
    """The Fetch robot's ROS 1 bag: each message converted by rosbags (ros1_to_cdr), then the
    same decoder as CDR bags; positions, velocities and stamps as rosbags deserializes the
    original ROS 1 bytes."""
    topic = 'calibration_joint_states'
    with AnyReader([Path(FETCH_BAG)]) as reader:
        first = next(reader.messages())
        names = list(reader.deserialize(first[2], first[0].msgtype).name[2:6])
    stamps, q, qd = read_joint_states(FETCH_BAG, topic, names)
    with JointStateSource(FETCH_BAG, topic, names) as source:
        assert not source.cdr and source.mcap_files is None
        decoded = [decode_raw(u, names, (), source.path, source.cdr) for u in source.raw_chunks()]
    assert sum(d.read for d in decoded) == len(stamps) == 61
    np.testing.assert_array_equal(np.concatenate([d.stamp_ns for d in decoded]), stamps)
    np.testing.assert_array_equal(np.concatenate([d.q for d in decoded]), q)
    np.testing.assert_array_equal(np.concatenate([d.qd for d in decoded]), qd)


def damaged_bags(tmp_path):
    data = bytearray(Path(ROV_BAGS[0]).read_bytes())
    zeroed = bytearray(data)
    zeroed[len(data) // 2:len(data) // 2 + 4096] = bytes(4096)
    noise = bytearray(data)
    noise[len(data) // 3:len(data) // 3 + 4000] = np.random.default_rng(7).bytes(4000)
    paths = []
    for name, content in (('zeroed.mcap', zeroed), ('noise.mcap', noise)):
        (tmp_path / name).write_bytes(bytes(content))
        paths.append(tmp_path / name)
    return paths


def outcome(source):
    """(messages read, decoded samples) of the whole topic, or the BagReadError's text."""
    try:
        decoded = list(source.complete(decode_raw(u, NAMES, (), source.path)
                                       for u in source.raw_chunks()))
        return sum(d.read for d in decoded), sum(len(d) for d in decoded)
    except BagReadError as exc:
        return str(exc)


def test_damaged_bags_fail_alike_both_ways(tmp_path):
    zeroed, noise = damaged_bags(tmp_path)
    for path in (zeroed, noise):
        try:
            source = JointStateSource(path, '/joint_states', NAMES)
        except BagReadError as exc:
            assert str(exc).startswith(f'{path}: ')
            continue
        with source:
            fast = outcome(source)
            source.mcap_files = None
            slow = outcome(source)
        assert isinstance(fast, str) and fast.startswith(f'{path}: damaged or truncated bag')
        assert isinstance(slow, str) and slow.startswith(f'{path}: damaged or truncated bag')
        if path == zeroed:
            assert fast == slow == (f'{path}: damaged or truncated bag (its index counts 1500 '
                                    f'messages on /joint_states, 785 could be read)')


def test_a_chunk_that_vanished_is_a_bag_read_error(tmp_path):
    path = tmp_path / 'short.mcap'
    write_mcap(path, 10**9 + np.arange(100) * 1_000_000)
    with JointStateSource(path, '/joint_states', NAMES, chunk_size=1) as source:
        units = list(source.raw_chunks())
    os.truncate(path, units[1].offsets[0] + 20)
    with pytest.raises(BagReadError, match=f'^{path}: damaged or truncated bag'):
        decode_raw(units[1], NAMES, (), str(path))


def chunks_of(path):
    from mcap.data_stream import ReadDataStream
    from mcap.reader import make_reader
    from mcap.records import Chunk
    with open(path, 'rb') as stream:
        summary = make_reader(stream).get_summary()
        for index in summary.chunk_indexes:
            stream.seek(index.chunk_start_offset + 9)
            yield Chunk.read(ReadDataStream(stream))


def mcap_split(chunk):
    """The oracle: mcap's own record parser."""
    from mcap.records import Message
    from mcap.stream_reader import breakup_chunk
    return [(r.channel_id, r.log_time, r.data) for r in breakup_chunk(chunk)
            if isinstance(r, Message)]


def chunk_messages(chunk):
    """(channel id, log time ns, data) of every Message record of an MCAP Chunk, in file order,
    as McapChunk.messages splits them: decompressed by mcap, split by the compiled parser with
    no channel or time filter."""
    from uwarm_manip.bag.mcap_chunks import _records
    from uwarm_manip.ros import _codec
    data, log_times, channels = _codec.chunk_messages(_records(chunk))
    return list(zip(channels.tolist(), log_times.tolist(), data))


def test_chunk_records_split_as_mcap_splits_them(tmp_path):
    """The compiled split (chunk_messages) against mcap's breakup_chunk: the same messages on
    the bundled bags, a many-chunk bag, and chunks with bytes zeroed, flipped or cut anywhere
    that mcap still splits; where mcap raises, an exception or a list, never a crash."""
    from dataclasses import replace

    generated = tmp_path / 'chunks.mcap'
    write_mcap(generated, 10**9 + np.arange(300) * 1_000_000, other_topic=True)
    chunks = [c for bag in (ROV_BAGS[0], *PAPER_BAGS, generated) for c in chunks_of(bag)]
    for chunk in chunks:
        assert chunk_messages(chunk) == mcap_split(chunk)
    plain = [c for c in chunks_of(generated)]
    rng = np.random.default_rng(11)
    same = raised = 0
    for trial in range(300):
        from mcap.stream_reader import get_chunk_data_stream
        chunk = plain[trial % len(plain)]
        stream, size = get_chunk_data_stream(chunk)
        data = bytearray(stream.read(size))
        k = int(rng.integers(0, size))
        kind = trial % 3
        if kind == 0:
            count = min(int(rng.integers(1, 64)), size - k)
            data[k:k + count] = bytes(count)
        elif kind == 1:
            data[k] ^= 1 << int(rng.integers(0, 8))
        else:
            data = data[:k]
        damaged = replace(chunk, compression='', data=bytes(data),
                          uncompressed_size=len(data), uncompressed_crc=0)
        try:
            expected = mcap_split(damaged)
        except Exception:
            # mcap also parses the chunk's Channel and Schema records (this does not), and
            # raises OverflowError for a length beyond 2^63 (this cuts it at the chunk's end,
            # as mcap does shorter overruns): either raises, or gives a list, never crashes
            try:
                split = chunk_messages(damaged)
            except Exception:
                pass
            else:
                assert isinstance(split, list)
            raised += 1
            continue
        assert chunk_messages(damaged) == expected
        same += 1
    assert same > 50 and raised > 10, (same, raised)
