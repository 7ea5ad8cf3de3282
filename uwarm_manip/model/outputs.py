"""The one table of outputs, as the compiled core declares it (core/include/uwarm_manip/
outputs.hpp, exported by the bindings as `_core.SCHEMA`); nothing here names an output.

- `FIELDS`: every field of an evaluation's buffer (name 'water/scaled/semi_axes', shape in n
  joints and m task rows, kind, unit, description), what `Evaluation`'s views are made of.
- `REPORTS`: the values the adapters report, each under one `key` that is at once its CSV /
  Parquet column (`column`), its diagnostics key (`diagnostics`) and, with `topic`, the name of
  its std_msgs/Float64 topic under the node's private namespace (`~/water/scaled/measure`).
  `index` is the entry of its field's flattened values (-1 the last; None: the whole field, a
  vector diagnostics value).
- `SCALARS`: the one-number reports (the CSV columns, what `check` compares), read from an
  Evaluation's buffer in one indexing operation (`scalar_values`).

Kinds: 'number'; 'flag' (0 or 1, e.g. saturation); 'optional' (NaN where undefined or absent:
an empty CSV cell, a JSON null, no Float64 message).
"""
import json
import re
from collections.abc import Callable, Collection, Iterable, Mapping
from dataclasses import dataclass
from typing import Final, Literal, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

from . import _core

Kind = Literal['number', 'flag', 'optional']
Part = Literal['state', 'kinematics', 'medium', 'ellipsoid', 'capability']
Rows = Literal['linear', 'angular']
# A model's field table: buffer field name -> (offset, shape) (CompiledModel.fields).
FieldTable = Mapping[str, tuple[int, tuple[int, ...]]]
# A diagnostics value: a flag, an undefined optional one (None), a number or a vector.
DiagnosticValue = bool | float | None | NDArray[np.float64]

NUMBER: Final = 'number'
FLAG: Final = 'flag'
OPTIONAL: Final = 'optional'
SCHEMA: Final = _core.SCHEMA
MEDIA: tuple[str, ...] = tuple(SCHEMA['media'])
ELLIPSOIDS: tuple[str, ...] = tuple(SCHEMA['ellipsoids'])
CAPABILITY: Final = 'capability'
GROUPS = ELLIPSOIDS + (CAPABILITY,)


@dataclass(frozen=True)
class Field:
    """One field of an evaluation's buffer. part: 'state', 'kinematics', 'medium', 'ellipsoid'
    or 'capability'; medium, ellipsoid: which (None: none); shape: extents 'n', 'm' or counts;
    alias: its values are another field's (the shifted ellipsoid's shape, the capability's
    centre)."""
    name: str
    part: Part
    medium: str | None
    ellipsoid: str | None
    shape: tuple[str | int, ...]
    kind: Kind
    unit: str
    alias: bool
    description: str

    @property
    def attribute(self) -> str:
        """Its attribute on the Evaluation view of its part ('semi_axes')."""
        return self.name.rsplit('/', 1)[-1]


@dataclass(frozen=True)
class Scalar:
    """One reported value. field / index: where it sits in an Evaluation (the buffer field and
    the index into its flattened values; -1 = the last; None = all of them); medium: 'water',
    'air' or None; group: the ellipsoid kind or 'capability' its field belongs to (what the
    node's `ellipsoids` parameter selects), or None; topic: published as std_msgs/Float64;
    column: a CSV / Parquet column; diagnostics: a diagnostics key; rows: 'linear' | 'angular'
    when the value exists only for task spaces with such rows (docs/model.md section 8), else
    None."""
    key: str
    field: str
    index: int | None
    unit: str
    description: str
    kind: Kind = NUMBER
    medium: str | None = None
    group: str | None = None
    topic: bool = True
    column: bool = True
    diagnostics: bool = True
    rows: Rows | None = None


class EvaluationBuffer(Protocol):
    """What the scalars are read from: an `Evaluation` (its read-only (size,) or (N, size)
    buffer and its model's field table)."""

    @property
    def values(self) -> NDArray[np.float64]: ...

    @property
    def fields(self) -> FieldTable: ...


FIELDS: tuple[Field, ...] = tuple(Field(**f) for f in SCHEMA['fields'])
FIELD = {f.name: f for f in FIELDS}
REPORTS: tuple[Scalar, ...] = tuple(
    Scalar(r['key'], r['field'], r['element'], r['unit'], r['description'], r['kind'],
           r['medium'], r['group'], r['topic'], r['column'], r['diagnostics'], r['rows'])
    for r in SCHEMA['reports'])
