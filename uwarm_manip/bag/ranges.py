"""Time ranges of a bag, each sequenced exactly as the whole bag is.

A long bag is split into ranges of log time so that its parts can be evaluated at the same time
(`review`). Each range is read on its own: through the MCAP chunk index (`mcap_chunks`: the
chunks that overlap it), or by rosbags' indexed SQLite3 query or the ROS 1 bag index, so a
range costs its own messages (and the rest of its first and last MCAP chunks) only.

The samples of a range depend on the messages before it (the Sequencer's velocity estimate and
locked joints' values run across the whole bag). A range is therefore read from a short stretch
before its start (OVERLAP_MESSAGES at the bag's mean rate), which is decoded and sequenced but
not returned; when `samples.history_free` cannot show that this stretch has fixed the
Sequencer's state, the stretch is widened (x4) until it can or until it reaches the bag's start.
Either way the range's samples are the whole bag's, bit for bit.
"""
import math

from .samples import Sequencer, decode_raw, history_free

OVERLAP_MESSAGES = 16       # a stretch of this many messages nearly always fixes the state
WIDEN = 4


def range_count(messages, messages_per_range):
    """How many time ranges a bag of `messages` JointStates is split into."""
    return max(1, math.ceil(messages / max(1, messages_per_range)))


def time_ranges(source, messages_per_range):
    """[(start, stop), ...] log-time ranges (ns, [start, stop); None: open) covering the bag of
    `source` (a JointStateSource) in order, about `messages_per_range` messages each when the
    messages are evenly spread in time."""
    first, end = source.log_span
    parts = range_count(source.message_count, messages_per_range)
    edges = sorted({first + (end - first) * k // parts for k in range(1, parts)} - {first})
    bounds = [None] + edges + [None]
    return list(zip(bounds[:-1], bounds[1:]))


class RangeSequence:
    """The SampleChunks of the messages of `source` with log time in [start, stop), as the
    whole bag's Sequencer gives them. `chunks()` yields them; `sequencer.rejections` then
    counts the range's own rejected messages. `first_index` of the chunks counts from the
    range's first sample (the bag-wide index needs the sample counts of the earlier ranges).
    `vehicle` (a bag.vehicle.VehicleStates, whose filters run from the bag's start): only for
    a range that starts with the bag."""

    def __init__(self, source, arm, start=None, stop=None, vehicle=None):
        if vehicle is not None and start is not None:
            raise ValueError('the vehicle\'s motion is sequenced from the bag\'s start only')
        self.source, self.arm = source, arm
        self.start, self.stop = start, stop
        self.sequencer = Sequencer(arm.dof, arm.locked, vehicle)
        self.overlap_messages = 0       # messages read before `start` (for the benchmark)

    def _decode(self, raws):
        return decode_raw(raws, self.arm.joint_state_names, self.arm.locked, self.source.path,
                          self.source.cdr)

    def _warm_up(self):
        """Sequence the stretch before `start`, widening it until it fixes the state."""
        first, end = self.source.log_span
        period = max(1, (end - first) // max(1, self.source.message_count))
        window = OVERLAP_MESSAGES * period
        while True:
            low = self.start - window
            if low <= first:
                low = None
            trial = Sequencer(self.arm.dof, self.arm.locked)
            fixed = low is None
            for raws in self.source.raw_chunks(low, self.start):
                decoded = self._decode(raws)
                self.overlap_messages += decoded.read
                trial(decoded)
                fixed = fixed or history_free(decoded)
            if fixed:
                trial.restart_counts()
                self.sequencer = trial
                return
            window *= WIDEN

    def chunks(self):
        if self.start is not None:
            self._warm_up()
        for raws in self.source.raw_chunks(self.start, self.stop):
            yield self.sequencer(self._decode(raws))
