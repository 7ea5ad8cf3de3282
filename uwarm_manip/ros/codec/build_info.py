"""How the compiled message layer (`uwarm_manip.ros._codec`) is built: its sources, and where the
ROS message packages' C++ headers and generated Fast CDR serializers are.

The layer links the message packages' own code (`<pkg>__rosidl_typesupport_fastrtps_cpp`, Fast
CDR): no CDR is written by hand. The packages are looked up under every prefix of
$AMENT_PREFIX_PATH (a sourced ROS installation, colcon) and then under the Python
environment's prefix (the ROS 2 wheels of a plain venv ship `include/<pkg>/<pkg>/...` and
`lib/lib<pkg>__...so`); a prefix must hold all of a package's pieces. {fmt}'s headers (the
numbers' texts) come from the system or the cmeel-fmt wheel. Plain standard library:
setup.py loads this file by path before anything is built.
"""
import os
import sys
from pathlib import Path


def _absolute(path):
    """`path` made absolute and normalised without following links, as os.path.abspath does
    (files.paths.absolute; this file loads without the package)."""
    return Path(os.path.normpath(Path(path).absolute()))


SOURCES_DIR = str(_absolute(__file__).parent)
# the message packages whose serializers are linked
MESSAGE_PACKAGES = ('builtin_interfaces', 'std_msgs', 'geometry_msgs', 'diagnostic_msgs',
                    'visualization_msgs', 'sensor_msgs', 'nav_msgs')
# header-only or runtime packages the generated headers include
SUPPORT_PACKAGES = ('rosidl_runtime_cpp', 'rosidl_runtime_c', 'rosidl_typesupport_interface',
                    'rosidl_typesupport_fastrtps_cpp', 'rcutils', 'fastcdr')
TYPESUPPORT = '__rosidl_typesupport_fastrtps_cpp'
# {fmt}, header-only: Python's text of the diagnostics' numbers (pyrepr.cpp)
FMT_SIGNATURE = Path('fmt', 'compile.h')
FMT_MISSING = ('uwarm_manip: {fmt} (9 or newer) not found: install libfmt-dev (rosdep key fmt) '
               'or the PyPI wheel cmeel-fmt (requirements-build.txt), or set FMT_INCLUDE_DIR')


def prefixes():
    """Install prefixes searched, in order: $AMENT_PREFIX_PATH's, then the Python environment's
    (sys.prefix, and the folder above the interpreter's bin/: colcon's build sets sys.prefix to
    the package's install prefix through its prefix_override sitecustomize)."""
    found = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    interpreter = str(_absolute(sys.executable).parent.parent)
    for prefix in (sys.prefix, interpreter):
        if prefix not in found:
            found.append(prefix)
    return found


def _package_prefix(package):
    """(include dir, lib dir) of `package` in the first prefix that has its headers (and, for a
    message package, its serializer library); None when none has."""
    for prefix in prefixes():
        include = Path(prefix, 'include', package)
        lib = Path(prefix, 'lib')
        if not include.is_dir():
            continue
        if package in MESSAGE_PACKAGES and \
                not (lib / f'lib{package}{TYPESUPPORT}.so').is_file():
            continue
        return str(include), str(lib)
    return None


def fmt_include():
    """{fmt}'s include directory: $FMT_INCLUDE_DIR, the system's (Debian/Ubuntu libfmt-dev),
    else the cmeel-fmt wheel's (found through sys.path, as the core finds cmeel-eigen); None
    when there is none."""
    candidates = [os.environ.get('FMT_INCLUDE_DIR', ''), '/usr/include', '/usr/local/include']
    candidates += [str(Path(p, 'cmeel.prefix', 'include')) for p in sys.path]
    for candidate in candidates:
        if candidate and Path(candidate, FMT_SIGNATURE).is_file():
            return candidate
    return None


def locate():
    """(include_dirs, library_dirs, libraries) for the extension: the message packages' and
    {fmt}'s; LookupError naming every missing package and where it was looked for."""
    includes, lib_dirs, libraries, missing = [], [], [], []
    for package in SUPPORT_PACKAGES + MESSAGE_PACKAGES:
        found = _package_prefix(package)
        if found is None:
            missing.append(package)
            continue
        include, lib = found
        # Jazzy installs headers in include/<pkg>/<pkg>/...; fastcdr in include/fastcdr/
        root = include if package != 'fastcdr' else str(Path(include).parent)
        if root not in includes:
            includes.append(root)
        if package in MESSAGE_PACKAGES:
            libraries.append(package + TYPESUPPORT)
            if lib not in lib_dirs:
                lib_dirs.append(lib)
        elif package == 'fastcdr':
            libraries.append('fastcdr')
            if lib not in lib_dirs:
                lib_dirs.append(lib)
    problems = []
    if missing:
        problems.append(
            f'uwarm_manip: the compiled message layer needs the C++ headers and Fast CDR '
            f'serializers of ROS 2 package(s) {", ".join(missing)}, not found under '
            f'{os.pathsep.join(prefixes())} (source the ROS installation, or install the ROS 2 '
            f'wheels into this Python environment)')
    fmt = fmt_include()
    if fmt is None:
        problems.append(FMT_MISSING)
    elif fmt not in includes:
        includes.append(fmt)
    if problems:
        raise LookupError('\n'.join(problems))
    return includes, lib_dirs, libraries


def sources():
    """The layer's translation units (absolute paths, sorted)."""
    # glob.glob's '*' skips names starting with '.' (editors' lock files); Path.glob does not
    return sorted(str(p) for p in Path(SOURCES_DIR).glob('*.cpp') if not p.name.startswith('.'))


def link_args(lib_dirs):
    """Linker flags: an RPATH (not RUNPATH) on every library directory, because the ROS
    wheels' libraries find each other only through the loading object's RPATH."""
    return ['-Wl,--disable-new-dtags'] + [f'-Wl,-rpath,{d}' for d in lib_dirs]


def main(argv=None):
    """`python3 uwarm_manip/ros/codec/build_info.py --cflags | --libs`: the compiler and
    linker flags of a standalone build against the layer's message packages (`make
    sanitize`)."""
    import argparse
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument('--cflags', action='store_true')
    what.add_argument('--libs', action='store_true')
    args = parser.parse_args(argv)
    try:
        includes, lib_dirs, libraries = locate()
    except LookupError as exc:
        sys.exit(str(exc))
    if args.cflags:
        words = ['-std=c++17', *(f'-I{d}' for d in includes)]
    else:
        words = [*(f'-L{d}' for d in lib_dirs), *(f'-l{lib}' for lib in libraries),
                 *link_args(lib_dirs)]
    print(' '.join(words))


if __name__ == '__main__':
    main()
