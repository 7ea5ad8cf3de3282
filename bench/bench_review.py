#!/usr/bin/env python3
"""`review` throughput on a generated archive, and its task graph at fleet size (issue 17).

Generates B bags of M JointState messages of the 6-joint arm (500 Hz, MCAP, each its own
motion; into a temporary folder that is deleted afterwards, never the repository), then
measures in one run:
  1. the ceiling: rosbags' plain read + deserialize in one process (on the first bags);
  2. `replay` run bag by bag (worker processes for the usable cores, on the first bags);
  3. `review` of the whole archive on an embedded LocalCluster of 1 and of 2 workers:
     samples/s, and the peak RSS of each worker process (sampled every 50 ms, psutil);
  4. the task graph of D dives of R ranges each (plan -> R ranges -> finish per dive) built
     with dask.delayed and optimised without running it (tasks, build and optimise time),
     then the same graph of no-op tasks run through a LocalCluster's scheduler: tasks/s,
     i.e. the scheduler's cost per task, for the fleet-size estimate in bench/README.md.

The per-bag figures keep their own line so that a part can be run alone: --bags 0 skips the
archive, --dives 0 the graph.

With --baseline-tree DIR only `review`'s samples/s per worker is measured, of this tree and of
the source tree DIR (e.g. `git worktree add /tmp/review-base main` with the compiled modules
copied in), each in a fresh interpreter, alternately --rounds times: medians and their ratio.

Usage: python bench/bench_review.py [--bags 50] [--messages 200000] [--split 50000]
           [--baseline-bags 3] [--dives 10000] [--ranges 4] [--keep DIR]
           [--baseline-tree DIR [--workers 1] [--rounds 3]]
"""
import argparse
import multiprocessing
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / 'bench'))

from bench_replay import PeakMemory, messages, read_deserialize  # noqa: E402

from uwarm_manip.apps.review import run_review  # noqa: E402
from uwarm_manip.bag.output import write_joint_state_bag  # noqa: E402
from uwarm_manip.bag.replay import replay  # noqa: E402
from uwarm_manip.description.arm_file import load_arm  # noqa: E402

ARM = ROOT / 'config' / 'arms' / 'rov_arm_6dof.yaml'


class WorkerMemory(PeakMemory):
    """PeakMemory that also keeps the peak RSS (bytes) of each process below this one (the
    cluster's workers and nannies) in `peaks`."""

    def __init__(self, period=0.05):
        super().__init__(period)
        self.peaks = {}

    def _total(self):
        total = self.process.memory_info().rss
        for child in self.process.children(recursive=True):
            try:
                rss = child.memory_info().rss
            except Exception:       # just exited
                continue
            self.peaks[child.pid] = max(self.peaks.get(child.pid, 0), rss)
            total += rss
        return total

    def largest(self, count):
        return sorted(self.peaks.values(), reverse=True)[:count]


def generate(job):
    path, count, seed, joint_names = job
    if not os.path.exists(path):
        write_joint_state_bag(path, messages(count, joint_names, seed=seed))
    return path


def fleet_graph(dives, ranges):
    """The delayed objects of `dives` dives of `ranges` ranges: the review's task shape (a plan,
    its ranges depending on it, a finish depending on them all) with no-op stand-ins (builtins,
    pickled by reference as the package's task functions are)."""
    import operator

    from dask import delayed
    plans = [delayed(operator.pos, pure=False)(i) for i in range(dives)]
    return [delayed(operator.contains, pure=False)(
        [delayed(operator.add, pure=False)(p, k) for k in range(ranges)], p) for p in plans]


