"""A bag split into time ranges gives the whole bag's samples: every range, read with a short
overlap before it (`bag.ranges`), starts in the Sequencer state the whole bag reaches there —
velocity estimates without velocities in the messages, repeated and backward stamps, rejected
messages, a locked joint carried only now and then — for every split down to one message per
range; `samples.history_free` holds only when the past is really forgotten."""
import numpy as np
import pytest
from bag_fixtures import ROV_ARM, ROV_BAGS, write_raw_joint_states
from test_urdf import SPLIT_HYDRO, SPLIT_URDF, build

from uwarm_manip.bag.ranges import RangeSequence, range_count, time_ranges
from uwarm_manip.bag.samples import Decoded, Rejections, Sequencer, history_free
from uwarm_manip.bag.source import JointStateSource
from uwarm_manip.description.arm_file import load_arm

FIELDS = ('stamp_ns', 'q', 'qd', 'qd_from_message', 'locked')


def whole_bag(source, arm):
    return RangeSequence(source, arm)


def joined(sequences):
    """Every SampleChunk field of the sequences concatenated, and the summed rejections."""
    chunks = [chunk for sequence in sequences for chunk in sequence.chunks()]
    out = {}
    for name in FIELDS:
        parts = [getattr(c, name) for c in chunks]
        out[name] = None if parts[0] is None else np.concatenate(parts)
    total = Rejections()
    for sequence in sequences:
        total.merge(sequence.sequencer.rejections)
    return out, dict(total.counts)


def assert_same(a, b):
    for name in FIELDS:
        if a[0][name] is None:
            assert b[0][name] is None
        else:
            np.testing.assert_array_equal(a[0][name], b[0][name], err_msg=name)
    assert a[1] == b[1]


def log_times(source):
    return [log_ns for _, log_ns, _ in source.reader.messages(connections=source.connections)]


def awkward_bag(path, seed=3, count=120):
    """The split URDF arm (j1, j2, locked finger_joint): no velocities but in a few messages,
    header stamps that repeat and jump back, the finger carried in some messages only, a few
    messages the node rejects; log times strictly increasing."""
    rng = np.random.default_rng(seed)
    rows, stamp, q = [], 5 * 10**9, np.zeros(2)
    for k in range(count):
        step = rng.choice([0, 10_000_000, 20_000_000, -30_000_000], p=[0.15, 0.6, 0.15, 0.1])
        stamp += int(step)
        q = np.clip(q + rng.uniform(-0.05, 0.05, 2), -1, 1)  # ≤ 5 rad/s: within max_joint_speed
        names, position, velocity = ['j2', 'j1'], [q[1], q[0]], []
        if rng.random() < 0.08:
            names.append('finger_joint')
            position.append(rng.uniform(-1.5, 1.5))          # clamped into [-1, 1]
        if rng.random() < 0.05:
            velocity = list(rng.uniform(-1, 1, len(names)))
        if k % 17 == 9:
            position[0] = np.nan                              # rejected: non-finite
        rows.append((10**9 + k * 1000, stamp, names, position, velocity))
    write_raw_joint_states(path, rows)


def test_time_ranges_cover_the_bag_in_order():
    with JointStateSource(ROV_BAGS[0], '/joint_states', load_arm(ROV_ARM).joint_state_names) \
            as source:
        assert range_count(source.message_count, 1500) == 1
        assert time_ranges(source, 10**6) == [(None, None)]
        ranges = time_ranges(source, 400)
        assert len(ranges) == range_count(1500, 400) == 4
        assert ranges[0][0] is None and ranges[-1][1] is None
        assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:]))
        first, end = source.log_span
        assert all(first < a[1] < end for a in ranges[:-1])


@pytest.mark.parametrize('bag', ROV_BAGS)
def test_bundled_bag_in_ranges_equals_the_whole_bag(bag):
    arm = load_arm(ROV_ARM)
    with JointStateSource(bag, '/joint_states', arm.joint_state_names, chunk_size=100) as source:
        expected = joined([whole_bag(source, arm)])
        for per_range in (1000, 377, 64):
            sequences = [RangeSequence(source, arm, start, stop)
                         for start, stop in time_ranges(source, per_range)]
            assert_same(joined(sequences), expected)


