"""A restricted evaluator for xacro's expressions (`${...}`, `$(eval ...)`, unit tags of YAML).

Upstream xacro evaluates expressions with Python's `eval`, hiding only names that start with
`__`; from the functions it exposes (`python.type`, `python.vars`, `xacro.load_yaml`) an
expression reaches a function's globals and from there `os.system` (issue 25 item 8). xacro
promises no sandbox. `evaluate(text, symbols)` is what the package's expansion uses instead: it
parses the expression with `ast` and interprets the tree itself, so no Python code of the file
ever runs. What it accepts is the part of Python that descriptions use:

- constants, names (looked up in xacro's symbol table: properties, arguments, `pi`, `radians`,
  the `math.`, `python.`, `xacro.` namespaces), arithmetic, comparisons, `and`/`or`/`not`,
  `a if c else b`, subscripts and slices, list/tuple/dict/set displays, f-strings, and list,
  set, dict and generator comprehensions (evaluated eagerly into lists);
- attributes only of xacro namespaces, of YAML mappings (`xacro.load_yaml(f).joint.limit`) and a
  listed set of string, list and dict methods (no `format`, which reads attributes: `%` works);
  never a name that starts with `_`;
- calls only of the functions in `ALLOWED` (the builtins and math functions xacro exposes,
  without `type`, `vars`, `getattr` and friends, and xacro's own helpers), and no callable as an
  argument other than one of those, so a permitted function cannot be made to call another;
- no lambda, no assignment expression, no starred call of anything else.

Sizes are bounded before an operation allocates (integers of at most `INT_BITS`, strings and
sequences of at most `ITEMS` items, comprehensions and `range` of at most `ITEMS` steps); the
expansion as a whole also runs under a time and memory budget (xacro_files). Every refusal is
an `ExpressionError` (a ValueError) saying what is not allowed.
"""
import ast
import math
import operator
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any, TypeAlias

# A value of the evaluated language: whatever the description's expressions and xacro's symbol
# table hold (numbers, strings, lists, xacro's NameSpace and YAML wrappers, functions). The
# language is dynamically typed, so this is Any: each operation is checked by the interpreter
# (what may be called, sizes) and by Python's own operators at run time.
Value: TypeAlias = Any
# Names bound by comprehensions, over the symbol table.
Scope: TypeAlias = dict[str, Value]
Symbols: TypeAlias = Mapping[str, Value]
_Comprehension: TypeAlias = ast.ListComp | ast.SetComp | ast.GeneratorExp

INT_BITS = 4096             # bits of an integer (1e1233): no description needs more
ITEMS = 1_000_000           # characters of a string, items of a list, steps of a comprehension

_BINARY: dict[type[ast.operator], Callable[[Value, Value], Value]] = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
    ast.Div: operator.truediv, ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod,
    ast.Pow: operator.pow, ast.LShift: operator.lshift, ast.RShift: operator.rshift,
    ast.BitAnd: operator.and_, ast.BitOr: operator.or_, ast.BitXor: operator.xor}
_UNARY: dict[type[ast.unaryop], Callable[[Value], Value]] = {
    ast.USub: operator.neg, ast.UAdd: operator.pos, ast.Not: operator.not_,
    ast.Invert: operator.invert}
_COMPARE: dict[type[ast.cmpop], Callable[[Value, Value], Value]] = {
    ast.Eq: operator.eq, ast.NotEq: operator.ne, ast.Lt: operator.lt,
    ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
    ast.In: lambda a, b: a in b, ast.NotIn: lambda a, b: a not in b,
    ast.Is: operator.is_, ast.IsNot: operator.is_not}

