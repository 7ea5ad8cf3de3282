""".xacro descriptions -> URDF XML text, with the PyPI `xacro` package (the ROS 2 xacro).

`expand_xacro(path, args, package_paths)`: `args` are xacro's `name:=value` arguments;
`$(find pkg)` (and `${find('pkg')}`) resolve through the ament index (AMENT_PREFIX_PATH, as in
a sourced ROS workspace), and `package_paths` add source folders: each is a package (it holds a
package.xml) or a folder searched for packages, and is put in front of the ament index for the
expansion (a temporary ament prefix whose share/<name> links to the package folder). What xacro
prints to stderr (deprecations, its own warnings) comes back as warning lines; an error of
xacro (or a package it cannot find) is one UrdfError line naming the file.

A description file is not trusted (issue 25 item 8): xacro's expressions are Python and
upstream xacro evaluates them with `eval`. Here the expansion runs in a child process
(`python -m uwarm_manip.description.xacro_files`) in which xacro evaluates every `${...}`,
`$(eval ...)` and YAML unit tag with the restricted interpreter of `xacro_eval` (no Python code
of the file runs), `xacro.load_yaml` reads through the package's bounded YAML reader, and the
child has a budget: at most `XACRO_SECONDS` of wall time and `XACRO_MEMORY` of memory, its
output at most `limits.URDF_FILE`. Past the budget it is stopped and the expansion is one
UrdfError line.
"""
import io
import json
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ElementTree
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager, redirect_stderr, redirect_stdout
from pathlib import Path
from types import ModuleType
from typing import Any

from ..files.paths import PathArg, absolute
from .errors import UrdfError
from .limits import MIB, SHOWN, URDF_FILE, YAML_FILE, Bound
from .load_warnings import Warn, resolve_warn

XACRO_SECONDS = Bound('wall time of one xacro expansion', 30, 'seconds',
                      "Reach's Alpha 5 and the uuv Oberon 7 expand in under 1 s; a macro that "
                      'calls itself twice per level doubles its work at every level')
XACRO_MEMORY = Bound('memory of one xacro expansion (above the interpreter)', 1024 * MIB,
                     'bytes', 'the 58-link DAVE RexROV + Oberon 7 description needs a few MB')
PACKAGE_SEARCH_DEPTH = 4          # folders below a --package-path searched for package.xml


def is_xacro(path: PathArg) -> bool:
    return str(path).endswith('.xacro')


def parse_xacro_args(values: Iterable[str] | None,
                     option: str = '--xacro-arg') -> dict[str, str]:
    """{name: value} of `name:=value` strings; a malformed one is an UrdfError."""
    out: dict[str, str] = {}
    for text in values or ():
        name, separator, value = text.partition(':=')
        if not separator or not name.strip():
            raise UrdfError(f'{option} {text!r}: expected NAME:=VALUE')
        out[name.strip()] = value
    return out


def find_packages(folder: PathArg) -> dict[str, str]:
    """{package name: folder} of the packages at or below `folder` (package.xml <name>)."""
    found: dict[str, str] = {}
    root_depth = str(absolute(folder)).rstrip(os.sep).count(os.sep)
    for current, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith('.'))
        if current.count(os.sep) - root_depth >= PACKAGE_SEARCH_DEPTH:
            dirs[:] = []
        if 'package.xml' in files:
            manifest = str(Path(current) / 'package.xml')
            try:
                name = ElementTree.parse(manifest).getroot().findtext('name')
            except (ElementTree.ParseError, OSError) as exc:
                raise UrdfError(f'{manifest}: not a readable package.xml ({exc})') from None
            if not name:
                raise UrdfError(f'{manifest}: /package/name: missing')
            found.setdefault(name.strip(), str(absolute(current)))
            dirs[:] = []                  # a package does not contain packages
    return found


