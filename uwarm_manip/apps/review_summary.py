"""The summary of a review: one row per bag, its columns, the statistics behind them, and the
files `summary.csv` / `summary.parquet`.

Time-weighted figures hold each sample until the next one (zero-order hold over header stamps;
a step backwards in time counts 0; the last sample 0 s): seconds saturated per medium (the
`<medium>/scaled/saturated` flag), seconds below each threshold (value < threshold; an
undefined value is not below). The worst moment is the sample with the smallest value of the
first threshold's key (the first of equal ones), with its stamp and joint positions. Minimum
and median of every non-flag key of `uwarm_manip.model.outputs` ignore undefined values.

Columns (in order): path, name, status ('ok' | 'error'), error (its one line), duplicate_of
(the bag with the same inputs whose results these are), start, end (first / last header stamp),
duration (s), samples, rejected (messages the node would reject), seconds_saturated/<medium>,
seconds_below/<key><VALUE, worst/key, worst/value, worst/stamp, worst/q/<joint>,
min/<key>, median/<key>, content_hash, inputs_hash, size (bytes), mtime_ns (the bag's files).
In the CSV a stamp is exact decimal seconds (as in `replay --csv`), a missing value an empty
cell; in Parquet a stamp is timestamp[ns], a missing value null.
"""
import csv
import math
from pathlib import Path

import numpy as np

from ..bag.pipeline import CSV_FLOAT, stamp_text
from ..model.evaluation import MEDIA
from ..model.outputs import BY_KEY, FLAG, SCALARS
from .errors import UsageError

TEXT, INT, FLOAT, STAMP = 'text', 'int', 'float', 'stamp'
MEASURE_KEYS = tuple(s.key for s in SCALARS if s.kind != FLAG)
SATURATED = {medium: BY_KEY[f'{medium}/scaled/saturated'].key for medium in MEDIA}
DEFAULT_THRESHOLDS = (('water/capability/guaranteed_acceleration', 0.0),)


def key_text(key):
    """A `model.outputs` key in words, and its unit: ('guaranteed acceleration in water',
    'm/s²')."""
    scalar = BY_KEY.get(key)
    if scalar is None:
        return key, ''
    parts = [p for p in key.split('/')[1:] if p not in ('capability', 'measure')]
    if key.endswith('/measure'):
        parts.append('measure')
    medium = f' in {scalar.medium}' if scalar.medium else ''
    return ' '.join(parts).replace('_', ' ') + medium, scalar.unit.replace('^2', '²')


def parse_thresholds(texts):
    """--threshold KEY=VALUE options -> ((key, value), ...); DEFAULT_THRESHOLDS when none."""
    out: list[tuple[str, float]] = []
    for text in texts or ():
        key, sep, value = text.partition('=')
        if not sep:
            raise UsageError(f'--threshold {text}: expected KEY=VALUE, e.g. '
                             f'{DEFAULT_THRESHOLDS[0][0]}=0.5')
        if key not in BY_KEY or BY_KEY[key].kind == FLAG:
            raise UsageError(f'--threshold {text}: {key!r} is not a measure; one of '
                             f'{", ".join(MEASURE_KEYS)}')
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not math.isfinite(number):
            raise UsageError(f'--threshold {text}: {value!r} is not a finite number')
        if any(k == key and v == number for k, v in out):
            continue
        out.append((key, number))
    return tuple(out) or DEFAULT_THRESHOLDS


def below_column(key, value):
    return f'seconds_below/{key}<{value!r}'


# The recorded plans of a bag (review --plan-topic): how many, how many not feasible in water
# (or refused), and those, one line each.
PLAN_COLUMNS = (('plans', INT), ('infeasible_plans', INT), ('infeasible_plan_list', TEXT))


def plan_fields(outcomes):
    """The PLAN_COLUMNS of a bag's row from its bag.plans.PlanOutcome list."""
    bad = [o for o in outcomes if o.infeasible]
    return {'plans': len(outcomes), 'infeasible_plans': len(bad),
            'infeasible_plan_list': '\n'.join(o.line() for o in bad)}


def summary_columns(joint_names, thresholds, plans=False):
    """[(name, kind)] of the summary of an arm with `joint_names` and `thresholds` (with
    `plans`: the PLAN_COLUMNS too)."""
    columns = [('path', TEXT), ('name', TEXT), ('status', TEXT), ('error', TEXT),
               ('duplicate_of', TEXT), ('start', STAMP), ('end', STAMP), ('duration', FLOAT),
               ('samples', INT), ('rejected', INT)]
    columns += [(f'seconds_saturated/{m}', FLOAT) for m in MEDIA]
    columns += [(below_column(k, v), FLOAT) for k, v in thresholds]
    columns += [('worst/key', TEXT), ('worst/value', FLOAT), ('worst/stamp', STAMP)]
    columns += [(f'worst/q/{name}', FLOAT) for name in joint_names]
    columns += [(f'{stat}/{key}', FLOAT) for stat in ('min', 'median') for key in MEASURE_KEYS]
    columns += [('content_hash', TEXT), ('inputs_hash', TEXT), ('size', INT), ('mtime_ns', INT)]
    if plans:
        columns += list(PLAN_COLUMNS)
    return columns


