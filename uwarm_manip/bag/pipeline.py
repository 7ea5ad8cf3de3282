"""The one replay pipeline: read -> decode -> sequence -> evaluate -> (write), the same in every
mode, in chunks (bounded memory whatever the bag's size).

- read: the bag's JointStates in log-time order, in units (`source.JointStateSource.raw_chunks`:
  where an MCAP chunk lies, or messages read by rosbags) — this process;
- decode: each unit's messages on their own (`samples.decode_raw`; an MCAP chunk is read and
  split there) — in worker processes;
- sequence: the node's per-message state, in order (`samples.Sequencer`: velocity estimates,
  locked joints, running indices) — in this process, cheap;
- produce: the model on each chunk in one batch per stretch of equal locked-joint values, and
  what the caller asked for: the per-sample scalar columns (CSV, plot, `check`), CSV text, the
  live node's messages, serialized — in worker processes (the messages in tasks of at most
  MESSAGE_TASK samples cut from a chunk);
- the results come back in order, at most `window` chunks in flight per stage.
With one worker every stage runs in this process (a pool costs more than it saves on a short
bag). Every sample is evaluated by the same routine whatever the chunking or the number of
workers, so the results are the same bits.

CSV columns are the keys of `uwarm_manip.model.outputs` ('kinematic/measure',
'water/scaled/measure', ...): a CSV column, a diagnostics key and a topic name say the same.
"""
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections import deque
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..model.evaluation import evaluate
from ..model.outputs import FLAG, KEYS, SCALARS, scalar_columns
from .handover import Handover
from .samples import Sequencer, decode_raw, folded_arm

CSV_FLOAT = '%.12g'       # 12 significant digits: far below the model's own accuracy


@dataclass(frozen=True)
class Products:
    """What to produce per chunk: csv text, the node's messages (with markers on samples whose
    bag-wide index is a multiple of `every`, for the node output `config`), for the water
    `current` (m/s, base frame; None: the arm file's), evaluated on `threads` threads (None:
    `evaluate`'s default; 1 where each process is given one core, as a Dask worker is)."""
    csv: bool = False
    messages: bool = False
    every: int = 1
    current: tuple[float, float, float] | None = None
    config: object = None
    threads: int | None = None


@dataclass
class ChunkResult:
    """stamp_ns (N,), columns (key -> (N,) of every output scalar), csv_text or None, messages
    as `ros.encoding.MessageBatch`es (serialized CDR, one per evaluated run) in publication
    order. `slot`: the shared buffer holding the messages' bytes on their way from a worker
    (`handover.Handover`; None once received, and for a result that came through the pipe)."""
    first_index: int
    stamp_ns: np.ndarray
    columns: dict
    csv_text: str | None
    messages: list[Any]
    slot: int | None = None


VEHICLE_COLUMNS = (['gravity/x', 'gravity/y', 'gravity/z']
                   + [f'{what}/{part}/{axis}' for what in ('base_twist', 'base_accel')
                      for part in ('linear', 'angular') for axis in 'xyz'])


def csv_header(joint_names, vehicle=False):
    """stamp, q/<joint>..., qd/<joint>..., with `vehicle` the base's gravity (m/s^2), twist and
    acceleration (geometry_msgs Twist / Accel field names; arm base frame), then every
    measure."""
    return (['stamp'] + [f'q/{name}' for name in joint_names]
            + [f'qd/{name}' for name in joint_names] + (VEHICLE_COLUMNS if vehicle else [])
            + list(KEYS))


def stamp_text(stamp_ns):
    """Integer nanoseconds -> exact decimal seconds text ('1700000000.012345678')."""
    return [f'{s // 1_000_000_000}.{s % 1_000_000_000:09d}' for s in stamp_ns.tolist()]


