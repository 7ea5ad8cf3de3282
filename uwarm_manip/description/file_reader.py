"""Reading description files safely, and typed access to what they hold.

Every problem raises `ArmFileError` naming the file, the key path (`joints[1].link.mass` in YAML,
an XPath in URDF) and what is wrong, in one line of bounded length: values are quoted by `shown`,
never rendered whole. Reading is guarded against hostile files (limits in
`uwarm_manip.description.limits`):
- `read_text` / `open_text`: regular files only (a FIFO would block), a size limit checked before
  reading (YAML_FILE or URDF_FILE), UTF-8 with the offending byte and line named;
- `read_yaml`: libyaml's C parser where PyYAML has it; before the document is built, at most
  YAML_VALUES values with aliases expanded (no "billion laughs" bomb), no alias to itself, at
  most YAML_NESTING levels and YAML_SCALAR characters per value;
- `FileReader`: mappings, lists, names and numbers checked one key path at a time, numbers
  against the plausible range of their quantity (QUANTITIES) and written as plain numbers or
  small expressions of `pi` (`evaluate_expression`, bounded in length and depth).
"""
import ast
import io
import math
import operator
import os
import stat
from collections.abc import Callable, Collection, Iterator, Sequence
from contextlib import contextmanager
from typing import NoReturn, TypeAlias, TypeVar

import numpy as np
import yaml

from ..files.paths import PathArg
from .errors import ArmFileError, DescriptionError
from .limits import (
    EXPRESSION,
    EXPRESSION_DEPTH,
    NAME,
    QUANTITIES,
    SHOWN,
    YAML_FILE,
    YAML_NESTING,
    YAML_SCALAR,
    YAML_VALUES,
    Bound,
    QuantityName,
)
from .spatial import FloatArray

# A parsed YAML mapping: keys are what the YAML wrote (mostly strings, but `1:` is an int),
# values anything YAML builds; `FileReader` checks each one before it is used.
YamlMapping: TypeAlias = dict[object, object]
# A safe PyYAML loader class, libyaml's (C) or the pure-Python one.
LoaderClass: TypeAlias = type[yaml.SafeLoader] | type[yaml.CSafeLoader]
_Choice = TypeVar('_Choice', bound=str)

_OPERATORS: dict[type[ast.operator | ast.unaryop], Callable[..., float]] = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
    ast.Div: operator.truediv, ast.USub: operator.neg, ast.UAdd: operator.pos}
# libyaml's parser (C) where PyYAML was built with it: a 1 MB arm file loads in ~1.5 s instead of
# 5-8 s with the pure-Python parser (development VM; building the values is Python either way).
_LOADER: LoaderClass = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


def shown(value: object) -> str:
    """`value` quoted for an error message, at most about `limits.SHOWN` characters: a long
    string is cut (its length said), a collection or a huge integer described, never rendered
    whole."""
    width = SHOWN.limit
    if isinstance(value, str):
        return repr(value) if len(value) <= width else \
            f'{value[:width]!r}... ({len(value)} characters)'
    if isinstance(value, (list, tuple, dict, set)):
        return f'a {type(value).__name__} of {len(value)} item(s)'
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 3 * width:
        return f'an integer of about {int(value.bit_length() * math.log10(2)) + 1} digits'
    text = repr(value)
    return text if len(text) <= width else f'{text[:width]}...'


def _listed(names: Sequence[str]) -> str:
    """`names` joined by commas, as many as fit in twice `limits.SHOWN` (at least one), then
    'and N more'."""
    count = 1
    while count < len(names) and len(', '.join(names[:count + 1])) <= 2 * SHOWN.limit:
        count += 1
    more = len(names) - count
    return ', '.join(names[:count]) + (f' and {more} more' if more else '')


def _key(key: object) -> str:
    """A mapping key as it appears in a key path or a list of keys (cut like `shown`)."""
    if isinstance(key, str) and len(key) <= SHOWN.limit:
        return key
    return shown(key)