# methods an expression may call on a value of these types (none reads attributes or code)
_METHODS: dict[type, set[str]] = {
    str: {'capitalize', 'casefold', 'count', 'endswith', 'find', 'index', 'isalnum', 'isalpha',
          'isdigit', 'islower', 'isnumeric', 'isspace', 'isupper', 'join', 'lower', 'lstrip',
          'partition', 'removeprefix', 'removesuffix', 'replace', 'rfind', 'rindex',
          'rpartition', 'rsplit', 'rstrip', 'split', 'splitlines', 'startswith', 'strip',
          'swapcase', 'title', 'upper'},
    list: {'count', 'index'},
    tuple: {'count', 'index'},
    dict: {'get', 'items', 'keys', 'values'},
}
# builtins xacro exposes that an expression may call (xacro also exposes type and vars: not here)
_SAFE_BUILTINS = ('list', 'dict', 'map', 'len', 'str', 'float', 'int', 'bool', 'min', 'max',
                  'round', 'abs', 'all', 'any', 'complex', 'divmod', 'enumerate', 'filter',
                  'frozenset', 'isinstance', 'issubclass', 'ord', 'repr', 'reversed', 'set',
                  'sum', 'tuple', 'zip', 'sorted', 'range')
_XACRO_HELPERS = ('load_yaml', 'abs_filename', 'dotify', 'arg', 'message', 'warning', 'error',
                  'print_location', 'fatal', 'tokenize')
_BIG_INT_FUNCTIONS = {'factorial', 'comb', 'perm', 'lcm', 'prod'}


class ExpressionError(ValueError):
    """An expression that the restricted evaluator does not evaluate, and why."""


def _bounded_range(*args: int) -> range:
    result = range(*args)
    if len(result) > ITEMS:
        raise ExpressionError(f'range of {len(result)} steps (at most {ITEMS})')
    return result


def _bounded_integers(name: str, function: Callable[..., Value]) -> Callable[..., Value]:
    def bounded(*args: Value) -> Value:
        if any(isinstance(a, int) and abs(a) > 10_000 for a in args):
            raise ExpressionError(f'math.{name} of an integer above 10000')
        return function(*args)
    return bounded