def csv_rows(stamp_ns, inputs, columns):
    """CSV text (no header) of one chunk: stamp, the inputs ((N, m): q, qd and the vehicle's
    motion if any), every measure; flags 0/1, an undefined optional value (NaN) as an empty
    cell."""
    values = np.column_stack([inputs] + [np.asarray(columns[s.key], dtype=float)
                                         for s in SCALARS])
    kinds = [CSV_FLOAT] * inputs.shape[1] + ['%d' if s.kind == FLAG else CSV_FLOAT
                                             for s in SCALARS]
    line = '%s,' + ','.join(kinds) + '\n'
    text = ''.join(line % ((stamp,) + tuple(row))
                   for stamp, row in zip(stamp_text(stamp_ns), values.tolist()))
    return text.replace(',nan', ',')      # inputs are finite: only optional values are NaN


def csv_inputs(chunk):
    """The input columns of a chunk's CSV rows: q, qd, and the vehicle's motion if any."""
    parts = [chunk.q, chunk.qd]
    if chunk.vehicle is not None:
        parts += [chunk.vehicle.gravity, chunk.vehicle.base_twist, chunk.vehicle.base_accel]
    return np.column_stack(parts)


def produce(arm, chunk, products):
    """The model on one SampleChunk and what `products` asks for."""
    if not len(chunk):                       # every message of the chunk was rejected
        return ChunkResult(chunk.first_index, chunk.stamp_ns, {key: np.zeros(0) for key in KEYS},
                           '' if products.csv else None, [])
    parts = []
    for start, stop, values in chunk.runs():
        part = slice(start, stop)
        motion = {}
        if chunk.vehicle is not None:
            rows = chunk.vehicle.part(part)
            motion = dict(gravity=rows.gravity, base_twist=rows.base_twist,
                          base_accel=rows.base_accel)
        evaluation = evaluate(folded_arm(arm, values), chunk.q[part], chunk.qd[part],
                              current=products.current, threads=products.threads, **motion)
        parts.append((evaluation, scalar_columns(evaluation), start))
    columns = (parts[0][1] if len(parts) == 1 else
               {key: np.concatenate([p[1][key] for p in parts]) for key in parts[0][1]})
    text = csv_rows(chunk.stamp_ns, csv_inputs(chunk), columns) if products.csv else None
    messages = ([node_messages(evaluation, chunk, products, start)
                 for evaluation, _, start in parts] if products.messages else [])
    return ChunkResult(chunk.first_index, chunk.stamp_ns, columns, text, messages)


def node_messages(evaluation, chunk, products, offset=0):
    """The live node's messages for every sample of `evaluation` (rows `offset`... of the
    chunk), serialized by the compiled message layer in one call (`ros.encoding.Encoders
    .batch`): a MessageBatch, the messages the node publishes (`ros.encoding.build_messages`
    per sample) in its order. The diagnostics' MonitorStatus is made once per distinct input
    bookkeeping of the rows (velocity source, vehicle inputs), its `received` the sample's
    bag-wide count. rclpy and the message packages are imported here: only the MCAP output
    needs them, and a replay without it starts its workers without them."""
    from ..ros.encoding import encoders_for
    from ..ros.status import MonitorStatus
    encoders = _WORKER['encoders'] = encoders_for(evaluation, products.config,
                                                  _WORKER.get('encoders'))
    count = evaluation.values.shape[0]
    rows = np.arange(offset, offset + count)
    index = chunk.first_index + rows
    vehicle = chunk.vehicle
    keys = zip(chunk.qd_from_message[rows].tolist(),
               *(vehicle.status_key(rows) if vehicle is not None else ()))
    statuses: list = []
    seen: dict[tuple, int] = {}
    group: list[int] = []
    for row, key in zip(rows.tolist(), keys):
        found = seen.get(key)
        if found is None:
            found = seen[key] = len(statuses)
            statuses.append(MonitorStatus(
                rejected=chunk.rejections, last_rejection=chunk.last_rejection,
                velocity_source='message' if key[0] else 'finite_difference',
                **(vehicle.status(row) if vehicle is not None else {})))
        group.append(found)
    return encoders.batch(evaluation.values, chunk.stamp_ns[rows], index % products.every == 0,
                          index + 1, statuses, np.asarray(group, dtype=np.int64))


