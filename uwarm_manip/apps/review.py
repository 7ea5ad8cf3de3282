"""`uwarm-manip review`: every bag of an archive through the model on Dask distributed, with a
summary a pilot reads.

The run (this process, the client) finds the bags (`review_inputs`), submits one `plan_bag`
task per bag, and, as each plan comes back, that bag's `review_range` tasks (one per time
range: a long dive does not serialise the run) and its `finish_bag` task (`review_tasks`);
a bag whose inputs did not change since the last run into the same folder is not evaluated
again, a bag with the inputs of another of the run is evaluated once (`duplicate_of`). Rows
come back as they finish and are kept in the bags' order. Then `summary.csv`,
`summary.parquet` and `report.html` are written (only when complete, `files.atomic`).

The cluster: an embedded `LocalCluster` (worker processes of one thread each, nothing to
start) or, with `scheduler`, a running one (`tcp://HOST:8786`) whose workers have this package
and see the bags and the output folder at the same paths.

A bag that fails (not a bag, damaged, no usable JointState, ...) gets a row with its one-line
error and the others complete; with `fail_fast` the first failure stops the run (a BagError).
"""
import logging
import os
import shutil
import sys
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..bag.errors import BagError, BagOptionError, BagOutputError
from ..bag.output import check_target
from ..bag.progress import Progress
from ..bag.source import DEFAULT_CHUNK
from ..files.atomic import AtomicOutputs, remove_stale_in
from ..files.paths import absolute, exists, is_dir
from ..model.outputs import BY_KEY, selected
from .errors import UsageError
from .review_inputs import arm_digest, find_bags, output_names
from .review_report import write_report
from .review_summary import (
    DEFAULT_THRESHOLDS,
    read_summary_parquet,
    summary_columns,
    write_summary_csv,
    write_summary_parquet,
)
from .review_tasks import (
    Failed,
    Known,
    Plan,
    Settings,
    finish_bag,
    outputs_produced_by,
    plan_bag,
    produced_by,
    review_range,
)

DEFAULT_MESSAGES_PER_RANGE = 50_000     # ~1-3 s of one worker: small enough to spread a dive
REPORT_PLOTS = 100                      # dives plotted in report.html (the worst first)
SUMMARY_FILES = ('summary.csv', 'summary.parquet', 'report.html')


@dataclass
class ReviewResult:
    """rows (one dict per bag, in order); how many bags were evaluated, unchanged (skipped),
    duplicates, failed; samples evaluated; wall seconds; the files written."""
    rows: list
    evaluated: int
    unchanged: int
    duplicates: int
    failed: int
    samples: int
    seconds: float
    outputs: tuple


def usable_cores():
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity')
               else (os.cpu_count() or 1))


# Dask's nannies start workers with MALLOC_TRIM_THRESHOLD_=65536, which hands freed memory back
# to the system at once: every evaluation buffer of a chunk (megabytes) was then a fresh mapping,
# faulted in page by page, 11-27 % of a range task's CPU (8x the page faults; bench/README.md).
# The embedded cluster's workers keep glibc's own threshold (unless the environment sets one).
WORKER_CONFIG = {'distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_': None}


@contextmanager
def dask_client(scheduler=None, workers=None):
    """A dask.distributed Client: of a running scheduler at `scheduler`, else of an embedded
    LocalCluster of `workers` processes (default: the usable cores), one thread each
    (`WORKER_CONFIG`)."""
    import dask
    from dask.distributed import Client, LocalCluster
    if scheduler:
        try:
            client = Client(scheduler, timeout='10s')
        except (OSError, TimeoutError, ValueError) as exc:
            raise UsageError(f'--scheduler {scheduler}: cannot connect ({exc})') from None
        with client:
            yield client
        return
    with dask.config.set(WORKER_CONFIG):       # read as the nannies are made
        cluster = LocalCluster(n_workers=workers or usable_cores(), threads_per_worker=1,
                               processes=True, dashboard_address=':0',
                               silence_logs=logging.CRITICAL)
    with cluster, Client(cluster) as client:
        yield client


def one_line(exc, path):
    """The one-line error of a failed task of the bag at `path`."""
    if isinstance(exc, BagError):
        return str(exc).splitlines()[0]
    text = (str(exc).splitlines() or [''])[0]
    return f'{path}: {type(exc).__name__}' + (f': {text}' if text else '')


def _known_rows(out_dir, names):
    """{bag: (Known, row)} of the earlier summary in `out_dir` whose outputs are still those
    of that summary: both exist and record the row's bag content and inputs hashes (outputs
    that a later run, killed before its summary, replaced are not)."""
    known = {}
    for row in read_summary_parquet(str(Path(out_dir, 'summary.parquet'))):
        path = row.get('path')
        if row.get('status') != 'ok' or names.get(path) != row.get('name'):
            continue
        expected = produced_by(row.get('content_hash'), row.get('inputs_hash'))
        if outputs_produced_by(str(Path(out_dir, row['name']))) == (expected, expected):
            known[path] = (Known(row['size'], row['mtime_ns'], row['content_hash'],
                                 row['inputs_hash']), row)
    return known