class Evaluator:
    """Evaluates expressions against xacro's symbol tables; `replacements` maps a function that
    xacro exposes to the function called instead (the bounded `load_yaml`)."""

    def __init__(self, global_symbols: Symbols, namespace_type: type[Any],
                 mapping_type: type[Any],
                 replacements: Mapping[Value, Callable[..., Value]] | None = None,
                 allowed: Iterable[str] = ()) -> None:
        self.namespace_type = namespace_type          # xacro.NameSpace
        self.mapping_type = mapping_type              # xacro.YamlDictWrapper
        self.calls: dict[int, Callable[..., Value]] = {}  # id(function) -> what is called
        for name, value in global_symbols.items():
            if name in _SAFE_BUILTINS or name in _XACRO_HELPERS or name in math.__dict__:
                self._allow(name, value)
        for space in ('python', 'math', 'xacro'):
            for name, value in dict.items(global_symbols.get(space, {})):
                if name in _SAFE_BUILTINS or name in _XACRO_HELPERS or \
                        (space == 'math' and not name.startswith('_')):
                    self._allow(name, value)
        for name in allowed:                          # further functions, by name
            self._allow(name, global_symbols[name])
        for original, replacement in (replacements or {}).items():
            if id(original) in self.calls:
                self.calls[id(original)] = replacement

    def _allow(self, name: str, value: Value) -> None:
        if not callable(value):
            return
        if name == 'range':
            self.calls[id(value)] = _bounded_range
        elif name in _BIG_INT_FUNCTIONS:
            self.calls[id(value)] = _bounded_integers(name, value)
        else:
            self.calls[id(value)] = value
        self.calls.setdefault(id(self.calls[id(value)]), self.calls[id(value)])

    def evaluate(self, text: str, symbols: Symbols) -> Value:
        """The value of the expression `text` with `symbols` (xacro's Table)."""
        try:
            tree = ast.parse(text.strip(), mode='eval')
        except SyntaxError as exc:
            raise SyntaxError(f'invalid syntax: {exc.msg}') from None
        return self._value(tree.body, symbols, {})

    # --- the interpreter -------------------------------------------------------------------
    def _value(self, node: ast.AST, symbols: Symbols, local: Scope) -> Value:
        method = getattr(self, f'_{type(node).__name__}', None)
        if method is None:
            raise ExpressionError(f'{_describe(node)} is not allowed in a description '
                                  f'expression')
        return method(node, symbols, local)

    def _Constant(self, node: ast.Constant, symbols: Symbols, local: Scope) -> Value:
        return node.value

    def _Name(self, node: ast.Name, symbols: Symbols, local: Scope) -> Value:
        if node.id.startswith('__'):
            raise ExpressionError(f'use of the invalid name {node.id}')
        if node.id in local:
            return local[node.id]
        try:
            return symbols[node.id]
        except KeyError:
            raise NameError(f"name '{node.id}' is not defined") from None

    def _Attribute(self, node: ast.Attribute, symbols: Symbols, local: Scope) -> Value:
        value = self._value(node.value, symbols, local)
        name = node.attr
        if name.startswith('_'):
            raise ExpressionError(f'attribute {name}: names starting with _ are not allowed')
        if isinstance(value, self.namespace_type):
            try:
                return value[name]
            except KeyError:
                raise NameError(f"name '{name}' is not defined") from None
        for kind, names in _METHODS.items():
            if isinstance(value, kind) and name in names:
                return getattr(kind, name).__get__(value)
        if isinstance(value, self.mapping_type):      # the YAML key (AttributeError if none)
            return self.mapping_type.__getattr__(value, name)
        raise ExpressionError(f'attribute {name} of a {type(value).__name__} is not allowed')

    def _Subscript(self, node: ast.Subscript, symbols: Symbols, local: Scope) -> Value:
        value = self._value(node.value, symbols, local)
        return value[self._value(node.slice, symbols, local)]

    def _Slice(self, node: ast.Slice, symbols: Symbols, local: Scope) -> Value:
        return slice(*(None if part is None else self._value(part, symbols, local)
                       for part in (node.lower, node.upper, node.step)))

    def _BinOp(self, node: ast.BinOp, symbols: Symbols, local: Scope) -> Value:
        left = self._value(node.left, symbols, local)
        right = self._value(node.right, symbols, local)
        op = type(node.op)
        if op not in _BINARY:
            raise ExpressionError(f'operator {op.__name__} is not allowed')
        _check_size(op, left, right)
        return _bounded(_BINARY[op](left, right))

    def _UnaryOp(self, node: ast.UnaryOp, symbols: Symbols, local: Scope) -> Value:
        return _UNARY[type(node.op)](self._value(node.operand, symbols, local))

    def _BoolOp(self, node: ast.BoolOp, symbols: Symbols, local: Scope) -> Value:
        value = None
        for part in node.values:
            value = self._value(part, symbols, local)
            if isinstance(node.op, ast.And) != bool(value):
                return value
        return value

    def _Compare(self, node: ast.Compare, symbols: Symbols, local: Scope) -> Value:
        left = self._value(node.left, symbols, local)
        for op, part in zip(node.ops, node.comparators):
            right = self._value(part, symbols, local)
            if not _COMPARE[type(op)](left, right):
                return False
            left = right
        return True

    def _IfExp(self, node: ast.IfExp, symbols: Symbols, local: Scope) -> Value:
        test = self._value(node.test, symbols, local)
        return self._value(node.body if test else node.orelse, symbols, local)

    def _List(self, node: ast.List, symbols: Symbols, local: Scope) -> Value:
        return list(self._items(node.elts, symbols, local))

    def _Tuple(self, node: ast.Tuple, symbols: Symbols, local: Scope) -> Value:
        return tuple(self._items(node.elts, symbols, local))

    def _Set(self, node: ast.Set, symbols: Symbols, local: Scope) -> Value:
        return set(self._items(node.elts, symbols, local))

    def _Dict(self, node: ast.Dict, symbols: Symbols, local: Scope) -> Value:
        if any(key is None for key in node.keys):
            raise ExpressionError('** in a dict display is not allowed')
        return {self._value(k, symbols, local): self._value(v, symbols, local)
                for k, v in zip(node.keys, node.values) if k is not None}

    def _items(self, nodes: Sequence[ast.expr], symbols: Symbols,
               local: Scope) -> Iterator[Value]:
        for item in nodes:
            if isinstance(item, ast.Starred):
                yield from self._value(item.value, symbols, local)
            else:
                yield self._value(item, symbols, local)

    def _JoinedStr(self, node: ast.JoinedStr, symbols: Symbols, local: Scope) -> Value:
        return _bounded(''.join(str(self._value(part, symbols, local)) for part in node.values))

    def _FormattedValue(self, node: ast.FormattedValue, symbols: Symbols, local: Scope) -> Value:
        value = self._value(node.value, symbols, local)
        value = {-1: value, 115: str(value), 114: repr(value), 97: ascii(value)}[node.conversion]
        spec = '' if node.format_spec is None else self._value(node.format_spec, symbols, local)
        if spec and not isinstance(value, (int, float, str)):
            raise ExpressionError(f'a format specification for a {type(value).__name__}')
        if any(len(run) > 6 for run in _digit_runs(spec)):
            raise ExpressionError(f'format width {spec!r} too large')
        return format(value, spec)

    def _Call(self, node: ast.Call, symbols: Symbols, local: Scope) -> Value:
        function = self._value(node.func, symbols, local)
        args = list(self._items(node.args, symbols, local))
        kwargs = {}
        for keyword in node.keywords:
            if keyword.arg is None:
                raise ExpressionError('** in a call is not allowed')
            kwargs[keyword.arg] = self._value(keyword.value, symbols, local)
        target = self._callable(function)
        for value in (*args, *kwargs.values()):
            if callable(value) and id(value) not in self.calls:
                raise ExpressionError(f'a {type(value).__name__} passed to a function')
        if target in (str.ljust, str.rjust, str.center, str.zfill):
            raise ExpressionError('padding methods are not allowed')
        if getattr(target, '__self__', None) is not None and getattr(target, '__name__', '') \
                in ('join', 'replace'):
            _check_string_method(target, args)
        return _bounded(target(*args, **kwargs))

    def _callable(self, function: Value) -> Callable[..., Value]:
        if id(function) in self.calls:
            return self.calls[id(function)]
        owner = getattr(function, '__self__', None)
        name = getattr(function, '__name__', '')
        if owner is not None and any(isinstance(owner, kind) and name in names
                                     for kind, names in _METHODS.items()):
            method: Callable[..., Value] = function
            return method
        raise ExpressionError(f'calling {getattr(function, "__name__", type(function).__name__)}'
                              f' is not allowed in a description expression')

    def _comprehension(self, node: _Comprehension | ast.DictComp, symbols: Symbols, local: Scope,
                       make: Callable[[Scope], Value]) -> list[Value]:
        out: list[Value] = []
        steps = [0]

        def run(generators: Sequence[ast.comprehension], scope: Scope) -> None:
            if not generators:
                out.append(make(scope))
                return
            first = generators[0]
            if first.is_async:
                raise ExpressionError('async comprehensions are not allowed')
            for item in self._value(first.iter, symbols, scope):
                steps[0] += 1
                if steps[0] > ITEMS:
                    raise ExpressionError(f'a comprehension of more than {ITEMS} steps')
                inner = dict(scope)
                _bind(first.target, item, inner)
                if all(self._value(c, symbols, inner) for c in first.ifs):
                    run(generators[1:], inner)

        run(node.generators, dict(local))
        return out

    def _ListComp(self, node: _Comprehension, symbols: Symbols, local: Scope) -> Value:
        return self._comprehension(node, symbols, local,
                                   lambda scope: self._value(node.elt, symbols, scope))

    _GeneratorExp = _ListComp

    def _SetComp(self, node: ast.SetComp, symbols: Symbols, local: Scope) -> Value:
        return set(self._ListComp(node, symbols, local))

    def _DictComp(self, node: ast.DictComp, symbols: Symbols, local: Scope) -> Value:
        return dict(self._comprehension(
            node, symbols, local, lambda scope: (self._value(node.key, symbols, scope),
                                                 self._value(node.value, symbols, scope))))


