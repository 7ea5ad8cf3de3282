"""uwarm_manip/model/_core.pyi, the type stub mypy checks model/ against, says what the compiled
core really is: the names the module exports, every function's parameters (names, order,
defaults, which take None) as pybind11 reports them at run time, and SCHEMA's records (keys and
value types, the Literal choices included) as the bindings build them."""
import inspect
import re
import types
import typing
from pathlib import Path

import numpy as np
import oracles
import pytest

from uwarm_manip import load_arm
from uwarm_manip.model import _core
from uwarm_manip.model.compiled import compiled_model

STUB = Path(_core.__file__).with_name('_core.pyi')


@pytest.fixture(scope='module')
def stub():
    """The stub executed as Python (a .pyi is valid Python): its classes and functions."""
    namespace = {'__name__': 'uwarm_manip_core_stub'}
    exec(compile(STUB.read_text(), str(STUB), 'exec'), namespace)
    return types.SimpleNamespace(**namespace)


def _top_level_split(text):
    """`text` split at the commas outside brackets."""
    parts, depth, start = [], 0, 0
    for k, char in enumerate(text):
        depth += char in '[('
        depth -= char in '])'
        if char == ',' and depth == 0:
            parts.append(text[start:k].strip())
            start = k + 1
    if text[start:].strip():
        parts.append(text[start:].strip())
    return parts


def _runtime_parameters(function):
    """[(name, default text or None, takes None)] from pybind11's signature line, self left out."""
    line = function.__doc__.strip().splitlines()[0]
    inside = re.fullmatch(r'\w+\((.*)\) -> .*', line).group(1)
    out = []
    for part in _top_level_split(inside):
        name, _, rest = part.partition(': ')
        annotation, _, default = rest.partition(' = ')
        if name != 'self':
            out.append((name, default or None, annotation.endswith('| None')))
    return out


def _stub_parameters(function):
    hints = typing.get_type_hints(function)
    out = []
    for name, parameter in inspect.signature(function).parameters.items():
        if name == 'self':
            continue
        default = None if parameter.default is parameter.empty else repr(parameter.default)
        out.append((name, default, type(None) in typing.get_args(hints[name])))
    return out


def _public(names):
    return {n for n in names if not n.startswith('_')}


def test_the_stub_names_what_the_module_exports(stub):
    typing_only = {'FieldRecord', 'ReportRecord', 'Schema', 'ArrayLike', 'NDArray', 'Final',
                   'Literal', 'TypedDict', 'Sequence', 'np'}
    declared = _public(vars(stub)) | _public(vars(stub)['__annotations__'])
    assert declared - typing_only == _public(dir(_core))
    assert _public(vars(stub.Model)) == _public(dir(_core.Model))


@pytest.mark.parametrize('path', ['Model.__init__', 'Model.evaluate', 'Model.inverse_dynamics',
                                  'normal_flow_moments'])
def test_every_signature_matches_the_bindings(stub, path):
    runtime, typed = _core, stub
    for part in path.split('.'):
        runtime, typed = getattr(runtime, part), getattr(typed, part)
    assert _stub_parameters(typed) == _runtime_parameters(runtime)


def test_the_properties_are_properties(stub):
    for name in ('layout', 'size', 'dof'):
        assert isinstance(getattr(_core.Model, name), property)
        assert isinstance(getattr(stub.Model, name), property)


def _conforms(value, hint):
    """Whether `value` is of the type `hint` (the few forms the stub's records use)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is type(None):
        return value is None
    if origin is typing.Literal:
        return value in args
    if origin in (typing.Union, types.UnionType):
        return any(_conforms(value, a) for a in args)
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        return isinstance(value, tuple) and all(_conforms(v, args[0]) for v in value)
    if origin is tuple:
        return isinstance(value, tuple) and len(value) == len(args) and all(
            _conforms(v, a) for v, a in zip(value, args))
    if origin is list:
        return isinstance(value, list) and all(_conforms(v, args[0]) for v in value)
    if origin is dict:
        return isinstance(value, dict) and all(
            _conforms(k, args[0]) and _conforms(v, args[1]) for k, v in value.items())
    if hint is float:
        return isinstance(value, float)
    return type(value) is hint                  # bool is not int here, nor int bool


@pytest.mark.parametrize('table, record', [('fields', 'FieldRecord'),
                                           ('reports', 'ReportRecord')])
def test_schema_records_have_the_stubs_keys_and_types(stub, table, record):
    hints = typing.get_type_hints(getattr(stub, record))
    rows = _core.SCHEMA[table]
    assert isinstance(rows, tuple) and rows
    for row in rows:
        assert set(row) == set(hints), row
        for key, value in row.items():
            assert _conforms(value, hints[key]), (row, key, value)


def test_schema_and_constants_have_the_stubs_types(stub):
    schema = typing.get_type_hints(stub.Schema)
    assert set(_core.SCHEMA) == set(schema)
    for key in ('media', 'ellipsoids'):
        assert _conforms(_core.SCHEMA[key], schema[key])
    module = typing.get_type_hints(types.SimpleNamespace(
        __annotations__=vars(stub)['__annotations__']), globalns=vars(stub))
    for name in ('MAX_DOF', 'INPUT_BOUNDS'):
        final = module[name]
        assert typing.get_origin(final) is typing.Final
        assert _conforms(getattr(_core, name), typing.get_args(final)[0]), name


def test_the_checker_can_fail():
    """The conformance check tells a wrong record from a right one."""
    assert not _conforms('numbre', typing.Literal['number', 'flag'])
    assert not _conforms(1, bool) and not _conforms(True, int)
    assert not _conforms(('n', 2.0), tuple[str | int, ...])
    assert _conforms(None, str | None) and _conforms(('n', 3), tuple[str | int, ...])


def test_a_models_values_have_the_stubs_types(stub):
    """layout, size, dof and both evaluations of a compiled arm, against the stub's returns."""
    core = compiled_model(load_arm(oracles.arm_path('rov_arm_6dof.yaml'))).core
    for name in ('layout', 'size', 'dof'):
        returns = typing.get_type_hints(getattr(stub.Model, name).fget)['return']
        assert _conforms(getattr(core, name), returns), name
    n = core.dof
    for values in (core.evaluate(np.zeros(n), np.zeros(n)),
                   core.inverse_dynamics(np.zeros((2, n)), np.zeros((2, n)), np.zeros((2, n)))):
        assert isinstance(values, np.ndarray) and values.dtype == np.float64