SCALARS: tuple[Scalar, ...] = tuple(r for r in REPORTS if r.index is not None and r.column)
KEYS = tuple(s.key for s in SCALARS)
BY_KEY = {s.key: s for s in SCALARS}
DIAGNOSTICS: tuple[Scalar, ...] = tuple(r for r in REPORTS if r.diagnostics)


def diagnostics_key(field: str) -> str:
    """The diagnostics key of the whole of buffer field `field` ('current' -> 'water_current')."""
    for report in DIAGNOSTICS:
        if report.field == field and report.index is None:
            return report.key
    raise KeyError(f'no diagnostics value of field {field!r}')


def part_fields(part: Part, medium: str | None = None,
                ellipsoid: str | None = None) -> tuple[Field, ...]:
    """The fields of one part ('state', 'kinematics', 'medium', 'ellipsoid', 'capability'), of
    `medium` and `ellipsoid` (default: the first of them), in table order."""
    medium = medium or (MEDIA[0] if part in ('medium', 'ellipsoid', CAPABILITY) else None)
    ellipsoid = ellipsoid or (ELLIPSOIDS[0] if part == 'ellipsoid' else None)
    return tuple(f for f in FIELDS
                 if f.part == part and f.medium == medium and f.ellipsoid == ellipsoid)


def selected(media: Collection[str] = MEDIA, groups: Collection[str] = GROUPS,
             topics_only: bool = False,
             task_space: Iterable[str] | None = None) -> tuple[Scalar, ...]:
    """The scalars of the chosen media and groups (kinematic/measure always), in table order;
    with `task_space`, only those it can define (`Scalar.rows`)."""
    kinds = None if task_space is None else {'angular' if axis.startswith('r') else 'linear'
                                             for axis in task_space}
    return tuple(s for s in SCALARS
                 if (s.medium is None or s.medium in media)
                 and (s.group is None or s.group in groups)
                 and (s.topic or not topics_only)
                 and (kinds is None or s.rows is None or s.rows in kinds))


def scalar_values(evaluation: EvaluationBuffer,
                  scalars: tuple[Scalar, ...] = SCALARS) -> NDArray[np.float64]:
    """(len(scalars),) or (N, len(scalars)) float array of the scalars of a single or batch
    Evaluation (flags 0.0/1.0, NaN where an optional one is undefined)."""
    return evaluation.values[..., offsets(evaluation.fields, scalars)]


def scalar_columns(evaluation: EvaluationBuffer,
                   scalars: tuple[Scalar, ...] = SCALARS) -> dict[str, NDArray[np.float64]]:
    """key -> (N,) array of a batch Evaluation (a dict view of `scalar_values`)."""
    values = scalar_values(evaluation, scalars)
    return {s.key: values[..., k] for k, s in enumerate(scalars)}


_OFFSETS: dict[tuple[tuple[int, ...], tuple[int, ...], tuple[Scalar, ...]],
               NDArray[np.intp]] = {}


def offsets(fields: FieldTable, scalars: tuple[Scalar, ...] = SCALARS) -> NDArray[np.intp]:
    """Buffer offsets of `scalars` in a model's field table (which depends only on the numbers
    of joints and task rows: cached by those). ValueError for a report of a whole field
    (`index` None: DIAGNOSTICS holds such vectors), which has no one offset."""
    cache_key = (fields['q'][1], fields['Jdot_qd'][1], scalars)
    found = _OFFSETS.get(cache_key)
    if found is None:
        positions = []
        for scalar in scalars:
            if scalar.index is None:
                raise ValueError(f'{scalar.key}: the whole of field {scalar.field} is no scalar')
            offset, shape = fields[scalar.field]
            size = int(np.prod(shape)) if shape else 1
            positions.append(offset + (scalar.index % size))
        found = _OFFSETS[cache_key] = np.array(positions, dtype=np.intp)
    return found


def diagnostic_value(report: Scalar, value: float | NDArray[np.float64]) -> DiagnosticValue:
    """The diagnostics value of `report` from its value in a single-sample Evaluation (the
    whole field's array when `report.index` is None, else its element): a bool for a flag,
    None for an undefined optional one, else the float or the array."""
    if report.index is None:
        return value
    number = float(value)
    if report.kind == FLAG:
        return number != 0.0
    if report.kind == OPTIONAL and number != number:
        return None
    return number