class FileReader:
    """Typed, path-tracking access to a parsed YAML document; shared by every strict loader.
    Numbers are checked against the plausible range of their quantity (`limits.QUANTITIES`)."""
    # what `error` raises (UrdfError for the URDF reader)
    error_type: type[DescriptionError] = ArmFileError

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, path: str, problem: str) -> DescriptionError:
        return self.error_type(f'{self.source}: {path or "<top level>"}: {problem}')

    def mapping(self, value: object, path: str, required: Collection[str] = (),
                optional: Collection[str] = ()) -> YamlMapping:
        if not isinstance(value, dict):
            raise self.error(path, f'must be a mapping, got {type(value).__name__}')
        allowed = set(required) | set(optional)
        unknown = sorted(_key(k) for k in value if str(k) not in allowed)
        if unknown:
            raise self.error(path, f'unknown key(s) {_listed(unknown)} (allowed: '
                                   f'{", ".join(sorted(allowed))})')
        missing = [k for k in required if k not in value]
        if missing:
            raise self.error(path, f'missing required key(s) {", ".join(missing)}')
        return value

    def sequence(self, value: object, path: str, min_length: int = 0,
                 bound: Bound | None = None) -> list[object]:
        """A list of at least `min_length` items and, with `bound` (a `limits.Bound`), at most
        `bound.limit`."""
        if not isinstance(value, list):
            raise self.error(path, f'must be a list, got {type(value).__name__}')
        if len(value) < min_length:
            raise self.error(path, f'must have at least {min_length} item(s)')
        if bound is not None and len(value) > bound.limit:
            raise self.error(path, f'has {len(value)} items, more than the {bound.text} '
                                   f'accepted ({bound.reason})')
        return value

    def string(self, value: object, path: str, choices: Collection[str] | None = None) -> str:
        if not isinstance(value, str) or not value:
            raise self.error(path, f'must be a non-empty string, got {shown(value)}')
        if len(value) > NAME.limit:
            raise self.error(path, f'must be at most {NAME.text}, got {shown(value)}')
        if choices is not None and value not in choices:
            raise self.error(path, f'must be one of {", ".join(choices)}, got {shown(value)}')
        return value

    def choice(self, value: object, path: str, choices: Sequence[_Choice]) -> _Choice:
        """`string` with `choices`, typed as the choice it is (one of a Literal's values)."""
        text = self.string(value, path, choices)
        return next(choice for choice in choices if choice == text)

    def number(self, value: object, path: str, quantity: QuantityName | None = None,
               minimum: float | None = None, positive: bool = False) -> float:
        """A finite number (or expression, see `evaluate_expression`), > 0 with `positive`,
        >= `minimum`, and within the plausible range of `quantity` (a `limits.QUANTITIES`
        name; None: no range, for callers that have not named their quantities)."""
        number = self._number(value, path)
        if positive and not number > 0:
            raise self.error(path, f'must be positive, got {number}')
        if minimum is not None and number < minimum:
            raise self.error(path, f'must be >= {minimum}, got {number}')
        if quantity is not None:
            self.plausible(number, path, quantity, minimum, positive)
        return number

    def plausible(self, number: float, path: str, quantity: QuantityName,
                  minimum: float | None = None, positive: bool = False, what: str = '') -> float:
        """Refuse `number` outside the plausible range of `quantity`: magnitude at most its
        `largest`, and at least its `smallest` where it must be positive (else at least
        `minimum`); `what` names a derived value in the message."""
        spec = QUANTITIES[quantity]
        low = (spec.smallest if positive
               else -spec.largest if minimum is None else max(minimum, -spec.largest))
        if low <= number <= spec.largest:
            return number
        unit = '' if spec.unit == '-' else f' {spec.unit}'
        raise self.error(path, f'{what}{number:g}{unit} is outside the plausible range '
                               f'{low:g} to {spec.largest:g}{unit} ({spec.reason})')

    def _number(self, value: object, path: str) -> float:
        if isinstance(value, bool):
            raise self.error(path, f'must be a number, got {value!r}')
        if isinstance(value, int):
            try:
                number = float(value)
            except OverflowError:
                raise self.error(path, f'must be finite, got {shown(value)}') from None
        elif isinstance(value, float):
            number = value
        elif isinstance(value, str):
            try:
                number = evaluate_expression(value)
            except ValueError as exc:
                raise self.error(path, f'must be a number or an expression of numbers and pi, '
                                       f'got {shown(value)} ({exc})') from None
        else:
            raise self.error(path, f'must be a number, got {type(value).__name__}')
        if not math.isfinite(number):
            raise self.error(path, f'must be finite, got {number}')
        return number

    def vector(self, value: object, path: str, length: int,
               quantity: QuantityName) -> FloatArray:
        items = self.sequence(value, path)
        if len(items) != length:
            raise self.error(path, f'must have {length} numbers, got {len(items)}')
        return np.array([self.number(v, f'{path}[{k}]', quantity) for k, v in enumerate(items)])

    def matrix(self, value: object, path: str, rows: int, cols: int,
               quantity: QuantityName) -> FloatArray:
        items = self.sequence(value, path)
        if len(items) != rows:
            raise self.error(path, f'must have {rows} rows, got {len(items)}')
        return np.array([self.vector(r, f'{path}[{k}]', cols, quantity)
                         for k, r in enumerate(items)])

    def inertia(self, value: object, path: str) -> FloatArray:
        """3x3 inertia about the COM (kg m^2) from [ixx, ixy, ixz, iyy, iyz, izz] or a 3x3 list;
        must be symmetric positive definite, its smallest principal moment plausible."""
        items = self.sequence(value, path)
        if len(items) == 6 and not isinstance(items[0], list):
            ixx, ixy, ixz, iyy, iyz, izz = self.vector(items, path, 6, 'inertia')
            tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        else:
            tensor = self.matrix(items, path, 3, 3, 'inertia')
        smallest = self.symmetric(tensor, path, definite=True)
        self.plausible(smallest, path, 'inertia', positive=True,
                       what='the smallest principal moment, ')
        return tensor

    def symmetric(self, tensor: FloatArray, path: str, definite: bool) -> float:
        """Check that `tensor` is symmetric and positive (semi-)definite; returns its smallest
        eigenvalue."""
        scale = max(np.abs(tensor).max(), 1e-300)
        if not np.allclose(tensor, tensor.T, rtol=0, atol=1e-12 * scale):
            raise self.error(path, 'must be symmetric')
        smallest = float(np.linalg.eigvalsh(tensor).min())
        if definite and not smallest > 0:
            raise self.error(path, f'must be positive definite (smallest eigenvalue {smallest:g})')
        if not definite and smallest < -1e-12 * scale:
            raise self.error(path, f'must be positive semi-definite (smallest eigenvalue '
                                   f'{smallest:g})')
        return smallest