def simulate(dives, ranges):
    from dask.base import collections_to_expr
    from dask.distributed import Client, LocalCluster
    start = time.perf_counter()
    finishes = fleet_graph(dives, ranges)
    built = time.perf_counter() - start
    start = time.perf_counter()
    graph = collections_to_expr(finishes, optimize_graph=True).__dask_graph__()
    optimise = time.perf_counter() - start
    print(f'graph    {dives:,} dives x {ranges} ranges: {len(graph):,} tasks '
          f'({len(graph) / max(dives, 1):g} per dive), built in {built:.1f} s, optimised in '
          f'{optimise:.1f} s')
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=':0', silence_logs=50) as cluster, \
            Client(cluster) as client:
        start = time.perf_counter()
        futures = client.compute(finishes)
        client.gather(futures)
        elapsed = time.perf_counter() - start
    print(f'schedule {len(graph):,} no-op tasks on 2 workers: {elapsed:.1f} s = '
          f'{len(graph) / elapsed:,.0f} tasks/s ({elapsed / len(graph) * 1e6:.0f} us per task)')


REVIEW_ONE = """
import json, sys
from uwarm_manip.apps.review import run_review
from uwarm_manip.description.arm_file import load_arm
bags, arm, out, workers, split = json.loads(sys.argv[1])
result = run_review(bags, load_arm(arm), out, workers=workers, messages_per_range=split)
print(json.dumps([result.samples, result.seconds]))
"""


RANGES_ONE = """
import json, os, sys, time
from uwarm_manip.apps.review_summary import DEFAULT_THRESHOLDS
from uwarm_manip.apps.review_tasks import Settings, plan_bag, review_range
from uwarm_manip.bag.source import DEFAULT_CHUNK
from uwarm_manip.description.arm_file import load_arm
from uwarm_manip.apps.review_inputs import arm_digest
bags, arm_path, out, workers, split = json.loads(sys.argv[1])
arm = load_arm(arm_path)
settings = Settings(arm, arm_digest(arm), '/joint_states', None, tuple(DEFAULT_THRESHOLDS), split,
                    DEFAULT_CHUNK, out)
os.makedirs(out, exist_ok=True)
samples = seconds = 0
for index, bag in enumerate(bags):
    plan = plan_bag(index, bag, f'b{index}', settings)
    for k in range(len(plan.ranges)):
        start = time.perf_counter()
        part = review_range(plan, k, settings, out)
        seconds += time.perf_counter() - start
        samples += part.samples
print(json.dumps([samples, seconds]))
"""


