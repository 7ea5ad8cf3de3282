#!/usr/bin/env python3
"""Bag replay throughput and peak memory (issue 4 benchmark).

Generates a bag of N JointState messages of the 6-joint arm (plus gripper joint) into a temp
folder (never into the repository), then measures in one run:
  1. the ceiling: rosbags' plain read + deserialize of every message (one process);
  2. replay without output (batch evaluation in worker processes): samples/s, peak memory;
  3. replay with MCAP output (the node's messages, markers every 10th sample) on the first
     M messages: samples/s, peak memory, and the CPU seconds of both replays of that bag (on
     a shared machine the CPU ratio moves less with the load than the wall-clock one).
Peak memory is the largest summed RSS of the process and its workers, sampled every 50 ms
(psutil). Targets: >= 30,000 samples/s without output, < 500 MB.

The read ceilings and replay without output run alternately `--rounds` times (medians: the
machine may be shared); the per-message costs of splitting MCAP chunks and of the compiled
decoder are timed in one process.

Usage: python bench/bench_replay.py [--messages 1000000] [--output-messages 20000] [--jobs J]
           [--rounds 3]
"""
import argparse
import contextlib
import os
import shutil
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from uwarm_manip.bag.output import write_joint_state_bag  # noqa: E402
from uwarm_manip.bag.replay import default_jobs, replay  # noqa: E402
from uwarm_manip.description.arm_file import load_arm  # noqa: E402

ARM = ROOT / 'config' / 'arms' / 'rov_arm_6dof.yaml'
RATE_HZ = 500                # message rate of the generated bag


class PeakMemory:
    """Largest summed RSS (bytes) of this process and its children while active."""

    def __init__(self, period=0.05):
        import psutil
        self.process = psutil.Process()
        self.period, self.peak = period, 0
        self._stop = threading.Event()

    def _total(self):
        total = self.process.memory_info().rss
        for child in self.process.children(recursive=True):
            with contextlib.suppress(Exception):     # a worker that just exited
                total += child.memory_info().rss
        return total

    def _run(self):
        while not self._stop.is_set():
            self.peak = max(self.peak, self._total())
            self._stop.wait(self.period)

    def __enter__(self):
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, self._total())