def _bind(target: ast.expr, value: Value, scope: Scope) -> None:
    if isinstance(target, ast.Name):
        if target.id.startswith('__'):
            raise ExpressionError(f'use of the invalid name {target.id}')
        scope[target.id] = value
    elif isinstance(target, (ast.Tuple, ast.List)):
        values = list(value)
        if len(values) != len(target.elts):
            raise ValueError(f'cannot unpack {len(values)} values into {len(target.elts)}')
        for part, item in zip(target.elts, values):
            _bind(part, item, scope)
    else:
        raise ExpressionError(f'{_describe(target)} as a loop target is not allowed')


def _describe(node: ast.AST) -> str:
    names = {'Lambda': 'lambda', 'NamedExpr': 'an assignment (:=)', 'Await': 'await',
             'Yield': 'yield', 'YieldFrom': 'yield'}
    return names.get(type(node).__name__, f'a {type(node).__name__} expression')


def _digit_runs(text: object) -> Iterator[str]:
    run = ''
    for char in str(text) + ' ':
        if char.isdigit():
            run += char
        elif run:
            yield run
            run = ''


def _length(value: object) -> int | None:
    return len(value) if isinstance(value, (str, bytes, list, tuple)) else None


def _check_size(op: type[ast.operator], left: Value, right: Value) -> None:
    """Refuse, before computing, a result beyond INT_BITS bits or ITEMS items."""
    ints = all(isinstance(v, int) for v in (left, right))
    if op is ast.Pow and ints and right > 0 and abs(left) > 1 and \
            right * max(abs(left).bit_length() - 1, 1) > INT_BITS:
        raise ExpressionError(f'an integer power beyond {INT_BITS} bits')
    if op is ast.LShift and ints and left and left.bit_length() + right > INT_BITS:
        raise ExpressionError(f'an integer shift beyond {INT_BITS} bits')
    if op is ast.Mult:
        for sequence, count in ((left, right), (right, left)):
            length = _length(sequence)
            if length is not None and isinstance(count, int) and length * count > ITEMS:
                raise ExpressionError(f'a repetition of more than {ITEMS} items')
    if op is ast.Mod and isinstance(left, str) and any(len(r) > 6 for r in _digit_runs(left)):
        raise ExpressionError('a % format width too large')
    if op is ast.Mod and isinstance(left, str) and '*' in left:
        raise ExpressionError('a % format with * is not allowed')