def evaluate_expression(text: str) -> float:
    """The value of an arithmetic expression of numbers and `pi` with + - * / and parentheses
    (e.g. '-pi/2'), as a float. ValueError, with the reason, when it is not one, is longer than
    `limits.EXPRESSION` or nests operators deeper than `limits.EXPRESSION_DEPTH`."""
    if len(text) > EXPRESSION.limit:
        raise ValueError(f'longer than {EXPRESSION.text}')
    try:
        tree = ast.parse(text, mode='eval')
    except (SyntaxError, ValueError):
        raise ValueError('not an arithmetic expression') from None
    try:
        return float(_evaluate(tree.body, EXPRESSION_DEPTH.limit))
    except ZeroDivisionError:
        raise ValueError('division by zero') from None
    except OverflowError:
        raise ValueError('too large') from None


def _evaluate(node: ast.expr, depth: int) -> float:
    """`node` (an ast expression) evaluated, at most `depth` operators deep."""
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
            and not isinstance(node.value, bool):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id == 'pi':
        return math.pi
    if isinstance(node, (ast.BinOp, ast.UnaryOp)) and type(node.op) in _OPERATORS:
        if depth == 0:
            raise ValueError(f'more than {EXPRESSION_DEPTH.text} deep')
        operands = ((node.left, node.right) if isinstance(node, ast.BinOp) else (node.operand,))
        return _OPERATORS[type(node.op)](*(_evaluate(o, depth - 1) for o in operands))
    raise ValueError('not an arithmetic expression')


