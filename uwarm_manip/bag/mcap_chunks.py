"""A topic of an MCAP bag read chunk by chunk with the `mcap` library, without rosbags.

The parent process only consults each file's summary (mcap's `SeekingReader.get_summary`: the
chunk index, with every chunk's log-time span, its offset and the channels it holds) and hands
out `McapChunk`s (where one or a few consecutive chunks lie), a few numbers each; whoever
decodes them (a worker process, or `review`'s range task) reads them from the file and splits
them into their messages' raw bytes (`chunk_messages`). So reading costs the parent nothing per
message, and a log-time range [start, stop) costs the chunks that overlap it.

Order: the bag's messages in log-time order, as mcap's and rosbags' readers yield them, is the
chunks in file order, each chunk's messages sorted (stably) by log time, when the chunks that
are read follow one another in log time (each one's first message not before the previous
one's last: what a recorder writes). `topic_chunks` returns None otherwise (chunks overlapping
in time, a file without a chunk index), and the caller reads through rosbags instead.
"""
import math
import struct
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import get_chunk_data_stream

RECORD_HEADER = struct.Struct('<BQ')        # an MCAP record: opcode, length of what follows
MESSAGE_HEADER = struct.Struct('<HIQQ')     # a Message: channel id, sequence, log and publish time


@dataclass(frozen=True)
class McapChunk:
    """The messages of channels `channels` with log time in [start, stop) (ns; None: open) of
    the chunk records at bytes `offsets` (consecutive chunks, in file order) of the MCAP file
    `file`: one unit of decoding."""
    file: str
    offsets: Tuple[int, ...]
    channels: Tuple[int, ...]
    start: Optional[int] = None
    stop: Optional[int] = None

    def messages(self) -> List[bytes]:
        """The messages' serialized bytes in log-time order. Raises whatever mcap raises on
        damaged data (the caller names the bag)."""
        start = self.start if self.start is not None else -1
        stop = self.stop if self.stop is not None else 2 ** 64
        out: List[bytes] = []
        with open(self.file, 'rb') as stream:
            for offset in self.offsets:
                stream.seek(offset + RECORD_HEADER.size)
                chunk = Chunk.read(ReadDataStream(stream))
                wanted = [(log_time, data) for channel, log_time, data in chunk_messages(chunk)
                          if channel in self.channels and start <= log_time < stop]
                if any(b[0] < a[0] for a, b in zip(wanted, wanted[1:])):
                    wanted.sort(key=lambda message: message[0])    # stable: file order kept
                out.extend(data for _, data in wanted)
        return out


def chunk_messages(chunk: Chunk) -> List[Tuple[int, int, bytes]]:
    """(channel id, log time ns, data) of every Message record of an MCAP Chunk, in file order:
    the Message records of mcap's `breakup_chunk`, which yields them one Python object and
    seven reads each (8.1 us a message against 1.2 here, measured on a 200,000-message bag in
    one run, bench/README.md). The chunk is read and decompressed by mcap
    (`get_chunk_data_stream`); each record header is one struct call (the layout of MCAP's
    specification: opcode u8, length u64, then channel_id u16, sequence u32, log_time u64,
    publish_time u64 and the data). On damaged data: struct.error at a record header cut
    short, as mcap; a record running past the chunk's end is cut there, as mcap's reads are
    (mcap raises OverflowError where the length is beyond 2^63). Messages lost to damage show
    in the count (`source.short_read`)."""
    stream, size = get_chunk_data_stream(chunk)
    data = stream.read(size) if size else b''
    messages = []
    position = 0
    while position < size:
        opcode, length = RECORD_HEADER.unpack_from(data, position)
        body = position + RECORD_HEADER.size
        if opcode == Opcode.MESSAGE:
            channel, _, log_time, _ = MESSAGE_HEADER.unpack_from(data, body)
            if length < MESSAGE_HEADER.size:        # damaged: mcap then reads to the end
                length = size - body
            messages.append((channel, log_time, data[body + MESSAGE_HEADER.size:body + length]))
        position = body + length
    return messages


def topic_chunks(files: Sequence[str], topic: str, msgtype: str, start=None, stop=None,
                 per_unit: int = 2048) -> Optional[List[McapChunk]]:
    """The McapChunks holding the messages of `topic` (of type `msgtype`) with log time in
    [start, stop) in the MCAP files `files` (one bag, in order), in log-time order, each of
    consecutive chunks holding about `per_unit` of them or more (estimated from the topic's mean
    rate: a recording whose chunks are mostly images holds a few JointStates a chunk); None when
    that order cannot be had chunk by chunk (see the module's docstring). Raises what mcap
    raises on a damaged summary."""
    units: List[McapChunk] = []
    last_end = None
    for file in files:
        with open(file, 'rb') as stream:
            summary = make_reader(stream).get_summary()
        if summary is None or not summary.chunk_indexes:
            return None
        channels = tuple(sorted(
            cid for cid, channel in summary.channels.items() if channel.topic == topic
            and channel.schema_id in summary.schemas
            and summary.schemas[channel.schema_id].name == msgtype))
        if not channels:
            continue
        rate = _rate(summary, channels)
        offsets: List[int] = []
        expected = 0.0
        for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            held = index.message_index_offsets
            if held and not any(cid in held for cid in channels):
                continue
            if (start is not None and index.message_end_time < start) or \
                    (stop is not None and index.message_start_time >= stop):
                continue
            if last_end is not None and index.message_start_time < last_end:
                return None
            last_end = index.message_end_time
            offsets.append(index.chunk_start_offset)
            expected += 1 + rate * (index.message_end_time - index.message_start_time)
            if expected >= per_unit:
                units.append(McapChunk(str(file), tuple(offsets), channels, start, stop))
                offsets, expected = [], 0.0
        if offsets:
            units.append(McapChunk(str(file), tuple(offsets), channels, start, stop))
    return units


def _rate(summary, channels):
    """Messages per ns of `channels` over the file's span (statistics), inf when unknown (then
    one chunk a unit)."""
    statistics = summary.statistics
    if statistics is None:
        return math.inf
    count = sum(statistics.channel_message_counts.get(cid, 0) for cid in channels)
    span = statistics.message_end_time - statistics.message_start_time
    return count / span if span > 0 else math.inf