# ---------------------------------------------------------------- the stages

_WORKER: dict[str, Any] = {}     # a worker's arm, source arguments and encoders
PR_SET_PDEATHSIG = 1          # linux/prctl.h


WATCH_PERIOD_S = 0.5          # without PR_SET_PDEATHSIG: how often a worker looks for its parent
M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3     # glibc's mallopt parameters (malloc.h)
WORKER_MMAP_THRESHOLD = 32 << 20                # bytes: the largest glibc accepts
WORKER_TRIM_THRESHOLD = 256 << 20               # bytes of free heap a worker keeps


def _die_with_parent(parent_pid):
    """End this worker when the replaying process `parent_pid` (its parent) dies, so that a
    replay killed outright (SIGKILL) leaves no workers behind. Linux: the kernel sends SIGKILL
    (prctl PR_SET_PDEATHSIG); exit at once if the parent is gone already. Elsewhere (macOS) a
    daemon thread exits the worker within WATCH_PERIOD_S once it is re-parented; on Windows,
    where the parent id does not change, nothing is done."""
    if sys.platform.startswith('linux'):
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0:
            if os.getppid() != parent_pid:      # it died before the prctl took effect
                os._exit(1)
            return

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(WATCH_PERIOD_S)
        os._exit(1)
    if os.name == 'posix':
        threading.Thread(target=watch, daemon=True, name='parent_watch').start()


def _keep_freed_memory():
    """glibc: this worker's large blocks (a chunk's evaluation buffer and serialized messages,
    ~10 MB each) come from its heap and stay there once freed, instead of being mapped afresh
    from the kernel for every chunk: each fresh page cost a page fault and its zeroing (with
    `--out` ~1.5 faults a sample, 30,000 against 5,000 for 20,000 samples in one process;
    the workers' CPU time 5-10 % lower in alternating runs). Elsewhere (no mallopt) nothing
    changes."""
    if not sys.platform.startswith('linux'):
        return
    libc = ctypes.CDLL(None)
    if hasattr(libc, 'mallopt'):
        libc.mallopt(M_MMAP_THRESHOLD, WORKER_MMAP_THRESHOLD)
        libc.mallopt(M_TRIM_THRESHOLD, WORKER_TRIM_THRESHOLD)


def _init_worker(arm, source_args, parent_pid, handover=None):
    _die_with_parent(parent_pid)
    _keep_freed_memory()
    _WORKER['arm'], _WORKER['source'], _WORKER['handover'] = arm, source_args, handover


@contextmanager
def _sigint_held():
    """SIGINT blocked in this thread while the block runs: processes started meanwhile (the
    pool's workers, the fork server) inherit it blocked and never see a Ctrl-C, which goes to
    the whole process group: stopping is the parent's job (it cancels the pending work and
    removes the partial outputs), and a worker interrupted in an import printed tracebacks. A
    SIGINT that came meanwhile reaches this process when the block ends."""
    if not hasattr(signal, 'pthread_sigmask'):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _decode(raws, source_args=None):
    joint_names, locked, path, cdr = source_args or _WORKER['source']
    return decode_raw(raws, joint_names, locked, path, cdr)


def _produce(chunk, products, arm=None, slot=None):
    result = produce(arm or _WORKER['arm'], chunk, products)
    return result if slot is None else _WORKER['handover'].place(slot, result)