def read_text(path: PathArg, bound: Bound = YAML_FILE,
              error: type[DescriptionError] = ArmFileError) -> str:
    """The content of the regular file `path`, UTF-8, at most `bound.limit` bytes (a
    `limits.Bound`: YAML_FILE, URDF_FILE); a missing, unreadable, non-regular (FIFO, device,
    directory), too large or non-UTF-8 file is an `error` (an errors.DescriptionError class)
    naming it."""
    data = b''
    try:
        # O_NONBLOCK: opening a FIFO without a writer returns at once (and is then refused)
        with os.fdopen(os.open(path, os.O_RDONLY | getattr(os, 'O_NONBLOCK', 0)), 'rb') as stream:
            info = os.fstat(stream.fileno())
            regular = stat.S_ISREG(info.st_mode)
            if regular and info.st_size <= bound.limit:
                data = stream.read(bound.limit + 1)
    except (OSError, ValueError) as exc:             # ValueError: a NUL in the path
        raise error(f'{path}: cannot read: {getattr(exc, "strerror", None) or exc}') \
            from None
    if not regular:
        raise error(f'{path}: cannot read: not a regular file (a directory, FIFO or '
                           f'device)')
    if info.st_size > bound.limit or len(data) > bound.limit:
        raise error(f'{path}: file too large ({max(info.st_size, len(data))} bytes): the '
                           f'{bound.what} is at most {bound.text} ({bound.reason})')
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError as exc:
        line = data.count(b'\n', 0, exc.start) + 1
        raise error(f'{path}: not UTF-8 text: byte 0x{data[exc.start]:02x} on line '
                           f'{line} (save the file as UTF-8)') from None


@contextmanager
def open_text(path: PathArg, bound: Bound = YAML_FILE,
              error: type[DescriptionError] = ArmFileError) -> Iterator[io.StringIO]:
    """`path` as a text stream (see `read_text`)."""
    yield io.StringIO(read_text(path, bound, error))


def read_yaml(path: PathArg) -> object:
    """Parse a YAML file of at most `limits.YAML_FILE`; every problem (unreadable, not YAML,
    too many values, too deep, a too long value, a key given twice) becomes an ArmFileError
    naming the file."""
    return parse_yaml(read_text(path, YAML_FILE), str(path))


