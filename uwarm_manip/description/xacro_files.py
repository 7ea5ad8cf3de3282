""".xacro descriptions -> URDF XML text, with the PyPI `xacro` package (the ROS 2 xacro).

`expand_xacro(path, args, package_paths)`: `args` are xacro's `name:=value` arguments;
`$(find pkg)` (and `${find('pkg')}`) resolve through the ament index (AMENT_PREFIX_PATH, as in
a sourced ROS workspace), and `package_paths` add source folders: each is a package (it holds a
package.xml) or a folder searched for packages, and is put in front of the ament index for the
expansion (a temporary ament prefix whose share/<name> links to the package folder). What xacro
prints to stderr (deprecations, its own warnings) comes back as warning lines; an error of
xacro (or a package it cannot find) is one UrdfError line naming the file.
"""
import io
import os
import re
import tempfile
import xml.etree.ElementTree as ElementTree
from contextlib import contextmanager, redirect_stderr, redirect_stdout

from .errors import UrdfError
from .load_warnings import resolve_warn

PACKAGE_SEARCH_DEPTH = 4          # folders below a --package-path searched for package.xml


def is_xacro(path):
    return str(path).endswith('.xacro')


def parse_xacro_args(values, option='--xacro-arg'):
    """{name: value} of `name:=value` strings; a malformed one is an UrdfError."""
    out = {}
    for text in values or ():
        name, separator, value = text.partition(':=')
        if not separator or not name.strip():
            raise UrdfError(f'{option} {text!r}: expected NAME:=VALUE')
        out[name.strip()] = value
    return out


def find_packages(folder):
    """{package name: folder} of the packages at or below `folder` (package.xml <name>)."""
    found = {}
    root_depth = os.path.abspath(folder).rstrip(os.sep).count(os.sep)
    for current, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith('.'))
        if current.count(os.sep) - root_depth >= PACKAGE_SEARCH_DEPTH:
            dirs[:] = []
        if 'package.xml' in files:
            manifest = os.path.join(current, 'package.xml')
            try:
                name = ElementTree.parse(manifest).getroot().findtext('name')
            except (ElementTree.ParseError, OSError) as exc:
                raise UrdfError(f'{manifest}: not a readable package.xml ({exc})') from None
            if not name:
                raise UrdfError(f'{manifest}: /package/name: missing')
            found.setdefault(name.strip(), os.path.abspath(current))
            dirs[:] = []                  # a package does not contain packages
    return found


@contextmanager
def _ament_prefix(package_paths):
    """AMENT_PREFIX_PATH with a temporary prefix of `package_paths`' packages in front."""
    packages = {}
    for folder in package_paths or ():
        if not os.path.isdir(folder):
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
        index = os.path.join(prefix, 'share', 'ament_index', 'resource_index', 'packages')
        os.makedirs(index)
        for name, where in packages.items():
            open(os.path.join(index, name), 'w').close()
            os.symlink(where, os.path.join(prefix, 'share', name))
        os.environ['AMENT_PREFIX_PATH'] = os.pathsep.join(p for p in (prefix, old) if p)
        try:
            yield
        finally:
            if old is None:
                os.environ.pop('AMENT_PREFIX_PATH', None)
            else:
                os.environ['AMENT_PREFIX_PATH'] = old


def _one_line(text):
    return ' '.join(str(text).split())


def expand_xacro(path, args=None, package_paths=(), warn=None):
    """The URDF XML text of the .xacro file `path` (see the module docstring)."""
    import xacro
    warn = resolve_warn(warn)
    if not os.path.isfile(path):
        raise UrdfError(f'{path}: cannot read: no such file')
    printed = io.StringIO()
    try:
        with _ament_prefix(package_paths), redirect_stderr(printed), redirect_stdout(printed):
            document = xacro.process_file(str(path), mappings=dict(args or {}))
            text = document.toxml()
    except UrdfError:
        raise
    except Exception as exc:  # xacro raises XacroException, NameError, KeyError, expat errors...
        problem = _one_line(exc) or type(exc).__name__
        # xacro hands ament_index_python's PackageNotFoundError on as its own exception whose
        # text repeats the original's, class name and all: say it once
        missing = re.search(r"package '([^']+)' not found, searching: (\[[^\]]*\])", problem)
        if missing:
            problem = (f'$(find {missing.group(1)}): no package {missing.group(1)} in the ament '
                       f'index (searched {missing.group(2)})')
        if 'AMENT_PREFIX_PATH' in problem:      # ament_index_python: no index at all
            problem = ('$(find ...): no ament index to find packages in (AMENT_PREFIX_PATH is '
                       'not set)')
        if 'AMENT_PREFIX_PATH' in problem or missing \
                or type(exc).__name__ == 'PackageNotFoundError':
            problem += ' (give --package-path DIR, or source the workspace that has it)'
        raise UrdfError(f'{path}: xacro: {problem}') from None
    for line in printed.getvalue().splitlines():
        if line.strip():
            warn(f'{path}: xacro: {_one_line(line)}')
    return text


__all__ = ['expand_xacro', 'parse_xacro_args', 'is_xacro', 'find_packages']