class BagStatistics:
    """The streamed part of a bag's row: `add` the samples in order, stretch by stretch."""

    def __init__(self, thresholds):
        self.thresholds = tuple(thresholds)
        self.worst_key = self.thresholds[0][0]
        self.samples = 0
        self.start: int | None = None          # stamps (ns) of the first and last sample
        self.end: int | None = None
        self.seconds = np.zeros(len(MEDIA) + len(self.thresholds))   # saturated, below
        self.worst = None           # (value, stamp_ns, q)
        self._held = None           # (stamp_ns, states) of the last sample, not yet weighted

    def add(self, stamp_ns, q, columns):
        """stamp_ns (N,) int64, q (N, n), columns key -> (N,) of one stretch of samples."""
        if not len(stamp_ns):
            return
        stamp_ns = np.asarray(stamp_ns, dtype=np.int64)
        states = np.column_stack([np.asarray(columns[SATURATED[m]]) != 0 for m in MEDIA]
                                 + [np.asarray(columns[k], dtype=float) < v
                                    for k, v in self.thresholds])
        if self._held is not None:
            stamp_ns = np.concatenate([[self._held[0]], stamp_ns])
            states = np.vstack([self._held[1], states])
        weights = np.clip(np.diff(stamp_ns), 0, None) / 1e9
        self.seconds += weights @ states[:-1]
        self._held = (int(stamp_ns[-1]), states[-1])
        if self.start is None:
            self.start = int(stamp_ns[0])
        self.end = int(stamp_ns[-1])
        values = np.asarray(columns[self.worst_key], dtype=float)
        if np.isfinite(values).any():
            k = int(np.nanargmin(values))
            if self.worst is None or values[k] < self.worst[0]:
                offset = len(stamp_ns) - len(values)        # the held sample leads
                self.worst = (float(values[k]), int(stamp_ns[offset + k]), q[k].tolist())
        self.samples += len(values)

    def worst_mark(self):
        """(stamp s, text) of the worst moment for a plot, None without one."""
        if self.worst is None:
            return None
        words, unit = key_text(self.worst_key)
        return self.worst[1] / 1e9, f'worst {words}: {self.worst[0]:.4g} {unit}'

    def fields(self, joint_names):
        """The row's streamed columns."""
        span = (self.end - self.start) / 1e9 if self.start is not None and self.end is not None \
            else None
        row = {'start': self.start, 'end': self.end, 'samples': self.samples,
               'duration': span if self.samples else None,
               'worst/key': self.worst_key}
        for k, medium in enumerate(MEDIA):
            row[f'seconds_saturated/{medium}'] = float(self.seconds[k])
        for k, (key, value) in enumerate(self.thresholds):
            row[below_column(key, value)] = float(self.seconds[len(MEDIA) + k])
        if self.worst is not None:
            row['worst/value'], row['worst/stamp'] = self.worst[0], self.worst[1]
            row.update({f'worst/q/{n}': v for n, v in zip(joint_names, self.worst[2])})
        return row


def column_statistics(parquet_path):
    """{min/<key>: .., median/<key>: ..} of a bag's per-sample Parquet file, read one column at
    a time (memory: one column of the bag)."""
    import pyarrow.parquet as pq
    out = {}
    for key in MEASURE_KEYS:
        column = pq.read_table(parquet_path, columns=[key]).column(0)
        values = column.to_numpy(zero_copy_only=False).astype(float)
        values = values[np.isfinite(values)]
        out[f'min/{key}'] = float(values.min()) if len(values) else None
        out[f'median/{key}'] = float(np.median(values)) if len(values) else None
    return out


def _missing(value):
    return value is None or (isinstance(value, float) and math.isnan(value))


def _csv_cell(value, kind):
    if _missing(value):
        return ''
    if kind == STAMP:
        return stamp_text(np.array([value], dtype=np.int64))[0]
    if kind == FLOAT:
        return CSV_FLOAT % value
    return str(value)


def write_summary_csv(path, rows, columns):
    with Path(path).open('w', newline='') as stream:
        writer = csv.writer(stream, lineterminator='\n')
        writer.writerow([name for name, _ in columns])
        for row in rows:
            writer.writerow([_csv_cell(row.get(name), kind) for name, kind in columns])


ARROW_TYPES = {TEXT: 'string', INT: 'int64', FLOAT: 'float64', STAMP: 'timestamp[ns]'}


def write_summary_parquet(path, rows, columns):
    import pyarrow as pa
    import pyarrow.parquet as pq
    arrays = []
    for name, kind in columns:
        values = [None if _missing(row.get(name)) else row.get(name) for row in rows]
        if kind == STAMP:
            arrays.append(pa.array(values, type=pa.int64()).cast(pa.timestamp('ns')))
        else:
            arrays.append(pa.array(values, type=ARROW_TYPES[kind]))
    pq.write_table(pa.Table.from_arrays(arrays, names=[name for name, _ in columns]), path)


def read_summary_parquet(path):
    """Rows of an earlier summary.parquet (stamps as int ns); none when absent or unreadable."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException):
        return []
    for k, field in enumerate(table.schema):
        if pa.types.is_timestamp(field.type):
            table = table.set_column(k, field.name, table.column(k).cast(pa.int64()))
    return table.to_pylist()