def review_in(tree, bags, out, workers, split, script=REVIEW_ONE):
    """(samples, seconds) of `review` of `bags` with the uwarm_manip of source tree `tree`, in
    a fresh interpreter (so that two trees can be timed alternately in one run)."""
    import json
    import subprocess
    shutil.rmtree(out, ignore_errors=True)
    env = dict(os.environ, PYTHONPATH=str(tree))
    done = subprocess.run([sys.executable, '-c', script,
                           json.dumps([bags, str(ARM), out, workers, split])],
                          env=env, cwd=str(tree), capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def compare_trees(bags, folder, base, workers, split, rounds):
    """`review` samples/s per worker of this tree against the tree `base` (e.g. a worktree of
    main), alternately `rounds` times: whole runs (cluster start, plan, finish and report
    included) and the range tasks alone (`review_range` in one process, timed around each
    call); medians and their ratios."""
    import numpy as np
    rates = {(kind, name): [] for kind in ('review', 'ranges') for name in ('this', 'base')}
    out = os.path.join(folder, 'out_compare')
    for round_ in range(rounds):
        for name, tree in (('this', ROOT), ('base', base)):
            samples, seconds = review_in(tree, bags, out, workers, split)
            rates['review', name].append(samples / seconds / workers)
            ranges, range_seconds = review_in(tree, bags, out, 1, split, RANGES_ONE)
            rates['ranges', name].append(ranges / range_seconds)
            print(f'round {round_ + 1}: {name} tree ({tree}): review '
                  f'{rates["review", name][-1]:,.0f} samples/s per worker ({samples:,} in '
                  f'{seconds:.1f} s, {workers} worker(s)), range tasks alone '
                  f'{rates["ranges", name][-1]:,.0f} samples/s; load {os.getloadavg()[0]:.1f}')
    for kind, what in (('review', 'review runs'), ('ranges', 'range tasks alone')):
        this = float(np.median(rates[kind, 'this']))
        then = float(np.median(rates[kind, 'base']))
        print(f'review   {what}, samples/s per worker, median of {rounds}: this tree '
              f'{this:,.0f}, base {then:,.0f}: ratio {this / then:.2f}')


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--bags', type=int, default=50)
    parser.add_argument('--messages', type=int, default=200_000)
    parser.add_argument('--split', type=int, default=50_000)
    parser.add_argument('--baseline-bags', type=int, default=3,
                        help='bags measured for the ceiling and for replay bag by bag')
    parser.add_argument('--dives', type=int, default=10_000)
    parser.add_argument('--ranges', type=int, default=4)
    parser.add_argument('--keep', metavar='DIR', help='generate into DIR and keep the bags')
    parser.add_argument('--baseline-tree', metavar='DIR',
                        help='only compare review per worker with the source tree DIR (a '
                             'worktree of main with its compiled modules), alternately')
    parser.add_argument('--workers', type=int, default=1, help='workers for --baseline-tree')
    parser.add_argument('--rounds', type=int, default=3, help='rounds for --baseline-tree')
    args = parser.parse_args(argv)
    arm = load_arm(str(ARM))
    folder = args.keep or tempfile.mkdtemp(prefix='uwarm_bench_review_')
    archive = os.path.join(folder, 'archive')
    os.makedirs(archive, exist_ok=True)
    try:
        if not args.bags:
            simulate(args.dives, args.ranges)
            return 0
        start = time.perf_counter()
        jobs = [(os.path.join(archive, f'dive_{k:04d}.mcap'), args.messages, k + 1,
                 arm.joint_names) for k in range(args.bags)]
        with multiprocessing.Pool() as pool:
            bags = pool.map(generate, jobs)
        size = sum(os.path.getsize(b) for b in bags)
        print(f'archive  {args.bags} bags x {args.messages:,} messages, {size / 1e6:,.0f} MB '
              f'({time.perf_counter() - start:.0f} s to generate or find)')
        print(f'machine: {os.cpu_count()} cores, load average '
              f'{", ".join(f"{v:.2f}" for v in os.getloadavg())}')
        if args.baseline_tree:
            compare_trees(bags, folder, args.baseline_tree, args.workers, args.split,
                          args.rounds)
            return 0
        baseline = bags[:args.baseline_bags]
        count = seconds = 0
        for bag in baseline:
            n, s = read_deserialize(bag)
            count, seconds = count + n, seconds + s
        print(f'ceiling  rosbags read + deserialize:  {count / seconds:10,.0f} msgs/s '
              f'({len(baseline)} bags, one process)')
        start, samples = time.perf_counter(), 0
        for bag in baseline:
            samples += replay(bag, arm, quiet=True).samples
        elapsed = time.perf_counter() - start
        print(f'replay   bag by bag (all cores):      {samples / elapsed:10,.0f} samples/s '
              f'({len(baseline)} bags in {elapsed:.1f} s)')
        for workers in (1, 2):
            out = os.path.join(folder, f'out_{workers}')
            shutil.rmtree(out, ignore_errors=True)
            with WorkerMemory() as memory:
                result = run_review(bags, arm, out, workers=workers,
                                    messages_per_range=args.split)
            peaks = ', '.join(f'{p / 1e6:.0f}' for p in memory.largest(workers))
            print(f'review   {workers} worker(s):               '
                  f'{result.samples / result.seconds:10,.0f} samples/s ({result.samples:,} in '
                  f'{result.seconds:.1f} s, cluster start and report included), peak RSS of '
                  f'the largest {workers} processes: {peaks} MB')
        if args.dives:
            simulate(args.dives, args.ranges)
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