def test_awkward_bag_split_at_every_message_equals_the_whole_bag(tmp_path):
    arm = build(SPLIT_URDF, SPLIT_HYDRO)
    path = str(tmp_path / 'awkward.mcap')
    awkward_bag(path)
    with JointStateSource(path, '/joint_states', arm.joint_state_names, chunk_size=7) as source:
        expected = joined([whole_bag(source, arm)])
        assert sum(expected[1].values()) == len(range(9, 120, 17))
        assert not expected[0]['qd_from_message'].all()
        times = log_times(source)
        for step in (1, 2, 5, 13):
            edges = [None] + times[step::step] + [None]
            sequences = [RangeSequence(source, arm, a, b) for a, b in zip(edges[:-1], edges[1:])]
            assert_same(joined(sequences), expected)
        # the finger is carried rarely: some ranges had to read further back than 16 messages
        overlaps = [RangeSequence(source, arm, t) for t in times[1:]]
        for sequence in overlaps:
            list(sequence.chunks())
        assert max(s.overlap_messages for s in overlaps) > 16


def test_a_range_after_a_long_silence_of_the_locked_joint_reads_back_to_the_start(tmp_path):
    """The finger is carried only in the first message: a range's overlap cannot fix the
    locked value, it widens until it reaches the bag's start, and the value is still right."""
    arm = build(SPLIT_URDF, SPLIT_HYDRO)
    t = 10**9 + 10_000_000 * np.arange(300)
    rows = [(s, s, ['j1', 'j2'] + (['finger_joint'] if k == 0 else []),
             [np.sin(k / 50), np.cos(k / 40)] + ([0.37] if k == 0 else []),
             [0.1, 0.2] + ([0.0] if k == 0 else [])) for k, s in enumerate(t.tolist())]
    path = str(tmp_path / 'silent.mcap')
    write_raw_joint_states(path, rows)
    with JointStateSource(path, '/joint_states', arm.joint_state_names) as source:
        late = RangeSequence(source, arm, int(t[250]))
        got = joined([late])
        assert late.overlap_messages >= 250          # every widening, down to the start
        np.testing.assert_array_equal(got[0]['locked'], np.full((50, 1), 0.37))
        assert_same(joined([RangeSequence(source, arm, None, int(t[250])), late]),
                    joined([whole_bag(source, arm)]))


def random_decoded(rng, count, locked=0, p_velocity=0.0, p_repeat=0.2, p_back=0.1,
                   p_carried=0.5):
    steps = rng.choice([0.0, 0.01, -0.02], size=count, p=[p_repeat, 1 - p_repeat - p_back, p_back])
    seconds = 3.0 + np.cumsum(steps)
    stamp_ns = np.round(seconds * 1e9).astype(np.int64)
    q = rng.uniform(-1, 1, (count, 2))
    given = rng.random(count) < p_velocity
    qd = np.where(given[:, None], rng.uniform(-1, 1, (count, 2)), np.nan)
    carried = None
    if locked:
        carried = np.where(rng.random((count, locked)) < p_carried,
                           rng.uniform(-1, 1, (count, locked)), np.nan)
    return Decoded(stamp_ns, seconds, q, qd, given, carried, Rejections(),
                   np.arange(count, dtype=np.intp))


def outputs_after(prefix, stretch, probe, locked):
    """The probe's samples from a Sequencer given prefix (or nothing) and the stretch."""
    from uwarm_manip.description.arm import LockedJoint
    joints = [LockedJoint(f'l{k}', f'l{k}', 0.0) for k in range(locked)]
    sequencer = Sequencer(2, joints)
    for part in ([prefix] if prefix is not None else []) + [stretch]:
        sequencer(part)
    chunk = sequencer(probe)
    return chunk.qd, chunk.locked


@pytest.mark.parametrize('locked', [0, 1, 2])
def test_history_free_means_the_past_is_forgotten(locked):
    """Whenever history_free(stretch) holds, a Sequencer given any prefix before the stretch
    continues exactly as one given the stretch alone; and without it they do differ, often."""
    rng = np.random.default_rng(locked)
    free = differ_when_not_free = not_free = 0
    for trial in range(400):
        stretch = random_decoded(rng, int(rng.integers(1, 6)), locked,
                                 p_velocity=rng.choice([0.0, 0.2]))
        probe = random_decoded(rng, 3, locked)
        alone = outputs_after(None, stretch, probe, locked)
        for _ in range(3):
            prefix = random_decoded(rng, int(rng.integers(1, 8)), locked, p_velocity=0.3)
            after = outputs_after(prefix, stretch, probe, locked)
            same = np.array_equal(after[0], alone[0]) and (
                locked == 0 or np.array_equal(after[1], alone[1]))
            if history_free(stretch):
                assert same, (trial, stretch, prefix)
            else:
                differ_when_not_free += not same
        free += history_free(stretch)
        not_free += not history_free(stretch)
    assert free > 40 and not_free > 40 and differ_when_not_free > 40