@contextmanager
def _ament_prefix(package_paths: Sequence[PathArg] | None) -> Iterator[None]:
    """AMENT_PREFIX_PATH with a temporary prefix of `package_paths`' packages in front."""
    packages: dict[str, str] = {}
    for folder in package_paths or ():
        if not Path(folder).is_dir():
            raise UrdfError(f'--package-path {folder}: not a folder')
        found = find_packages(folder)
        if not found:
            raise UrdfError(f'--package-path {folder}: no package.xml at or below it')
        for name, where in found.items():
            packages.setdefault(name, where)
    if not packages:
        yield
        return
    old = os.environ.get('AMENT_PREFIX_PATH')
    with tempfile.TemporaryDirectory(prefix='uwarm_ament_') as prefix:
        index = Path(prefix, 'share', 'ament_index', 'resource_index', 'packages')
        index.mkdir(parents=True)
        for name, where in packages.items():
            (index / name).touch()
            Path(prefix, 'share', name).symlink_to(where)
        os.environ['AMENT_PREFIX_PATH'] = os.pathsep.join(p for p in (prefix, old) if p)
        try:
            yield
        finally:
            if old is None:
                os.environ.pop('AMENT_PREFIX_PATH', None)
            else:
                os.environ['AMENT_PREFIX_PATH'] = old


def _one_line(text: object) -> str:
    """`text` on one line, cut to three times `limits.SHOWN` characters (an error may quote a
    whole file: `${xacro.load_yaml('/etc/passwd')}` as a link name)."""
    text = ' '.join(str(text).split())
    width = 3 * SHOWN.limit
    return text if len(text) <= width else f'{text[:width]}... ({len(text)} characters)'


def expand_xacro(path: PathArg, args: Mapping[str, str] | None = None,
                 package_paths: Sequence[PathArg] = (), warn: Warn | None = None) -> str:
    """The URDF XML text of the .xacro file `path` (see the module docstring)."""
    warn = resolve_warn(warn)
    if not Path(path).is_file():
        raise UrdfError(f'{path}: cannot read: no such file')
    request = json.dumps({'path': str(path), 'args': dict(args or {}),
                          'memory': XACRO_MEMORY.limit})
    with _ament_prefix(package_paths):
        # the child imports this very package, wherever this process found it
        here = str(absolute(__file__).parents[2])
        python_path = os.pathsep.join(p for p in (here, os.environ.get('PYTHONPATH')) if p)
        env = dict(os.environ, PYTHONPATH=python_path, OPENBLAS_NUM_THREADS='1',
                   OMP_NUM_THREADS='1')
        try:
            done = subprocess.run([sys.executable, '-m', 'uwarm_manip.description.xacro_files'],
                                  input=request, capture_output=True, text=True, env=env,
                                  timeout=XACRO_SECONDS.limit)
        except subprocess.TimeoutExpired:
            raise UrdfError(f'{path}: xacro: the expansion took longer than '
                            f'{XACRO_SECONDS.text} and was stopped (a macro that calls itself '
                            f'twice per level?)') from None
    try:                    # the child's answer (`_child`): xml or error, and what it printed
        answer: dict[str, str] = json.loads(done.stdout)
    except ValueError:
        last = (done.stderr.strip().splitlines() or ['no message'])[-1]
        raise UrdfError(f'{path}: xacro: the expansion failed (exit {done.returncode}): '
                        f'{_one_line(last)}') from None
    for line in answer.get('printed', '').splitlines():
        if line.strip():
            warn(f'{path}: xacro: {_one_line(line)}')
    if 'error' in answer:
        raise UrdfError(f'{path}: xacro: {answer["error"]}')
    return answer['xml']


def _problem(exc: BaseException) -> str:
    """One line for an exception of the expansion."""
    inner: BaseException | None = exc
    seen = 0
    while inner is not None and seen < 10:            # xacro wraps what it caught
        if isinstance(inner, (MemoryError, RecursionError)):
            exc = inner
            break
        inner, seen = getattr(inner, 'exc', None) or inner.__context__, seen + 1
    if isinstance(exc, MemoryError):
        return (f'the expansion needs more than {XACRO_MEMORY.text} of memory and was stopped '
                f'({XACRO_MEMORY.reason})')
    if isinstance(exc, RecursionError):
        return 'macros or properties nested too deeply (a macro that calls itself?)'
    problem = _one_line(exc) or type(exc).__name__
    # xacro hands ament_index_python's PackageNotFoundError on as its own exception whose text
    # repeats the original's, class name and all: say it once
    missing = re.search(r"package '([^']+)' not found, searching: (\[[^\]]*\])", str(exc))
    if missing:
        problem = (f'$(find {missing.group(1)}): no package {missing.group(1)} in the ament '
                   f'index (searched {missing.group(2)})')
    if 'AMENT_PREFIX_PATH' in problem:      # ament_index_python: no index at all
        problem = ('$(find ...): no ament index to find packages in (AMENT_PREFIX_PATH is '
                   'not set)')
    if 'AMENT_PREFIX_PATH' in problem or missing \
            or type(exc).__name__ == 'PackageNotFoundError':
        problem += ' (give --package-path DIR, or source the workspace that has it)'
    return problem


