"""The workers' messages handed back through shared buffers (`bag.handover`): a placed result
reads back with the same bytes, one that does not fit (or that got no buffer) goes as it is,
and `replay --out` with forked workers writes, through the buffers, what one process writes."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from bag_fixtures import ROV_ARM, ROV_BAGS

from uwarm_manip.bag.handover import Handover
from uwarm_manip.bag.pipeline import ChunkResult
from uwarm_manip.ros.encoding import MessageBatch

ROOT = Path(__file__).resolve().parent.parent


def result_of(*sizes, seed=0):
    """A ChunkResult whose messages are one MessageBatch per entry of `sizes` (bytes)."""
    rng = np.random.default_rng(seed)
    batches = []
    for size in sizes:
        data = rng.integers(0, 256, size, dtype=np.uint8)
        ends = np.array([size // 3, size], dtype=np.uint64)
        batches.append(MessageBatch(('/a', '/b'), np.array([0, 1], dtype=np.uint16),
                                    np.array([5, 6], dtype=np.int64), data, ends))
    return ChunkResult(0, np.array([5]), {}, None, batches)


def test_a_placed_result_reads_back_with_its_bytes():
    handover = Handover(2, size=1000)
    result = result_of(300, 0, 700)
    slot = handover.take()
    placed = handover.place(slot, result)
    assert placed.slot == slot
    assert [batch.data for batch in placed.messages] == [(0, 300), (300, 300), (300, 1000)]
    got = handover.receive(placed)
    assert got.slot is None
    for want, have in zip(result.messages, got.messages):
        assert have.data.tobytes() == want.data.tobytes()
        assert have.topics == want.topics and (have.ends == want.ends).all()
        assert len(have) == len(want) == 2
    handover.give(slot)
    assert sorted([handover.take(), handover.take()]) == [0, 1]


def test_what_does_not_fit_or_has_no_buffer_goes_as_it_is():
    handover = Handover(1, size=1000)
    slot = handover.take()
    assert handover.take() is None                       # every buffer in use
    too_big = result_of(600, 401)
    assert handover.place(slot, too_big) is too_big
    assert handover.place(None, too_big) is too_big
    assert handover.receive(too_big) is too_big
    handover.give(None)
    assert handover.take() is None


REPLAY_TWICE = '''
import sys
from pathlib import Path
from mcap.reader import make_reader
from uwarm_manip.bag import handover, pipeline
from uwarm_manip.bag.replay import replay
from uwarm_manip.description.arm_file import load_arm
bag, arm_file, folder = sys.argv[1:]
placed = []
receive = handover.Handover.receive
def counting(self, result):
    placed.append(result.slot is not None)
    return receive(self, result)
handover.Handover.receive = counting
arm = load_arm(arm_file)
one, pool = Path(folder, 'one.mcap'), Path(folder, 'pool.mcap')
replay(bag, arm, out=str(one), every=7, jobs=1, quiet=True)
replay(bag, arm, out=str(pool), every=7, jobs=2, chunk_size=29, quiet=True)
assert 'rclpy' not in sys.modules          # so the workers were forked
read = []
for path in (one, pool):
    with open(path, 'rb') as stream:
        read.append([(c.topic, m.log_time, m.data) for _, c, m in
                     make_reader(stream).iter_messages()])
print(len(placed), sum(placed), read[0] == read[1], len(read[0]))
'''


def test_replay_out_through_the_shared_buffers_writes_what_one_process_writes(tmp_path):
    """In a process without rclpy (the CLI's case: workers forked, so the buffers are used); a
    SQLite3 bag, which is cut into units of chunk_size messages."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get('PYTHONPATH')])]))
    done = subprocess.run([sys.executable, '-c', REPLAY_TWICE, ROV_BAGS[1], ROV_ARM,
                           str(tmp_path)], capture_output=True, text=True, env=env,
                          timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    results, through_buffers, same, messages = done.stdout.split()
    assert int(results) > 10 and int(through_buffers) == int(results)
    assert same == 'True' and int(messages) > 1000