def parse_yaml(text: str, source: str, loader_type: LoaderClass | None = None,
               error: type[DescriptionError] = ArmFileError) -> object:
    """The document of the YAML `text` (from `source`), checked as `read_yaml` says, with
    `loader_type` (a PyYAML safe loader class, default the module's: xacro's adds its unit
    tags); problems are `error` (an errors.DescriptionError class) naming `source`."""
    loader = (loader_type or _LOADER)(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        reader = FileReader(source)
        reader.error_type = error
        _check_nodes(reader, node)
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise error(f'{source}: not valid YAML: {_yaml_problem(exc)}') from None
    except DescriptionError:
        raise
    except RecursionError:                  # only the pure-Python parser recurses
        raise error(f'{source}: not valid YAML: nested deeper than '
                    f'{YAML_NESTING.text}') from None
    except ValueError as exc:               # a constructor's, e.g. a date with month 13
        raise error(f'{source}: not valid YAML: {_one_line(str(exc))}') from None
    finally:
        loader.dispose()


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """A YAMLError as one short line: what is wrong, and where."""
    mark = getattr(exc, 'problem_mark', None)
    if isinstance(exc, yaml.MarkedYAMLError) and exc.problem and mark is not None:
        text = '; '.join(filter(None, (exc.context, exc.problem)))
        return _one_line(f'{text} (line {mark.line + 1}, column {mark.column + 1})')
    return _one_line(str(exc))


def _one_line(text: str) -> str:
    """`text` (a parser's message) on one line, cut to three times `limits.SHOWN`."""
    text = ' '.join(text.split())
    return text if len(text) <= 3 * SHOWN.limit else f'{text[:3 * SHOWN.limit]}...'


def _check_nodes(reader: FileReader, root: yaml.Node) -> None:
    """Refuse, before the document is built, what could make building or checking it explode:
    more than `limits.YAML_VALUES` values once aliases are expanded (a "billion laughs" bomb
    expands a few aliases into ~1e9 values; PyYAML's own dumper writes aliases for repeated
    lists, so aliases as such are fine), an alias to itself, nesting deeper than
    `limits.YAML_NESTING`, values longer than `limits.YAML_SCALAR`, and a mapping that gives a
    key twice (PyYAML keeps the last silently: a second `volume` would replace the first),
    naming both lines. Linear in the number of distinct nodes; errors name the key path of the
    node."""
    # id(collection node) -> (values once expanded, levels); None: being measured
    shape: dict[int, tuple[int, int] | None] = {}

    def measure(node: yaml.Node, path: str, depth: int) -> tuple[int, int]:
        if id(node) in shape:
            known = shape[id(node)]
            if known is None:
                raise reader.error(path, 'contains itself (a recursive YAML alias)')
        else:
            if depth >= YAML_NESTING.limit:
                raise reader.error(path, f'nested deeper than {YAML_NESTING.text}')
            shape[id(node)] = None
            if isinstance(node, yaml.MappingNode):
                _check_keys(reader, node, path)
            values, levels = 1, 0
            for label, child in _labelled(node):
                if isinstance(child, yaml.ScalarNode):
                    values += 1
                    if len(child.value) > YAML_SCALAR.limit:
                        _long_scalar(reader, child, _join(path, label))
                else:
                    size, height = measure(child, _join(path, label), depth + 1)
                    values, levels = values + size, max(levels, height)
            if values > YAML_VALUES.limit:
                raise reader.error(path, f'holds {values} values (YAML aliases expanded), more '
                                         f'than the {YAML_VALUES.text} accepted')
            known = shape[id(node)] = values, levels + 1
        if depth + known[1] > YAML_NESTING.limit:
            raise reader.error(path, f'nested deeper than {YAML_NESTING.text}')
        return known

    if not isinstance(root, yaml.ScalarNode):
        measure(root, '', 0)
    elif len(root.value) > YAML_SCALAR.limit:
        _long_scalar(reader, root, '')


def _check_keys(reader: FileReader, node: yaml.MappingNode, path: str) -> None:
    """Refuse a mapping node that holds one scalar key twice, naming both lines."""
    first: dict[tuple[str, str], int] = {}
    for key, _ in node.value:
        if not isinstance(key, yaml.ScalarNode) or key.tag == 'tag:yaml.org,2002:merge':
            continue
        line = first.setdefault((key.tag, key.value), key.start_mark.line + 1)
        if line != key.start_mark.line + 1:
            raise reader.error(path, f'key {_key(key.value)!r} appears twice, on lines {line} '
                                     f'and {key.start_mark.line + 1} (a YAML mapping holds each '
                                     f'key once)')


def _long_scalar(reader: FileReader, node: yaml.ScalarNode, path: str) -> NoReturn:
    raise reader.error(path, f'a value of {len(node.value)} characters, more than the '
                             f'{YAML_SCALAR.text} accepted')


def _labelled(node: yaml.Node) -> Iterator[tuple[int | str | None, yaml.Node]]:
    """(label, child) of a collection node: label = index in a sequence; for a mapping, None
    for a key (it sits at the mapping's path), the key's text for its value."""
    if isinstance(node, yaml.SequenceNode):
        yield from enumerate(node.value)
        return
    for key, value in node.value:
        yield None, key
        yield (key.value if isinstance(key, yaml.ScalarNode) else '<key>'), value


def _join(path: str, label: int | str | None) -> str:
    """The key path of a child (`_labelled` label) of the node at `path`."""
    if label is None:
        return path
    if isinstance(label, int):
        return f'{path}[{label}]'
    return f'{path}.{_key(label)}' if path else _key(label)