def _copy_outputs(out_dir, source, target):
    with AtomicOutputs() as outputs:
        for suffix in ('.parquet', '.png'):
            shutil.copyfile(Path(out_dir, source + suffix),
                            outputs.add(Path(out_dir, target + suffix)))


class _Run:
    """The bookkeeping of one run: futures by key, rows, progress."""

    def __init__(self, client, bags, names, known, shared, out_dir, fail_fast, progress):
        from dask.distributed import as_completed
        self.client, self.bags, self.names, self.known = client, bags, names, known
        self.shared, self.out_dir, self.fail_fast = shared, out_dir, fail_fast
        self.progress = progress
        self.rows: list[dict[str, Any] | None] = [None] * len(bags)    # index -> its row
        self.plans: dict[int, Plan] = {}
        self.first_with = {}        # inputs_hash -> index of the bag whose results they are
        self.duplicates = {}        # index -> index of that bag
        self.tasks = {}             # key -> (kind, index, future)
        self.token = uuid.uuid4().hex[:12]
        self.pending = as_completed()
        self.counts = dict(evaluated=0, unchanged=0, failed=0, samples=0)
        self.messages_done = 0

    def submit(self, kind, index, func, *args, part=''):
        key = f'review-{kind}-{self.token}-{index}{part}'
        future = self.client.submit(func, *args, key=key, pure=False)
        self.tasks[key] = (kind, index, future)
        self.pending.add(future)
        return future

    def _bags_done(self):
        return sum(row is not None for row in self.rows) + len(self.duplicates)

    def _draw(self):
        self.progress.update(self.messages_done,
                             f'messages; {self._bags_done()}/{len(self.bags)} bags')

    def run(self, scratch):
        for index, bag in enumerate(self.bags):
            known = self.known.get(bag)
            self.submit('plan', index, plan_bag, index, bag, self.names[bag], self.shared,
                        known[0] if known else None)
        for future in self.pending:
            kind, index, _ = self.tasks.pop(future.key)
            if future.status == 'error':        # not a bad bag: a bug, a worker lost, ...
                self._failed(kind, index, one_line(future.exception(), self.bags[index]))
                continue
            result = future.result()
            if isinstance(result, Failed):
                self._failed(kind, index, result.error)
            elif kind == 'plan':
                self._planned(result, scratch)
            elif kind == 'range':
                self.messages_done += result.messages
            else:
                self.rows[index] = result
                self.counts['evaluated'] += 1
                self.counts['samples'] += result['samples']
            self._draw()
        self.progress.finish()
        for index, original in sorted(self.duplicates.items()):
            self.rows[index] = self._duplicate_row(index, original)
        return self.rows

    def _failed(self, kind, index, message):
        if self.fail_fast:
            self.client.cancel([f for _, _, f in self.tasks.values()])
            raise BagError(message)
        if kind == 'range':             # its finish task returns the same failure
            return
        plan = self.plans.get(index)
        self.rows[index] = {'path': self.bags[index], 'name': self.names[self.bags[index]],
                            'status': 'error', 'error': message,
                            **({'content_hash': plan.content_hash, 'inputs_hash':
                                plan.inputs_hash, 'size': plan.size, 'mtime_ns': plan.mtime_ns}
                               if plan else {})}
        self.counts['failed'] += 1

    def _planned(self, plan, scratch):
        self.plans[plan.index] = plan
        if plan.inputs_hash in self.first_with:
            self.duplicates[plan.index] = self.first_with[plan.inputs_hash]
            return
        self.first_with[plan.inputs_hash] = plan.index
        if plan.unchanged:
            self.rows[plan.index] = self.known[plan.path][1]
            self.counts['unchanged'] += 1
            return
        self.progress.total += plan.messages
        parts_dir = scratch.scratch(Path(self.out_dir, plan.name + '.parquet'))
        Path(parts_dir).mkdir()
        ranges = [self.submit('range', plan.index, review_range, plan, k, self.shared,
                              parts_dir, part=f'-{k}') for k in range(len(plan.ranges))]
        self.submit('finish', plan.index, finish_bag, plan, ranges, self.shared)

    def _duplicate_row(self, index, original):
        plan, source = self.plans[index], self.rows[original]
        row = dict(source, path=plan.path, name=plan.name, duplicate_of=source['path'],
                   size=plan.size, mtime_ns=plan.mtime_ns)
        if source['status'] == 'ok':
            _copy_outputs(self.out_dir, source['name'], plan.name)
        return row


