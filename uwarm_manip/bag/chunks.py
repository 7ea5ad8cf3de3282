"""One chunk of samples -> the model's results, computed in a worker process or in-process:
the per-sample measure columns (for the CSV, the plot and `check`), the CSV text, and the live
node's messages, serialized.

Column names are the node's diagnostics keys ('kinematic/measure', 'water/scaled/measure',
'water/scaled/min_acceleration', 'water/scaled/saturated', ...), so a CSV column, a diagnostics
value and a topic name (`/manipulability_monitor/<key>`) all say the same thing.
"""
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from ..model.evaluation import evaluate
from ..model.outputs import FLAG, KEYS, SCALARS, scalar_columns
from .source import folded_arm

CSV_FLOAT = '%.12g'       # 12 significant digits: far below the model's own accuracy


def measure_names():
    """The measure columns in CSV order (the keys of `uwarm_manip.model.outputs`)."""
    return list(KEYS)


def measure_columns(evaluation):
    """key -> (N,) array for a batch `Evaluation`, every scalar of `uwarm_manip.model.outputs`."""
    return scalar_columns(evaluation)


def csv_header(joint_names):
    return (['stamp'] + [f'q/{name}' for name in joint_names]
            + [f'qd/{name}' for name in joint_names] + measure_names())


def stamp_text(stamp_ns):
    """Integer nanoseconds -> exact decimal seconds text ('1700000000.012345678')."""
    return [f'{s // 1_000_000_000}.{s % 1_000_000_000:09d}' for s in stamp_ns.tolist()]


def csv_rows(stamp_ns, q, qd, columns):
    """CSV text (no header) of one chunk: stamp, q, qd, every measure; flags 0/1, an undefined
    optional value (NaN) as an empty cell."""
    values = np.column_stack([q, qd] + [np.asarray(columns[s.key], dtype=float)
                                        for s in SCALARS])
    kinds = [CSV_FLOAT] * (2 * q.shape[1]) + ['%d' if s.kind == FLAG else CSV_FLOAT
                                               for s in SCALARS]
    line = '%s,' + ','.join(kinds) + '\n'
    text = ''.join(line % ((stamp,) + tuple(row))
                   for stamp, row in zip(stamp_text(stamp_ns), values.tolist()))
    return text.replace(',nan', ',')      # inputs are finite: only optional values are NaN


@dataclass
class ChunkJob:
    """What to compute for one SampleChunk: csv text, node messages (with markers on samples
    whose bag-wide index is a multiple of `every`), for the water `current` (None: the arm
    file's) and the node output `config` (an OutputConfig; needed for messages)."""
    chunk: object
    csv: bool = False
    messages: bool = False
    every: int = 1
    current: Optional[Tuple[float, float, float]] = None
    config: object = None


@dataclass
class RawJob:
    """Serialized JointStates to decode, then evaluate like a ChunkJob with `csv` and
    `current` (no node messages: those need running sample indices)."""
    raws: list
    joint_names: tuple
    path: str
    cdr: bool = True
    csv: bool = False
    current: Optional[Tuple[float, float, float]] = None


@dataclass
class ChunkResult:
    """stamp_ns (N,), columns (measure_columns), csv_text or None, and messages as
    (topic, stamp_ns, serialized CDR bytes) in publication order. From a RawJob: `decoded`
    is the decoded SampleChunk (rejections included), and `pending` is True when some
    messages had no velocities: then nothing is evaluated yet, because the node's velocity
    estimate needs every earlier sample (the caller fills them in order and evaluates)."""
    first_index: int
    stamp_ns: np.ndarray
    columns: dict
    csv_text: Optional[str]
    messages: List[Tuple[str, int, bytes]]
    decoded: object = None
    pending: bool = False


_WORKER_ARM = {}


def init_worker(arm):
    """Process-pool initializer: keep the arm (and its compiled model) in the worker."""
    _WORKER_ARM['arm'] = arm


def run_worker_job(job):
    return run_job(_WORKER_ARM['arm'], job)


def run_raw_job(arm, job):
    """Decode a RawJob's messages; evaluate them unless velocities must be estimated."""
    from .source import decode_raw_chunk
    chunk = decode_raw_chunk(job.raws, job.joint_names, job.path, job.cdr)
    if not chunk.qd_from_message.all():
        return ChunkResult(0, chunk.stamp_ns, None, None, [], decoded=chunk, pending=True)
    result = run_job(arm, ChunkJob(chunk, csv=job.csv, current=job.current))
    result.decoded = chunk
    return result


def run_worker_raw_job(job):
    return run_raw_job(_WORKER_ARM['arm'], job)


def run_job(arm, job):
    """Evaluate one chunk in one batch per stretch of equal locked-joint values (one batch for
    an arm without locked joints) and produce what `job` asks for."""
    chunk = job.chunk
    parts = []
    for start, stop, values in chunk.runs():
        part = slice(start, stop)
        evaluation = evaluate(folded_arm(arm, values), chunk.q[part], chunk.qd[part],
                              current=job.current)
        parts.append((evaluation, measure_columns(evaluation), start))
    columns = (parts[0][1] if len(parts) == 1 else
               {name: np.concatenate([p[1][name] for p in parts]) for name in parts[0][1]})
    text = csv_rows(chunk.stamp_ns, chunk.q, chunk.qd, columns) if job.csv else None
    messages = ([m for evaluation, _, start in parts
                 for m in node_messages(evaluation, chunk, job, start)] if job.messages else [])
    return ChunkResult(chunk.first_index, chunk.stamp_ns, columns, text, messages)


def node_messages(evaluation, chunk, job, offset=0):
    """The live node's messages for every sample of the chunk, serialized with rclpy."""
    from builtin_interfaces.msg import Time
    from rclpy.serialization import serialize_message

    from ..ros.messages import MonitorStatus, build_messages
    out = []
    for k in range(evaluation.q.shape[0]):
        row = offset + k
        stamp_ns = int(chunk.stamp_ns[row])
        index = chunk.first_index + row
        stamp = Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)
        status = MonitorStatus(
            received=index + 1, rejected=chunk.rejections, last_rejection=chunk.last_rejection,
            velocity_source='message' if chunk.qd_from_message[row] else 'finite_difference')
        for topic, msg in build_messages(evaluation.sample(k), stamp, job.config, status,
                                         markers=index % job.every == 0):
            out.append((topic, stamp_ns, serialize_message(msg)))
    return out
