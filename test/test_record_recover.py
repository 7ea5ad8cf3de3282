"""`record --recover` on files cut short (issue 25 item 14, issue 23): every complete message
is kept, also those of a chunk that was cut, and a file is never replaced by one that holds
less than could be read from it.

Oracles: the messages' own bytes, found in the file by a plain byte search (no MCAP parsing): a
message is complete in a cut file when its serialized data ends before the cut (and its record
header, 31 bytes, came before it); the mcap library's own reader for the full files; file
digests for "left as it was".
"""
import hashlib

import numpy as np
import pytest
import zstandard
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from uwarm_manip.apps.cli import main
from uwarm_manip.bag.output import RecordingWriter
from uwarm_manip.bag.source import typestore

MESSAGES = 3000
CUT = 300_000
MESSAGE_HEAD = 9 + 22            # opcode + length, channel id + sequence + log and publish time


def joint_state(k):
    """A serialized JointState, distinct per k (its stamp and positions)."""
    store = typestore()
    types = store.types
    msg = types['sensor_msgs/msg/JointState'](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=1_700_000_000 + k // 1000,
                                                       nanosec=(k % 1000) * 10**6),
            frame_id=''),
        name=['joint1', 'joint2'], position=np.array([np.sin(k), np.cos(k)]),
        velocity=np.array([0.1, -0.1]), effort=np.zeros(0))
    return bytes(store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))


@pytest.fixture(scope='module')
def one_chunk(tmp_path_factory):
    """A finished recording of MESSAGES JointStates in one chunk (< RECORD_CHUNK_BYTES), as
    `record` writes it, and the messages' bytes."""
    folder = tmp_path_factory.mktemp('rec')
    path = folder / 'full.mcap'
    writer = RecordingWriter(path, folder / 'staging')
    writer.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
    data = [joint_state(k) for k in range(MESSAGES)]
    for k, raw in enumerate(data):
        writer.write('/joint_states', 10**9 + k * 10**6, raw)
    writer.close()
    with open(path, 'rb') as stream:
        chunks = [r for r in make_reader(stream).get_summary().chunk_indexes]
    assert len(chunks) == 1 and path.stat().st_size > CUT
    return path, data


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def complete_before(blob, data, cut):
    """How many of `data` (in file order) end within the first `cut` bytes of `blob`."""
    count, at = 0, 0
    for raw in data:
        at = blob.find(raw, at)
        if at < MESSAGE_HEAD or at + len(raw) > cut:
            break
        count, at = count + 1, at + len(raw)
    return count


def messages_of(path):
    with open(path, 'rb') as stream:
        return [(channel.topic, message.log_time, message.data)
                for _, channel, message in make_reader(stream).iter_messages()]


def test_a_file_cut_inside_its_one_chunk_keeps_every_complete_message(one_chunk, tmp_path,
                                                                       capsys):
    full, data = one_chunk
    blob = full.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(blob[:CUT])
    expected = complete_before(blob, data, CUT)
    assert 500 < expected < MESSAGES
    assert main(['record', '--recover', str(cut)]) == 0
    out = capsys.readouterr().out
    with open(full, 'rb') as stream:
        chunk_at = make_reader(stream).get_summary().chunk_indexes[0].chunk_start_offset
    assert out == (f'recovered {cut}: {expected} messages on 1 topics ({expected} of them from '
                   f'the chunk at byte {chunk_at}, which the file\'s end cuts short)\n'), out
    recovered = messages_of(cut)
    assert [raw for _, _, raw in recovered] == data[:expected]
    assert [stamp for _, stamp, _ in recovered] == [10**9 + k * 10**6 for k in range(expected)]
    assert {topic for topic, _, _ in recovered} == {'/joint_states'}


