"""The work of a review, as the tasks a Dask worker runs. Per bag:

1. `plan_bag`: its digests (`review_inputs`) and, unless its inputs are those of an earlier run
   whose outputs are still there, its time ranges (the bag opened and checked: topic, type,
   joints);
2. `review_range` for each range: the range's samples exactly as the whole bag gives them
   (`bag.ranges`), evaluated by the one replay pipeline (`bag.pipeline.produce`, one thread),
   written as one part (an Arrow IPC file, `review_table`) into a scratch folder; what it
   returns is small (a `Part`);
3. `finish_bag`: the parts, in order, into `<out_dir>/<name>.parquet` (one row group each) and
   `<name>.png` (the measures over time, `bag.plot`), both appearing only when complete
   (`files.atomic`) and both recording what produced them (`PRODUCED_BY`: the bag's content
   hash and the inputs hash), and the bag's summary row (`review_summary`).
Memory per task: one range (or one column of the bag for the medians). A bag that cannot be
reviewed is a result, not an exception: each task returns `Failed` with the one-line BagError
(and `finish_bag` the first of its parts'), so a bad bag is no error on the cluster.
"""
import functools
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..bag.errors import BagContentError, BagError, BagReadError
from ..bag.pipeline import Products, produce
from ..bag.plans import check_recorded_plans
from ..bag.plot import SeriesKeeper, write_plot
from ..bag.ranges import RangeSequence, time_ranges
from ..bag.samples import Rejections
from ..bag.source import JointStateSource, nothing_usable, short_read
from ..bag.vehicle import VehicleStates, VehicleTopics, vehicle_source
from ..description.arm import Arm
from ..files.atomic import AtomicOutputs
from ..model.errors import ModelError
from ..model.outputs import KEYS
from .review_inputs import bag_stat, content_hash, inputs_hash
from .review_summary import BagStatistics, column_statistics, plan_fields
from .review_table import part_writer, read_part, sample_schema, sample_table, table_writer

# Points per curve of a dive's plot: the report shows it ~1100 pixels wide; 20,000 points per
# curve (`replay --plot`'s default) took 4.5 s to draw on busy curves here, 4,000 about 1 s.
# Saturated stretches are kept exactly whatever the decimation.
PLOT_POINTS = 4000


# The key under which each per-bag output (Parquet schema metadata, PNG text chunk) records
# what produced it: the bag's content hash and the run's inputs hash (`produced_by`).
PRODUCED_BY = 'uwarm_manip.review'


def produced_by(content_hash, inputs_hash):
    """The text a bag's outputs carry: its content hash and inputs hash (JSON)."""
    return json.dumps({'content_hash': content_hash, 'inputs_hash': inputs_hash},
                      sort_keys=True)


