"""A topic of an MCAP bag read chunk by chunk with the `mcap` library, without rosbags.

The parent process only consults each file's summary (mcap's `SeekingReader.get_summary`: the
chunk index, with every chunk's log-time span, its offset and the channels it holds) and hands
out `McapChunk`s (where one or a few consecutive chunks lie), a few numbers each; whoever
decodes them (a worker process, or `review`'s range task) reads them from the file and splits
them into their messages' raw bytes (`McapChunk.messages`). So reading costs the parent nothing per
message, and a log-time range [start, stop) costs the chunks that overlap it.

Order: the bag's messages in log-time order, as mcap's and rosbags' readers yield them, is the
chunks in file order, each chunk's messages sorted (stably) by log time, when the chunks that
are read follow one another in log time (each one's first message not before the previous
one's last: what a recorder writes). `topic_chunks` returns None otherwise (chunks overlapping
in time, a file without a chunk index), and the caller reads through rosbags instead.
"""
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import get_chunk_data_stream

from ..ros import _codec  # type: ignore[attr-defined]  # compiled (ros/codec), no stubs


@dataclass(frozen=True)
class McapChunk:
    """The messages of channels `channels` with log time in [start, stop) (ns; None: open) of
    the chunk records at bytes `offsets` (consecutive chunks, in file order) of the MCAP file
    `file`: one unit of decoding."""
    file: str
    offsets: tuple[int, ...]
    channels: tuple[int, ...]
    start: int | None = None
    stop: int | None = None

    def messages(self) -> list[bytes]:
        """The messages' serialized bytes in log-time order. Each chunk is read and decompressed
        by mcap (`get_chunk_data_stream`), its records split by the mcap C++ library's own parser
        (`_codec.chunk_messages`, which also filters channels and log times): 0.19 us a message,
        against 3.7-4.0 for mcap's `breakup_chunk` (one Python object and seven reads a record)
        and 0.72 for the former `struct` loop, on a 200,000-message bag in one run
        (bench/README.md). On damaged data: ValueError at a record header cut short, as mcap
        raises; a record running past the chunk's end is cut there, as mcap's reads are (mcap
        raises OverflowError where the length is beyond 2^63); whatever mcap raises on a damaged
        chunk record (the caller names the bag). Messages lost to damage show in the count
        (`source.short_read`)."""
        out: list[bytes] = []
        bounds = _bounds(self.start, self.stop)
        if bounds is None:
            return out
        with Path(self.file).open('rb') as stream:
            for offset in self.offsets:
                stream.seek(offset)
                records = ReadDataStream(stream)
                records.read1()     # the record's opcode and length, which mcap's Chunk.read
                records.read8()     # does not read (left unchecked: damage shows in the count)
                chunk = Chunk.read(records)
                data, log_times, _ = _codec.chunk_messages(
                    _records(chunk), list(self.channels), *bounds)
                if np.any(log_times[1:] < log_times[:-1]):
                    data = [data[k] for k in np.argsort(log_times, kind='stable')]  # file order
                out.extend(data)                                            # kept for ties
        return out


def _records(chunk: Chunk) -> bytes:
    """The chunk's records, decompressed by mcap."""
    stream, size = get_chunk_data_stream(chunk)
    return stream.read(size) if size else b''


def _bounds(start, stop) -> tuple[int | None, int | None] | None:
    """[start, stop) (ns, None: open; int or float) as the compiled split's uint64 bounds
    (None: open); None when no log time (an integer in [0, 2^64)) lies in it."""
    low = None if start is None or start <= 0 else math.ceil(start)
    high = None if stop is None or stop >= 2 ** 64 else math.ceil(stop)
    if (low is not None and low >= 2 ** 64) or (high is not None and high <= (low or 0)):
        return None
    return low, high


def topic_chunks(files: Sequence[str], topic: str, msgtype: str, start=None, stop=None,
                 per_unit: int = 2048, summaries: dict | None = None) -> list[McapChunk] | None:
    """The McapChunks holding the messages of `topic` (of type `msgtype`) with log time in
    [start, stop) in the MCAP files `files` (one bag, in order), in log-time order, each of
    consecutive chunks holding about `per_unit` of them or more (estimated from the topic's mean
    rate: a recording whose chunks are mostly images holds a few JointStates a chunk); None when
    that order cannot be had chunk by chunk (see the module's docstring). `summaries`: {file:
    mcap summary} kept between calls on the same files (a range task asks three times: ~5 ms a
    read of a 300,000-message bag's). Raises what mcap raises on a damaged summary."""
    units: list[McapChunk] = []
    last_end = None
    for file in files:
        summary = summaries.get(file) if summaries is not None else None
        if summary is None:
            with Path(file).open('rb') as stream:
                summary = make_reader(stream).get_summary()
            if summaries is not None:
                summaries[file] = summary
        if summary is None or not summary.chunk_indexes:
            return None
        channels = tuple(sorted(
            cid for cid, channel in summary.channels.items() if channel.topic == topic
            and channel.schema_id in summary.schemas
            and summary.schemas[channel.schema_id].name == msgtype))
        if not channels:
            continue
        rate = _rate(summary, channels)
        offsets: list[int] = []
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