class Stages:
    """Runs a stage's function on items in order: in this process for one worker, else in a
    process pool (`fork` where it is safe: not from a process that may run DDS threads, i.e.
    rclpy is loaded; else `spawn`) with at most `window` (default 2 x workers) items in flight
    per stage. The workers are this process's children and die with it (`_die_with_parent`).
    Not `forkserver`: its workers are the fork server's children, and the fork server waits for
    them, so after a SIGKILL of this process both lived on (the issue's 4 orphans). With
    `handover` and forked workers, the produced messages' bytes come back through shared
    buffers (`handover.Handover`, one per item in flight), not the pipe. Use as a context
    manager."""

    def __init__(self, arm, source_args, workers, window=None, handover=False):
        self.arm, self.source_args = arm, source_args
        self.pool = None
        self.handover = None
        self.window = window or 2 * workers
        if workers > 1:
            methods = multiprocessing.get_all_start_methods()
            method = 'fork' if 'fork' in methods and 'rclpy' not in sys.modules else 'spawn'
            if handover and method == 'fork':   # mapped before the workers fork
                self.handover = Handover(self.window)
            self.pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context(method),
                                            initializer=_init_worker,
                                            initargs=(arm, source_args, os.getpid(),
                                                      self.handover))
            with _sigint_held():
                self.pool.submit(int)       # starts the workers now (forked: all of them)

    def decode(self, raw_chunks):
        if self.pool is None:
            return (_decode(raws, self.source_args) for raws in raw_chunks)
        return self._ordered(_decode, ((raws,) for raws in raw_chunks))

    def produce(self, chunks, products):
        if self.pool is None:
            return (_produce(chunk, products, self.arm) for chunk in chunks)
        if products.threads is None:        # each worker is one of the cores already
            products = replace(products, threads=1)
        handover = self.handover
        if handover is None or not products.messages:
            return self._ordered(_produce, ((chunk, products) for chunk in chunks))
        return self._received(self._ordered(
            _produce, ((chunk, products, None, handover.take()) for chunk in chunks)))

    def _received(self, results):
        """`results` with their messages read from the shared buffers; a buffer is given back
        when the next result is asked for (the caller has used the last one's bytes: they are
        views of the buffer), before the next item is submitted and takes it."""
        assert self.handover is not None
        for result in results:
            slot = result.slot
            yield self.handover.receive(result)
            self.handover.give(slot)

    def _ordered(self, func, argument_tuples):
        assert self.pool is not None
        pending: deque = deque()
        for arguments in argument_tuples:
            with _sigint_held():            # a submit may start the workers
                pending.append(self.pool.submit(func, *arguments))
            if len(pending) >= self.window:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


def results(source, arm, products, workers, sequencer=None, started=None):
    """ChunkResults of every JointState of `source` (a JointStateSource) for `arm`, in order.
    `sequencer` (a samples.Sequencer, made here when None) ends with the rejection counts.
    `started()`, if given, is called once the workers exist: this process may start threads
    from then on (a fork from a process running threads may deadlock the child)."""
    sequencer = sequencer or Sequencer(arm.dof, arm.locked)
    source_args = (arm.joint_state_names, arm.locked, source.path, source.cdr)
    with Stages(arm, source_args, workers, handover=products.messages) as stages:
        if started is not None:
            started()
        decoded = source.complete(stages.decode(source.raw_chunks()))
        chunks = (sequencer(part) for part in decoded)
        if products.messages and workers > 1:
            chunks = (piece for chunk in chunks for piece in pieces(chunk, MESSAGE_TASK))
        yield from stages.produce(chunks, products)


# Samples per produce task when the node's messages are made in worker processes: the bytes of
# a task's messages (~6.6 KB a sample) fill a fresh shared buffer and a worker's heap, and
# memory touched the first time costs ~4 us a page on this VM (~20 ms for a whole MCAP chunk's
# 19 MB); tasks of 1,024 samples touch a third of that, the first result comes sooner and the
# two workers end together: replay --out 15 % faster (bench/README.md).
MESSAGE_TASK = 1024


def pieces(chunk, size):
    """`chunk` (a SampleChunk) as consecutive SampleChunks of at most `size` samples
    (`SampleChunk.part`)."""
    if len(chunk) <= size:
        yield chunk
        return
    for start in range(0, len(chunk), size):
        yield chunk.part(start, start + size)
