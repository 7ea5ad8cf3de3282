"""Where the package's own files are: the ament share directory when installed in a ROS
workspace, else the source tree next to this package (pip install -e / plain checkout)."""
import os
from collections.abc import Iterable
from pathlib import Path
from typing import TypeAlias

# A path as the package's functions take it.
PathArg: TypeAlias = str | os.PathLike[str]

PACKAGE = 'uwarm_manip'


def absolute(path: PathArg) -> Path:
    """`path` made absolute and normalised ('a/../b' is 'b') without following symbolic links,
    as os.path.abspath does (Path.resolve follows them, Path.absolute keeps '..')."""
    return Path(os.path.normpath(Path(path).absolute()))


# os.path.exists / isdir / isfile's meaning, kept where a user's path is tested: False for a
# path that cannot be looked at (a folder on the way not searchable, a name too long, 'x/'
# naming a file), where Python 3.11's Path.exists / is_dir / is_file raise for most of those
# and drop a trailing '/': the open or mkdir that follows then gives its one-line error.
# exists, is_dir, is_file: the os.path answers for paths a user typed. On Python 3.11 pathlib's
# raise OSError for a name too long or a folder that cannot be searched (a one-line refusal
# would become a traceback), and Path('file/').is_file() is True (pathlib drops the slash).


def exists(path: PathArg) -> bool:
    """Whether `path` names anything, as os.path.exists says (False, never OSError)."""
    return os.path.exists(path)  # noqa: PTH110 (the meaning wanted)


def is_dir(path: PathArg) -> bool:
    """Whether `path` is a directory or a link to one, as os.path.isdir says."""
    return os.path.isdir(path)  # noqa: PTH112 (the meaning wanted)


def is_file(path: PathArg) -> bool:
    """Whether `path` is a regular file or a link to one, as os.path.isfile says."""
    return os.path.isfile(path)  # noqa: PTH113 (the meaning wanted)


# uwarm_manip/files/paths.py -> the repository (or install) root
_SOURCE_ROOT = str(absolute(__file__).parents[2])


def share_directory() -> str:
    """The package's share directory (ament index), or the source root when not installed."""
    try:
        from ament_index_python.packages import get_package_share_directory
        directory: str = get_package_share_directory(PACKAGE)
        return directory
    except Exception:  # no AMENT_PREFIX_PATH, package not indexed, or ament_index missing
        return _SOURCE_ROOT


def _first_existing(relative: str, roots: Iterable[str]) -> str | None:
    """roots[k]/relative for the first root where it exists, else None."""
    for root in roots:
        candidate = str(Path(root) / relative)
        if exists(candidate):
            return candidate
    return None


def package_file(relative: str) -> str:
    """Absolute path of a file shipped with the package (e.g. 'config/arms/x.yaml')."""
    return (_first_existing(relative, (share_directory(), _SOURCE_ROOT))
            or str(Path(_SOURCE_ROOT) / relative))


def resolve_user_path(path: str) -> str:
    """A user-given path: absolute as is; relative looked up in the package share directory,
    the source tree, then the working directory (returned unchanged when found nowhere, for
    the error message)."""
    if Path(path).is_absolute():
        return path
    return _first_existing(path, (share_directory(), _SOURCE_ROOT, str(Path.cwd()))) or path