def messages(count, joint_names, seed=1):
    """A random-walk-free smooth motion: each joint a sum of two sines (rad), exact velocity."""
    rng = np.random.default_rng(seed)
    amplitude = rng.uniform(0.2, 1.0, (2, len(joint_names)))
    frequency = rng.uniform(0.05, 0.5, (2, len(joint_names)))
    names = list(joint_names) + ['gripper_jaw_joint']
    t0 = 1_700_000_000 * 10**9
    for k in range(count):
        t = k / RATE_HZ
        phase = 2 * np.pi * frequency * t
        q = (amplitude * np.sin(phase)).sum(axis=0)
        qd = (amplitude * 2 * np.pi * frequency * np.cos(phase)).sum(axis=0)
        yield (t0 + k * (10**9 // RATE_HZ), names, np.append(q, 0.02), np.append(qd, 0.0))


class CpuTime:
    """User + system CPU seconds of this process and its (finished) children in a block."""

    def __enter__(self):
        self._start = os.times()
        return self

    def __exit__(self, *exc):
        end = os.times()
        self.seconds = sum(end[k] - self._start[k] for k in range(4))


def read_deserialize(path):
    """rosbags alone: read and deserialize every message; returns (count, seconds)."""
    from rosbags.highlevel import AnyReader
    start, count = time.perf_counter(), 0
    with AnyReader([Path(path)]) as reader:
        for con, _, raw in reader.messages():
            reader.deserialize(raw, con.msgtype)
            count += 1
    return count, time.perf_counter() - start


def raw_read(path):
    """mcap's reader alone: every message's raw bytes, no decoding; returns (count, seconds)."""
    from mcap.reader import make_reader
    start, count = time.perf_counter(), 0
    with open(path, 'rb') as stream:
        for _ in make_reader(stream).iter_messages():
            count += 1
    return count, time.perf_counter() - start


def read_costs(path, arm, limit=None):
    """Per-message costs of replay's reading in one process, us: reading the bag's MCAP chunks
    and splitting them into their JointStates' bytes (`bag.mcap_chunks`, what a worker does per
    chunk: the mcap C++ library's record parser), the same with mcap's Python `breakup_chunk`
    as the splitter (the yardstick), and the compiled decoder (ros.decoding) on those bytes;
    (split us, breakup_chunk us, decode us, messages)."""
    from uwarm_manip.bag.mcap_chunks import McapChunk
    from uwarm_manip.bag.source import JointStateSource
    from uwarm_manip.ros.decoding import RawJointStates
    with JointStateSource(path, '/joint_states', arm.joint_state_names) as source:
        units = [u for u in source.raw_chunks() if isinstance(u, McapChunk)]
    start = time.perf_counter()
    raws = [raw for unit in units for raw in unit.messages()]
    split = (time.perf_counter() - start) / len(raws)
    start = time.perf_counter()
    yardstick = [raw for unit in units for raw in breakup_messages(unit)]
    breakup = (time.perf_counter() - start) / len(yardstick)
    assert yardstick == raws
    decoder = RawJointStates(arm.joint_state_names, arm.locked)
    start = time.perf_counter()
    for first in range(0, len(raws), 2048):
        decoder.decode_many(raws[first:first + 2048])
    compiled = (time.perf_counter() - start) / len(raws)
    return split * 1e6, breakup * 1e6, compiled * 1e6, len(raws)


def breakup_messages(unit):
    """`McapChunk.messages` with mcap's Python `breakup_chunk` splitting the chunks."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Chunk, Message
    from mcap.stream_reader import breakup_chunk
    start = unit.start if unit.start is not None else -1
    stop = unit.stop if unit.stop is not None else 2 ** 64
    out = []
    with open(unit.file, 'rb') as stream:
        for offset in unit.offsets:
            stream.seek(offset + 9)         # past the record's opcode and length
            chunk = Chunk.read(ReadDataStream(stream))
            out.extend(sorted((r for r in breakup_chunk(chunk) if isinstance(r, Message)
                               and r.channel_id in unit.channels and start <= r.log_time < stop),
                              key=lambda r: r.log_time))
    return [r.data for r in out]


def median(values):
    return float(np.median(values))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--messages', type=int, default=1_000_000)
    parser.add_argument('--output-messages', type=int, default=20_000)
    parser.add_argument('--jobs', type=int, default=None)
    parser.add_argument('--rounds', type=int, default=3,
                        help='alternate the read ceilings and replay this many times (medians)')
    parser.add_argument('--keep', metavar='DIR', help='generate into DIR and keep the bags')
    args = parser.parse_args(argv)
    arm = load_arm(str(ARM))
    jobs = args.jobs or default_jobs()
    folder = args.keep or tempfile.mkdtemp(prefix='uwarm_bench_replay_')
    os.makedirs(folder, exist_ok=True)
    big = os.path.join(folder, f'joint_states_{args.messages}.mcap')
    small = os.path.join(folder, f'joint_states_{args.output_messages}.mcap')
    try:
        for path, count in ((big, args.messages), (small, args.output_messages)):
            if not os.path.exists(path):
                start = time.perf_counter()
                write_joint_state_bag(path, messages(count, arm.joint_names))
                elapsed = time.perf_counter() - start
                print(f'generated {path}: {count} messages, '
                      f'{os.path.getsize(path) / 1e6:.0f} MB in {elapsed:.0f} s')
        print(f'machine: {os.cpu_count()} cores, load average '
              f'{", ".join(f"{v:.2f}" for v in os.getloadavg())}; replay jobs {jobs}')
        rosbags, mcap, rates, cpu_rates, rosbags_cpu, mcap_cpu = [], [], [], [], [], []
        for round_ in range(args.rounds):       # alternately, on a shared machine
            with CpuTime() as cpu:
                count, seconds = read_deserialize(big)
            rosbags.append(count / seconds)
            rosbags_cpu.append(count / cpu.seconds)
            with CpuTime() as cpu:
                count, raw_seconds = raw_read(big)
            mcap.append(count / raw_seconds)
            mcap_cpu.append(count / cpu.seconds)
            with PeakMemory() as memory, CpuTime() as cpu:
                summary = replay(big, arm, jobs=jobs, quiet=True)
            rates.append(summary.rate)
            cpu_rates.append(summary.samples / cpu.seconds)
            print(f'round {round_ + 1}: rosbags read + deserialize {rosbags[-1]:,.0f} msgs/s, '
                  f'mcap raw read {mcap[-1]:,.0f} msgs/s, replay {rates[-1]:,.0f} samples/s '
                  f'(ratios {rates[-1] / rosbags[-1]:.2f}, {rates[-1] / mcap[-1]:.2f}); per '
                  f'CPU second {rosbags_cpu[-1]:,.0f}, {mcap_cpu[-1]:,.0f}, '
                  f'{cpu_rates[-1]:,.0f}; load {os.getloadavg()[0]:.1f}')
        print(f'ceiling  rosbags read + deserialize: {median(rosbags):10,.0f} msgs/s '
              f'(median of {args.rounds}, one process), {median(rosbags_cpu):,.0f} per CPU s')
        print(f'ceiling  mcap raw read (no decoding): {median(mcap):10,.0f} msgs/s '
              f'(median, one process), {median(mcap_cpu):,.0f} per CPU s')
        split_us, breakup_us, compiled_us, _ = read_costs(big, arm)
        print(f'read     one process: MCAP chunks read and split into messages {split_us:.2f} '
              f'us/msg (mcap\'s breakup_chunk as the splitter: {breakup_us:.2f}), '
              f'compiled decoder {compiled_us:.2f} us/msg')
        ratios = [r / c for r, c in zip(rates, rosbags)]
        raw_ratios = [r / c for r, c in zip(rates, mcap)]
        print(f'ratio    replay / rosbags read + deserialize: {median(ratios):.2f} (median of '
              f'the rounds\' ratios), replay / mcap raw read: {median(raw_ratios):.2f}')
        print(f'replay   no output:                  {median(rates):10,.0f} samples/s '
              f'(median; {summary.samples} samples), peak memory {memory.peak / 1e6:.0f} MB '
              f'(last round), {median(cpu_rates):,.0f} samples per CPU second (parent and '
              f'workers)')
        out = os.path.join(folder, 'replay_out.mcap')
        # a kept folder holds the last run's output: replacing it would time the kernel freeing
        # that file's 132 MB too (0.07-0.09 s, a third of the run), not the writing
        Path(out).unlink(missing_ok=True)
        with CpuTime() as plain_cpu:
            plain = replay(small, arm, jobs=jobs, quiet=True)       # the same bag
        with PeakMemory() as memory, CpuTime() as out_cpu:
            summary = replay(small, arm, out=out, every=10, jobs=jobs, quiet=True)
        print(f'replay   MCAP output (every 10):     {summary.rate:10,.0f} samples/s '
              f'({summary.samples} in {summary.seconds:.1f} s, {os.path.getsize(out) / 1e6:.0f} '
              f'MB written), peak memory {memory.peak / 1e6:.0f} MB; ratio to replay of '
              f'the same bag without output {summary.rate / plain.rate:.2f}')
        print(f'cpu      same bag, CPU s (this process + workers): without output '
              f'{plain_cpu.seconds:.2f}, with MCAP output {out_cpu.seconds:.2f}; samples per '
              f'CPU second ratio {plain_cpu.seconds / out_cpu.seconds:.2f}')
        start = time.perf_counter()
        from uwarm_manip.model.evaluation import evaluate
        rows = np.random.default_rng(0).uniform(-1, 1, (20_000, 2 * arm.dof))
        evaluate(arm, rows[:, :arm.dof], rows[:, arm.dof:])
        per_sample = (time.perf_counter() - start) / len(rows)
        print(f'core     batch evaluate (one core):  {1 / per_sample:10,.0f} samples/s '
              f'({per_sample * 1e6:.1f} us/sample)')
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
