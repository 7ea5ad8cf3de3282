"""The compiled MCAP chunk split's channel and [start, stop) filter (`bag.mcap_chunks`,
`_codec.chunk_messages`) against plain Python comparisons, on records written by mcap's own
Python record builder, for bounds that are open, negative, fractional, at the edges and beyond
MCAP's uint64 log times."""
import itertools

from mcap.data_stream import RecordBuilder
from mcap.records import Message

from uwarm_manip.bag.mcap_chunks import _bounds
from uwarm_manip.ros import _codec

TIMES = [0, 1, 2, 9, 10, 10, 11, 2 ** 63, 2 ** 64 - 1, 5]
CHANNELS = [1, 2, 1, 1, 3, 1, 2, 1, 1, 2]
BOUNDS = [None, -5, 0, 1, 1.5, 9.999, 10, 10.0, 2 ** 63, 2 ** 64 - 1, 2 ** 64, 2 ** 64 + 3]


def records():
    builder = RecordBuilder()
    for k, (channel, time) in enumerate(zip(CHANNELS, TIMES)):
        Message(channel_id=channel, sequence=k, log_time=time, publish_time=time,
                data=bytes([k]) * k).write(builder)
    return builder.end()


def test_filter_matches_python_comparisons():
    data = records()
    for start, stop in itertools.product(BOUNDS, BOUNDS):
        for channels in ([1], [1, 2], [4]):
            expected = [bytes([k]) * k for k, (c, t) in enumerate(zip(CHANNELS, TIMES))
                        if c in channels and (start is None or start <= t)
                        and (stop is None or t < stop)]
            bounds = _bounds(start, stop)
            got = [] if bounds is None else _codec.chunk_messages(data, channels, *bounds)[0]
            assert got == expected, (start, stop, channels)


def test_all_messages_in_file_order_with_their_keys():
    got, times, channels = _codec.chunk_messages(records())
    assert got == [bytes([k]) * k for k in range(len(TIMES))]
    assert times.tolist() == TIMES and channels.tolist() == CHANNELS