def _check_out_dir(out_dir):
    """BagOutputError unless `out_dir` is (or can be made) a folder this process can write
    its summary files in (`bag.output.check_target`: probed by creating a file there)."""
    if exists(out_dir) and not is_dir(out_dir):
        raise BagOutputError(f'--out-dir {out_dir}: exists and is not a directory')
    try:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BagOutputError(f'--out-dir {out_dir}: {exc.strerror or exc}') from None
    for name in SUMMARY_FILES:
        check_target(str(Path(out_dir, name)), '--out-dir')


def run_review(arguments, arm, out_dir, topic='/joint_states', scheduler=None, workers=None,
               thresholds=DEFAULT_THRESHOLDS, fail_fast=False, current=None,
               messages_per_range=DEFAULT_MESSAGES_PER_RANGE, chunk_size=DEFAULT_CHUNK,
               report_plots=REPORT_PLOTS, vehicle=None, plan_topic=None):
    """Review the bags under `arguments` (paths, folders, globs) for `arm` into `out_dir`
    (created if missing); returns a ReviewResult. `thresholds`: ((key, value), ...) of
    `uwarm_manip.model.outputs` keys (the first also picks the worst moment); `current`: the
    water velocity (m/s, base frame; None: the arm file's); `vehicle`: the bags' vehicle topics
    (bag.vehicle.VehicleTopics: each bag then one range, its filters run from its start; None:
    a still base); `plan_topic`: the JointTrajectory plans recorded there are checked (their
    counts and the infeasible ones in each bag's row and report section). Raises UsageError /
    BagError for bad arguments, and with `fail_fast` for the first bag that fails."""
    if workers is not None and workers < 1:
        raise BagOptionError(f'--workers: must be a positive number of processes, got {workers}')
    if scheduler and workers is not None:
        raise BagOptionError('--workers goes with the embedded cluster, not with --scheduler')
    if messages_per_range < 1:
        raise BagOptionError(f'--split: must be a positive number of messages, got '
                             f'{messages_per_range}')
    _check_thresholds_defined(arm, thresholds)
    started = time.perf_counter()
    out_dir = str(absolute(out_dir))
    _check_out_dir(out_dir)
    remove_stale_in(out_dir)            # a killed run's scratch folders and partial files
    bags = find_bags(arguments)
    names = output_names(bags)
    known = _known_rows(out_dir, names)
    settings = Settings(arm, arm_digest(arm), topic, None if current is None else tuple(current),
                        tuple(thresholds), messages_per_range, chunk_size, out_dir,
                        vehicle if vehicle is not None and vehicle.used else None,
                        plan_topic)
    progress = Progress(0, 'review')
    with dask_client(scheduler, workers) as client, AtomicOutputs() as scratch:
        shared = client.scatter(settings, broadcast=True)
        run = _Run(client, bags, names, known, shared, out_dir, fail_fast, progress)
        rows = run.run(scratch)
    columns = summary_columns(arm.joint_names, thresholds, plans=plan_topic is not None)
    rows = [{name: row.get(name) for name, _ in columns} for row in rows]
    targets = [str(Path(out_dir, name)) for name in SUMMARY_FILES]
    with AtomicOutputs() as outputs:
        write_summary_csv(outputs.add(targets[0]), rows, columns)
        write_summary_parquet(outputs.add(targets[1]), rows, columns)
        write_report(outputs.add(targets[2]), rows, out_dir, arm, thresholds, report_plots)
    counts = run.counts
    return ReviewResult(rows, counts['evaluated'], counts['unchanged'], len(run.duplicates),
                        counts['failed'] + sum(rows[i]['status'] != 'ok' for i in run.duplicates),
                        counts['samples'], time.perf_counter() - started, tuple(targets))


def _check_thresholds_defined(arm, thresholds):
    """A threshold on a figure `arm`'s task space has no rows for (an angular one for x, y, z;
    docs/model.md section 8) would count no time below it: refused."""
    defined = {s.key for s in selected(task_space=arm.task_space)}
    for key, value in thresholds:
        if key not in defined:
            raise BagOptionError(f'threshold {key}={value:g}: arm {arm.name} has no '
                                 f'{BY_KEY[key].rows} task rows (task space '
                                 f'{", ".join(arm.task_space)}): that figure is never defined;'
                                 f' give --threshold with one it has')


def print_result(result, stream=None):
    """The run's closing lines: counts, then one line per failed bag."""
    stream = stream or sys.stdout
    print(f'reviewed {len(result.rows)} bags in {result.seconds:.1f} s: {result.evaluated} '
          f'evaluated ({result.samples:,} samples), {result.unchanged} unchanged, '
          f'{result.duplicates} duplicates, {result.failed} failed', file=stream)
    for row in result.rows:
        if row['status'] != 'ok':
            print(f'  failed: {row["error"]}', file=stream)
    for path in result.outputs:
        print(f'wrote {path}', file=stream)