def outputs_produced_by(base):
    """What produced the outputs `base`.parquet and `base`.png (the `produced_by` text of
    each), None for a file that is missing, unreadable or carries none."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    from PIL import Image, UnidentifiedImageError
    try:
        table = (pq.read_schema(base + '.parquet').metadata or {}).get(PRODUCED_BY.encode())
    except (OSError, pa.ArrowException):
        table = None
    try:
        with Image.open(base + '.png') as image:
            plot = image.text.get(PRODUCED_BY) if hasattr(image, 'text') else None
    except (OSError, UnidentifiedImageError, ValueError):
        plot = None
    return (table.decode() if table is not None else None), plot


@dataclass(frozen=True)
class Settings:
    """What every task of a run shares (sent to each worker once): the arm and its digest, the
    JointState topic, the water current (m/s, base frame; None: the arm file's), the
    thresholds, about how many messages one range task takes, the decode/evaluate chunk, the
    output folder (seen by every worker at this path), the vehicle topics (a
    bag.vehicle.VehicleTopics; None: a still base)."""
    arm: Arm
    arm_hash: str
    topic: str
    current: tuple[float, float, float] | None
    thresholds: tuple
    messages_per_range: int
    chunk_size: int
    out_dir: str
    vehicle: VehicleTopics | None = None
    plan_topic: str | None = None     # JointTrajectory plans checked beside the run


@dataclass(frozen=True)
class Known:
    """A bag's row of an earlier run whose outputs still exist."""
    size: int
    mtime_ns: int
    content_hash: str
    inputs_hash: str


@dataclass(frozen=True)
class Plan:
    """One bag to review: `unchanged` when its inputs are those of the earlier run (then no
    ranges), else its message count and log-time ranges."""
    index: int
    path: str
    name: str
    content_hash: str
    inputs_hash: str
    size: int
    mtime_ns: int
    unchanged: bool = False
    messages: int = 0
    ranges: tuple = ()


@dataclass(frozen=True)
class Part:
    """One evaluated range: its part file (`review_table.part_writer`), samples, rejected
    messages, messages read."""
    file: str
    samples: int
    rejections: Rejections
    messages: int


@dataclass(frozen=True)
class Failed:
    """A bag that cannot be reviewed: its one-line error."""
    error: str


def _failure_returned(func):
    @functools.wraps(func)
    def run(*args):
        try:
            return func(*args)
        except BagError as exc:
            return Failed(str(exc).splitlines()[0])
    return run


@_failure_returned
def plan_bag(index, path, name, settings, known=None):
    """The Plan of one bag (`known`: its Known of an earlier run, or None). A bag whose files
    have the size and modification time of `known` keeps its content hash (as make and rsync
    decide); any other is hashed again."""
    try:
        size, mtime_ns = bag_stat(path)
        if known is not None and (known.size, known.mtime_ns) == (size, mtime_ns):
            content = known.content_hash
        else:
            content = content_hash(path)
    except OSError as exc:
        raise BagReadError(f'{path}: {exc.strerror or exc}') from None
    inputs = inputs_hash(content, settings.arm_hash, settings.topic, settings.current,
                         settings.thresholds, settings.vehicle,
                         settings.plan_topic)
    plan = Plan(index, path, name, content, inputs, size, mtime_ns)
    if known is not None and known.inputs_hash == inputs:
        return replace(plan, unchanged=True)
    with JointStateSource(path, settings.topic, settings.arm.joint_state_names,
                          settings.chunk_size) as source:
        # the vehicle's filters run across the whole bag: with vehicle topics, one range
        ranges = ((None, None),) if settings.vehicle else tuple(
            time_ranges(source, settings.messages_per_range))
        return replace(plan, messages=source.message_count, ranges=ranges)


@_failure_returned
def review_range(plan, k, settings, parts_dir):
    """Range `k` of `plan` evaluated and written to `parts_dir` chunk by chunk (memory: one
    chunk); a Part."""
    arm = settings.arm
    schema = sample_schema(arm)
    products = Products(current=settings.current, threads=1)
    start, stop = plan.ranges[k]
    path = str(Path(parts_dir, f'{k:06d}.arrow'))
    samples = 0
    with JointStateSource(plan.path, settings.topic, arm.joint_state_names,
                          settings.chunk_size) as source, \
            part_writer(path, schema) as writer, \
            vehicle_source(plan.path, settings.vehicle) as motion:
        states = VehicleStates(motion, arm, settings.vehicle) if motion else None
        sequence = RangeSequence(source, arm, start, stop, states)
        try:
            for chunk in sequence.chunks():
                result = produce(arm, chunk, products)
                writer.write_table(sample_table(schema, chunk.stamp_ns, chunk.q, chunk.qd,
                                                result.columns))
                samples += len(chunk)
        except ModelError as exc:
            raise BagContentError(f'{plan.path}: {exc}') from None
    rejections = sequence.sequencer.rejections
    return Part(path, samples, rejections, samples + rejections.total)


def _arrays(table, joint_names):
    """(stamp_ns, q, columns) of a per-sample table."""
    import pyarrow as pa
    stamp_ns = table.column('stamp').cast(pa.int64()).to_numpy()
    q = np.column_stack([table.column(f'q/{name}').to_numpy() for name in joint_names])
    columns = {key: table.column(key).to_numpy(zero_copy_only=False) for key in KEYS}
    return stamp_ns, q, columns


@_failure_returned
def finish_bag(plan, parts, settings):
    """The parts of `plan` into its Parquet file and plot; returns its summary row (a dict)."""
    failed = [part for part in parts if isinstance(part, Failed)]
    if failed:
        return failed[0]
    arm = settings.arm
    rejections = Rejections()
    for part in parts:
        rejections.merge(part.rejections)
    read = sum(part.messages for part in parts)
    if read != plan.messages:
        raise short_read(plan.path, settings.topic, plan.messages, read)
    if not sum(part.samples for part in parts):
        raise nothing_usable(plan.path, settings.topic, rejections)
    statistics, keeper = BagStatistics(settings.thresholds), SeriesKeeper(PLOT_POINTS)
    base = str(Path(settings.out_dir, plan.name))
    stamp = produced_by(plan.content_hash, plan.inputs_hash)
    with AtomicOutputs() as outputs:
        table_path = outputs.add(base + '.parquet')
        schema = sample_schema(arm).with_metadata({PRODUCED_BY: stamp})
        with table_writer(table_path, schema) as writer:
            for part in parts:
                table = read_part(part.file)
                writer.write_table(table)
                stamp_ns, q, columns = _arrays(table, arm.joint_names)
                statistics.add(stamp_ns, q, columns)
                keeper.add(stamp_ns, columns)
        row = column_statistics(table_path)
        write_plot(keeper, outputs.add(base + '.png'), f'{arm.name}: {plan.name}',
                   {PRODUCED_BY: stamp}, statistics.worst_mark())
    row.update(statistics.fields(arm.joint_names))
    if settings.plan_topic:
        row.update(plan_fields(check_recorded_plans(plan.path, settings.plan_topic, arm,
                                                    settings.current, missing_ok=True)))
    row.update(path=plan.path, name=plan.name, status='ok', rejected=rejections.total,
               content_hash=plan.content_hash, inputs_hash=plan.inputs_hash, size=plan.size,
               mtime_ns=plan.mtime_ns)
    return row