def _bounded(value: Value) -> Value:
    length = _length(value)
    if length is not None and length > ITEMS:
        raise ExpressionError(f'a value of {length} items (at most {ITEMS})')
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > INT_BITS:
        raise ExpressionError(f'an integer beyond {INT_BITS} bits')
    return value


def _check_string_method(method: Value, args: list[Value]) -> None:
    """Refuse a str.join or str.replace whose result would exceed ITEMS characters."""
    owner = method.__self__
    if method.__name__ == 'join' and args:
        parts = list(args[0]) if not isinstance(args[0], (list, tuple)) else args[0]
        total = sum(len(p) for p in parts if isinstance(p, str)) + len(owner) * len(parts)
        if total > ITEMS:
            raise ExpressionError(f'a joined string of more than {ITEMS} characters')
        args[0] = parts
    if method.__name__ == 'replace' and len(args) >= 2 and all(isinstance(a, str)
                                                               for a in args[:2]):
        grows = max(len(args[1]) - len(args[0]), 0) * (owner.count(args[0]) if args[0]
                                                      else len(owner) + 1)
        if len(owner) + grows > ITEMS:
            raise ExpressionError(f'a replaced string of more than {ITEMS} characters')


__all__ = ['Evaluator', 'ExpressionError', 'INT_BITS', 'ITEMS']