def _restricted_xacro() -> ModuleType:
    """xacro, its expressions evaluated by `xacro_eval` and its load_yaml bounded (in the
    child process only: this changes the imported module)."""
    import builtins
    import math

    import xacro
    import xacro.substitution_args as substitution
    import yaml

    from .file_reader import parse_yaml, read_text
    from .xacro_eval import _SAFE_BUILTINS, Evaluator

    # Without types-PyYAML (a ROS workspace's mypy) yaml is untyped and SafeLoader is Any.
    class Loader(yaml.SafeLoader):  # type: ignore[misc,unused-ignore]
        """PyYAML's safe loader with xacro's unit tags (!degrees, !millimeters, ...)."""

    for unit in xacro.ConstructUnits:
        Loader.add_constructor(unit.value.tag, unit.constructor)

    def load_yaml(filename: str) -> object:
        filename = xacro.abs_filename_spec(filename)
        text = read_text(filename, YAML_FILE, UrdfError)
        data = parse_yaml(text, filename, Loader, UrdfError)
        xacro.all_includes.append(filename)
        return xacro.YamlListWrapper.wrap(data)

    symbols = xacro._global_symbols
    replacements = {symbols['xacro']['load_yaml']: load_yaml, symbols['load_yaml']: load_yaml}
    evaluator = Evaluator(symbols, xacro.NameSpace, xacro.YamlDictWrapper, replacements)
    xacro.safe_eval = lambda expr, globals, locals=None: evaluator.evaluate(expr, globals)

    def substitution_eval(text: str, context: dict[str, Any]) -> str:   # $(eval ...)
        names = {name: getattr(builtins, name) for name in _SAFE_BUILTINS}
        names.update((k, v) for k, v in math.__dict__.items() if not k.startswith('_'))
        names.update(env=substitution._eval_env,
                     optenv=substitution._eval_optenv, find=substitution._eval_find,
                     dirname=lambda: substitution._eval_dirname(context['filename']),
                     arg=lambda name: substitution.convert_value(
                         substitution._eval_arg(name, args=context['arg']), 'auto'))
        local = Evaluator(names, xacro.NameSpace, xacro.YamlDictWrapper,
                          allowed=('env', 'optenv', 'find', 'dirname', 'arg'))
        return str(local.evaluate(text, substitution._DictWrapper(context['arg'], names)))

    substitution._eval = substitution_eval
    restricted: ModuleType = xacro
    return restricted


def _child() -> None:
    """The child process: read the request (JSON on stdin), expand, answer JSON on stdout."""
    request = json.load(sys.stdin)
    try:                                              # Linux: the interpreter's address space
        import resource
        used = int(Path('/proc/self/statm').read_text().split()[0]) * os.sysconf('SC_PAGE_SIZE')
        resource.setrlimit(resource.RLIMIT_AS, (used + request['memory'],) * 2)
    except (ImportError, OSError, ValueError):        # elsewhere: the time budget only
        pass
    printed = io.StringIO()
    answer: dict[str, str] = {}
    try:
        with redirect_stderr(printed), redirect_stdout(printed):
            xacro = _restricted_xacro()
            text = xacro.process_file(request['path'], mappings=request['args']).toxml()
        if len(text.encode()) > URDF_FILE.limit:
            answer['error'] = (f'expands to {len(text.encode())} bytes, more than the '
                               f'{URDF_FILE.text} of a URDF file ({URDF_FILE.reason})')
        else:
            answer['xml'] = text
    except UrdfError as exc:                # the bounded load_yaml's, already one line
        answer['error'] = _one_line(exc)
    except BaseException as exc:  # noqa: B036 - xacro raises XacroException, NameError, ...
        answer['error'] = _problem(exc)
    answer['printed'] = printed.getvalue()
    json.dump(answer, sys.stdout)


if __name__ == '__main__':
    _child()


__all__ = ['expand_xacro', 'parse_xacro_args', 'is_xacro', 'find_packages', 'XACRO_SECONDS',
           'XACRO_MEMORY']