def diagnostic_text(value: object) -> str:
    """A diagnostics value's text: shortest round-trip repr; bools 'true' / 'false'; None
    'null'; arrays JSON lists. `decode_diagnostic` reads it back."""
    if value is None:
        return 'null'
    if isinstance(value, (bool, np.bool_)):
        return 'true' if value else 'false'
    if isinstance(value, np.ndarray):
        return json.dumps(value.tolist())
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def decode_diagnostic(text: str) -> bool | float | NDArray[np.float64]:
    """A `diagnostic_text` -> float (NaN for 'null'), bool or float array."""
    if text in ('true', 'false'):
        return text == 'true'
    if text == 'null':
        return float('nan')
    if text.startswith('['):
        return np.array(json.loads(text), dtype=float)
    return float(text)


# ---------------------------------------------------------------- documentation tables

def _shape_text(shape: tuple[str | int, ...]) -> str:
    return '()' if not shape else '(' + ', '.join(str(d) for d in shape) + (',)' if len(shape) == 1
                                                                          else ')')


def _generic(name: str) -> str:
    """'water/scaled/measure' -> '<medium>/scaled/measure': one docs row for both media."""
    parts = name.split('/')
    if parts[0] in MEDIA:
        parts[0] = '<medium>'
    return '/'.join(parts)


_Entry = TypeVar('_Entry', Field, Scalar)


def _rows(entries: Iterable[_Entry], name: Callable[[_Entry], str],
          columns: Callable[[str, _Entry], tuple[str, ...]]) -> list[tuple[str, ...]]:
    seen: set[str] = set()
    rows: list[tuple[str, ...]] = []
    for entry in entries:
        key = _generic(name(entry))
        if key not in seen:
            seen.add(key)
            rows.append(columns(key, entry))
    return rows


def docs_table(which: str) -> str:
    """The Markdown table `which` of docs/ ('fields', 'topics', 'columns', 'diagnostics'), as
    the schema makes it (test/test_docs_tables.py checks docs/ against these)."""
    def table(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> str:
        lines = ['| ' + ' | '.join(header) + ' |', '| ' + ' | '.join('---' for _ in header) + ' |']
        lines += ['| ' + ' | '.join(cell.replace('|', '\\|') for cell in row) + ' |'
                  for row in rows]
        return '\n'.join(lines)

    if which == 'fields':
        rows = _rows([f for f in FIELDS if f.medium in (None, MEDIA[0])], lambda f: f.name,
                     lambda key, f: (f'`{key}`', _shape_text(f.shape), f.kind, f.unit,
                                     f.description + (' (shared)' if f.alias else '')))
        return table(('field', 'shape', 'kind', 'unit', 'what'), rows)
    picks: dict[str, Callable[[Scalar], bool]] = {
        'topics': lambda r: r.topic, 'columns': lambda r: r.column and r.index is not None,
        'diagnostics': lambda r: r.diagnostics}
    pick = picks[which]
    entries = [r for r in REPORTS if pick(r) and r.medium in (None, MEDIA[0])]
    prefix = '~/' if which == 'topics' else ''
    def columns(key: str, r: Scalar) -> tuple[str, ...]:
        shape = () if r.index is not None else FIELD[r.field].shape
        return ((f'`{prefix}{key}`',) + ((_shape_text(shape),) if which == 'diagnostics' else ())
                + (r.kind, r.unit, r.description.replace(f'in {MEDIA[0]}', 'in the medium')))

    header: tuple[str, ...] = ('topic' if which == 'topics' else 'key',) + (
        ('shape',) if which == 'diagnostics' else ()) + ('kind', 'unit', 'what')
    return table(header, _rows(entries, lambda r: r.key, columns))


_TABLE_MARK = re.compile(r'(<!-- outputs:(\w+) -->\n)(.*?)(<!-- /outputs -->)', re.S)


def render_docs(text: str) -> str:
    """`text` (a docs/ Markdown page) with every table between '<!-- outputs:WHICH -->' and
    '<!-- /outputs -->' made from the schema (`docs_table(WHICH)`)."""
    return _TABLE_MARK.sub(lambda m: f'{m.group(1)}{docs_table(m.group(2))}\n{m.group(4)}', text)


def docs_marks(text: str) -> list[str]:
    """The WHICH of every outputs table marked in `text`, in order."""
    return [m.group(2) for m in _TABLE_MARK.finditer(text)]
