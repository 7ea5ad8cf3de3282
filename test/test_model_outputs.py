"""The table of outputs as Python sees it (`uwarm_manip.model.outputs`, from the core's
outputs.hpp through `_core.SCHEMA`) agrees with what the core computes and where.

- the fields of the schema, with n and m put in, are the compiled model's layout, name by name,
  in order, with its shapes;
- every `Evaluation` attribute (the record's, each medium's, ellipsoid's and capability's) is
  the buffer at its layout offset, and every field is some attribute;
- every reported value read by offset (`scalar_values`, the CSV / topic / diagnostics path) is
  the value reached through the attributes (the typed path), for arms of 2 and 3 task rows and
  a batch;
- a diagnostics value survives its text (`diagnostic_text` -> `decode_diagnostic`);
- the record classes declare every field of their part with the type it reads as (what mypy
  checks callers against), and a single sample's and a batch's values are of that type.
"""
import math

import numpy as np
import oracles
import pytest

from uwarm_manip import evaluate, load_arm
from uwarm_manip.model.compiled import compiled_model
from uwarm_manip.model.evaluation import Capability, Ellipsoid, Evaluation, MediumEvaluation
from uwarm_manip.model.outputs import (
    CAPABILITY,
    DIAGNOSTICS,
    ELLIPSOIDS,
    FIELDS,
    FLAG,
    MEDIA,
    OPTIONAL,
    REPORTS,
    SCALARS,
    decode_diagnostic,
    diagnostic_text,
    diagnostic_value,
    offsets,
    part_fields,
    scalar_values,
)

ARMS = ['paper_2link.yaml', 'rov_arm_6dof.yaml']


@pytest.fixture(scope='module', params=ARMS)
def arm(request):
    return load_arm(oracles.arm_path(request.param))


def _extent(d, n, m):
    return n if d == 'n' else m if d == 'm' else d


def test_the_schema_fields_are_the_core_layout(arm):
    model = compiled_model(arm)
    n, m = arm.dof, len(arm.task_space)
    layout = [(name, shape) for name, _, shape in model.core.layout]
    assert layout == [(f.name, tuple(_extent(d, n, m) for d in f.shape)) for f in FIELDS]
    assert {f.medium for f in FIELDS} == {None, *MEDIA}
    assert {f.ellipsoid for f in FIELDS} == {None, *ELLIPSOIDS}


def _attribute_path(result, name):
    """The attribute that Evaluation offers for buffer field `name` ('water/scaled/axes' ->
    result.media['water'].scaled.axes)."""
    parts = name.split('/')
    target = result
    if parts[0] in MEDIA:
        target = result.media[parts.pop(0)]
    for part in parts[:-1]:
        target = getattr(target, part)
    return getattr(target, parts[-1])


def test_every_attribute_is_its_field_in_the_buffer(arm):
    rng = np.random.default_rng(3)
    result = evaluate(arm, rng.uniform(-1, 1, arm.dof), rng.uniform(-1, 1, arm.dof))
    for field in FIELDS:
        offset, shape = result.fields[field.name]
        expected = result.values[offset:offset + math.prod(shape)].reshape(shape)
        value = _attribute_path(result, field.name)
        if field.kind == FLAG:
            assert value == (expected != 0.0), field.name
        elif value is None:
            assert field.kind == 'optional' and np.isnan(expected), field.name
        else:
            assert np.array_equal(np.asarray(value), expected, equal_nan=True), field.name


def test_reported_values_by_offset_are_those_of_the_attributes(arm):
    rng = np.random.default_rng(4)
    q, qd = rng.uniform(-2, 2, (40, arm.dof)), rng.uniform(-1, 1, (40, arm.dof))
    qd[::5] = 0.0                        # a still tool: optional values undefined
    batch = evaluate(arm, q, qd)
    values = scalar_values(batch)
    assert values.shape == (40, len(SCALARS))
    for k in range(0, 40, 7):
        one = batch.sample(k)
        for j, scalar in enumerate(SCALARS):
            # (None, an undefined optional value, reads as NaN)
            typed = np.asarray(_attribute_path(one, scalar.field), dtype=float).reshape(-1)
            expected = typed[scalar.index]
            assert np.array_equal(values[k, j], expected, equal_nan=True), scalar.key
    assert len(offsets(batch.fields)) == len(SCALARS)


