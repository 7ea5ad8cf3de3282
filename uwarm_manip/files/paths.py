"""Where the package's own files are: the ament share directory when installed in a ROS
workspace, else the source tree next to this package (pip install -e / plain checkout)."""
import os

PACKAGE = 'uwarm_manip'
# uwarm_manip/files/paths.py -> the repository (or install) root
_SOURCE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def share_directory():
    """The package's share directory (ament index), or the source root when not installed."""
    try:
        from ament_index_python.packages import get_package_share_directory
        return get_package_share_directory(PACKAGE)
    except Exception:  # no AMENT_PREFIX_PATH, package not indexed, or ament_index missing
        return _SOURCE_ROOT


def _first_existing(relative, roots):
    """roots[k]/relative for the first root where it exists, else None."""
    for root in roots:
        candidate = os.path.join(root, relative)
        if os.path.exists(candidate):
            return candidate
    return None


def package_file(relative):
    """Absolute path of a file shipped with the package (e.g. 'config/arms/x.yaml')."""
    return (_first_existing(relative, (share_directory(), _SOURCE_ROOT))
            or os.path.join(_SOURCE_ROOT, relative))


def resolve_user_path(path):
    """A user-given path: absolute as is; relative looked up in the package share directory,
    the source tree, then the working directory (returned unchanged when found nowhere, for
    the error message)."""
    if os.path.isabs(path):
        return path
    return _first_existing(path, (share_directory(), _SOURCE_ROOT, os.getcwd())) or path