@pytest.mark.parametrize('cut', [8, 40, 200, 600])
def test_nothing_to_recover_exits_non_zero_and_leaves_the_file(one_chunk, tmp_path, capsys, cut):
    """Cut before the first message is complete: the file stays byte for byte."""
    full, data = one_chunk
    blob = full.read_bytes()
    assert complete_before(blob, data, cut) == 0
    path = tmp_path / 'cut.mcap'
    path.write_bytes(blob[:cut])
    before = digest(path)
    assert main(['record', '--recover', str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f'uwarm-manip record: error: {path}: no complete message before the '
                          f'cut at byte ') and err.endswith(': nothing to recover, left as it '
                                                            'was\n'), err
    assert digest(path) == before and sorted(p.name for p in tmp_path.iterdir()) == ['cut.mcap']


def test_a_complete_file_is_left_as_it_was(one_chunk, tmp_path, capsys):
    full, _ = one_chunk
    path = tmp_path / 'full.mcap'
    path.write_bytes(full.read_bytes())
    before = digest(path)
    assert main(['record', '--recover', str(path)]) == 2
    assert capsys.readouterr().err == (f'uwarm-manip record: error: {path}: a complete MCAP file '
                                       f'(it has its footer): nothing to recover, left as it '
                                       f'was\n')
    assert digest(path) == before


def write_foreign(path, compression, attachment=False, messages=400, chunk_size=20_000):
    """An MCAP file of the mcap library's own writer, maybe with an attachment; returns the
    messages' bytes."""
    data = [joint_state(k) for k in range(messages)]
    with open(path, 'wb') as stream:
        writer = McapWriter(stream, chunk_size=chunk_size, compression=compression)
        writer.start(profile='ros2')
        schema = writer.register_schema('sensor_msgs/msg/JointState', 'ros2msg', b'')
        channel = writer.register_channel('/joint_states', 'cdr', schema)
        for k, raw in enumerate(data):
            writer.add_message(channel, log_time=k, publish_time=k, data=raw)
        if attachment:
            writer.add_attachment(0, 0, 'notes.txt', 'text/plain', b'keep me')
        writer.finish()
    return data


def test_a_cut_zstd_chunk_keeps_what_its_bytes_give(tmp_path, capsys):
    """A compressed torn chunk: its complete messages come from a streaming decompressor; the
    oracle decompresses the cut chunk's bytes with zstandard's own streaming API. zstd
    decompresses whole blocks (128 KiB of records): chunks of 1.2 MB."""
    full = tmp_path / 'full.mcap'
    data = write_foreign(full, CompressionType.ZSTD, messages=30_000, chunk_size=1_200_000)
    blob = full.read_bytes()
    with open(full, 'rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    last = chunks[1]                                    # cut halfway through the second
    cut_at = last.chunk_start_offset + last.chunk_length // 2
    path = tmp_path / 'cut.mcap'
    path.write_bytes(blob[:cut_at])
    assert main(['record', '--recover', str(path)]) == 0
    capsys.readouterr()
    recovered = [raw for _, _, raw in messages_of(path)]
    # the oracle: complete chunks' messages, then those whose bytes the cut chunk's prefix gives
    head = 9 + 32 + len('zstd') + 8
    partial = zstandard.ZstdDecompressor().decompressobj().decompress(
        blob[last.chunk_start_offset + head:cut_at])
    in_complete = sum(c.message_end_time - c.message_start_time + 1 for c in chunks[:1])
    in_partial = complete_before(partial, data[in_complete:], len(partial))
    assert 0 < in_partial < len(data) - in_complete
    assert recovered == data[:in_complete + in_partial]


def test_a_file_with_an_attachment_is_not_replaced(tmp_path, capsys):
    """A rewrite keeps the messages only: an attachment would be lost, so the file stays."""
    path = tmp_path / 'cut.mcap'
    write_foreign(path, CompressionType.NONE, attachment=True)
    blob = path.read_bytes()
    path.write_bytes(blob[:-200])                        # the footer and part of the summary
    before = digest(path)
    assert main(['record', '--recover', str(path)]) == 2
    assert capsys.readouterr().err == (f'uwarm-manip record: error: {path}: holds an attachment, '
                                       f'which a recovery would not keep: left as it was\n')
    assert digest(path) == before