def test_diagnostics_values_survive_their_text(arm):
    result = evaluate(arm, np.full(arm.dof, 0.2), np.zeros(arm.dof))
    for report in REPORTS:
        if not report.diagnostics:
            continue
        raw = result.view(report.field)
        value = diagnostic_value(report, raw if report.index is None
                                 else np.reshape(raw, -1)[report.index])
        back = decode_diagnostic(diagnostic_text(value))
        if value is None:
            assert math.isnan(back)
        else:
            assert np.array_equal(np.asarray(back, dtype=float), np.asarray(value, dtype=float),
                                  equal_nan=True), report.key


def test_offsets_refuses_a_report_of_a_whole_field(arm):
    """A vector diagnostics value (index None) has no one offset: a clear ValueError, not a
    TypeError from None % size deep in the loop."""
    fields = compiled_model(arm).fields
    whole = tuple(r for r in DIAGNOSTICS if r.index is None)
    assert whole
    with pytest.raises(ValueError, match=f'^{whole[0].key}: the whole of field'):
        offsets(fields, whole[:1])
    with pytest.raises(ValueError, match='the whole of field'):
        scalar_values(evaluate(arm, np.zeros(arm.dof), np.zeros(arm.dof)), SCALARS + whole)


# The part each record class shows, and its attributes that are not fields of that part.
RECORDS = [(Evaluation, ('state', 'kinematics'), {'joint_names', 'task_space', 'values',
                                                  'fields'}),
           (MediumEvaluation, ('medium',), set(ELLIPSOIDS) | {CAPABILITY}),
           (Ellipsoid, ('ellipsoid',), set()), (Capability, (CAPABILITY,), set())]


def _declared_type(field):
    """The evaluation module's name of the type a field reads as."""
    if field.kind == FLAG:
        return 'FieldFlag'
    if not field.shape:
        return 'FieldOptional' if field.kind == OPTIONAL else 'FieldNumber'
    assert field.kind != OPTIONAL, f'{field.name}: no declared type for an optional array'
    return 'FieldArray'


@pytest.mark.parametrize('cls, parts, others', RECORDS)
def test_record_classes_declare_every_field_with_its_type(cls, parts, others):
    declared = {k: v for k, v in cls.__annotations__.items() if k not in others}
    expected = {f.attribute: _declared_type(f) for part in parts for f in part_fields(part)}
    assert declared == expected
    if cls is MediumEvaluation:
        assert {k: cls.__annotations__[k] for k in others} == {
            **{kind: 'Ellipsoid' for kind in ELLIPSOIDS}, CAPABILITY: 'Capability'}


def _reads_as(value, declared, batch):
    if declared == 'FieldArray' or batch:
        kind = np.bool_ if declared == 'FieldFlag' else np.float64
        return isinstance(value, np.ndarray) and value.dtype == kind
    if declared == 'FieldFlag':
        return isinstance(value, np.bool_)
    if declared == 'FieldOptional' and value is None:
        return True
    return isinstance(value, float)


def test_records_read_as_their_declared_types(arm):
    rng = np.random.default_rng(5)
    q, qd = rng.uniform(-2, 2, (6, arm.dof)), rng.uniform(-1, 1, (6, arm.dof))
    qd[0] = 0.0                          # a still tool: optional values undefined (None)
    batch = evaluate(arm, q, qd)
    seen = set()
    for record, is_batch in [(batch.sample(0), False), (batch.sample(1), False), (batch, True)]:
        for field in FIELDS:
            declared = _declared_type(field)
            value = _attribute_path(record, field.name)
            assert _reads_as(value, declared, is_batch), (field.name, type(value))
            seen.add((declared, is_batch, value is None))
    assert ('FieldOptional', False, True) in seen and ('FieldOptional', False, False) in seen
