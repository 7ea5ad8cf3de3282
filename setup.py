"""ament_python build of uwarm_manip (also installable with pip for a plain venv), with its
compiled evaluation core: a C++17 extension (Eigen 3.4, pybind11), `uwarm_manip.model._core`.

Eigen and pybind11 are build dependencies only: the system's (Debian libeigen3-dev /
pybind11-dev, rosdep keys eigen / pybind11-dev; Debian's pybind11-dev has the headers without
the Python module, which is enough) when present, else the PyPI wheels cmeel-eigen and pybind11
(pyproject.toml's [build-system]; `make` installs them from requirements-build.txt). When one is
missing, reading the metadata still works (colcon's package discovery) and the build stops with
a line naming it.
"""
import importlib.util
import os
import re
import sys
from glob import glob

from setuptools import find_packages, setup
from setuptools.command.build_ext import build_ext

PACKAGE = 'uwarm_manip'


def share_tree(folder):
    """data_files entries that install every file below `folder` into share/PACKAGE/folder."""
    entries = {}
    for path in glob(os.path.join(folder, '**', '*'), recursive=True):
        if os.path.isfile(path):
            folder = os.path.join('share', PACKAGE, os.path.dirname(path))
            entries.setdefault(folder, []).append(path)
    return sorted(entries.items())


def load_build_info(*where):
    """uwarm_manip/model/build_info.py (or uwarm_manip/<where>/build_info.py), loaded by path
    (the package itself is not built yet): the core's sources, Eigen lookup and flags, shared
    with the Makefile and the C++ tests."""
    where = where or ('model',)
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), PACKAGE, *where,
                        'build_info.py')
    spec = importlib.util.spec_from_file_location('uwarm_manip_build_info_' + '_'.join(where),
                                                  path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


PYBIND11_HEADER = os.path.join('pybind11', 'pybind11.h')
PYBIND11_MISSING = ('uwarm_manip: pybind11 not found: install pybind11-dev (rosdep key '
                    'pybind11-dev) or the PyPI wheel pybind11, or set PYBIND11_INCLUDE_DIR')
# pybind11 3.1 builds the core as tested; Debian's 2.10.3 headers compile it too but into a core
# whose results are wrong (ellipsoid axes that are not unit vectors), so older ones are refused.
PYBIND11_OLDEST = (3, 0)
PYBIND11_TOO_OLD = ('uwarm_manip: pybind11 {found} ({where}) is older than the {oldest} the core '
                    'needs: pip install pybind11==3.1.0 (requirements-build.txt), or set '
                    'PYBIND11_INCLUDE_DIR')
# Build-time problems found while setup.py is read; reported when an extension is built, so that
# reading the metadata (colcon's package discovery runs setup.py inside distutils' run_setup,
# which swallows a sys.exit message) still works and the build then fails with the message.
MISSING = []


def pybind11_system_include():
    """The folder holding pybind11/pybind11.h outside Python: $PYBIND11_INCLUDE_DIR, or the
    system's (Debian/Ubuntu pybind11-dev ships headers without the Python module); None."""
    folders = (os.environ.get('PYBIND11_INCLUDE_DIR', ''), '/usr/include', '/usr/local/include')
    for folder in folders:
        if folder and os.path.isfile(os.path.join(folder, PYBIND11_HEADER)):
            return folder
    return None


def header_version(folder):
    """(major, minor) of the pybind11 headers in `folder` (pybind11/detail/common.h)."""
    with open(os.path.join(folder, 'pybind11', 'detail', 'common.h'), encoding='utf-8') as stream:
        text = stream.read()
    return tuple(int(re.search(rf'#define PYBIND11_VERSION_{part} (\d+)', text).group(1))
                 for part in ('MAJOR', 'MINOR'))


def check_pybind11_version(version, where):
    """Note in MISSING a pybind11 older than PYBIND11_OLDEST."""
    if tuple(version[:2]) < PYBIND11_OLDEST and not any('older than' in p for p in MISSING):
        MISSING.append(PYBIND11_TOO_OLD.format(found='.'.join(map(str, version)), where=where,
                                               oldest='.'.join(map(str, PYBIND11_OLDEST))))


def pybind11_extension(name, sources, include_dirs, cxx_std, extra_compile_args, **link):
    """A pybind11 extension: pybind11's own Pybind11Extension when its Python module is there,
    else a plain setuptools Extension over the system's pybind11 headers with the flags
    Pybind11Extension would add (C++ standard, hidden symbols). Missing headers are noted in
    MISSING (the build stops with the message)."""
    try:
        from pybind11.setup_helpers import ParallelCompile, Pybind11Extension
    except ImportError:
        pass
    else:
        import pybind11
        check_pybind11_version(pybind11.version_info, 'the Python module')
        ParallelCompile('UWARM_BUILD_JOBS', default=0).install()     # 0: every core
        return Pybind11Extension(name, sources, include_dirs=include_dirs, cxx_std=cxx_std,
                                 extra_compile_args=extra_compile_args, **link)
    from setuptools import Extension
    system = pybind11_system_include()
    if system is None:
        MISSING.append(PYBIND11_MISSING)
    else:
        check_pybind11_version(header_version(system), f'headers in {system}')
    return Extension(name, sources, include_dirs=[*include_dirs, *filter(None, [system])],
                     language='c++',
                     extra_compile_args=[f'-std=c++{cxx_std}', '-fvisibility=hidden',
                                         *extra_compile_args], **link)


def core_extension():
    info = load_build_info()
    try:
        include_dirs = info.include_dirs()
    except LookupError as exc:
        MISSING.append(str(exc))
        include_dirs = [info.INCLUDE]
    return pybind11_extension(
        f'{PACKAGE}.model._core', [os.path.relpath(s) for s in info.sources(bindings=True)],
        include_dirs=include_dirs, cxx_std=info.CXX_STD,
        extra_compile_args=info.EXTRA_COMPILE_ARGS)


def codec_extension():
    """The compiled message layer, `uwarm_manip.ros._codec`: the monitor's messages serialized
    by the ROS message packages' generated Fast CDR code, linked from the ROS installation
    ($AMENT_PREFIX_PATH) or the ROS 2 wheels of this Python environment, with {fmt}'s headers
    for the numbers' texts. Packages not found are noted in MISSING (the build stops with the
    message)."""
    info = load_build_info('ros', 'codec')
    try:
        include_dirs, library_dirs, libraries = info.locate()
    except LookupError as exc:
        MISSING.append(str(exc))
        include_dirs, library_dirs, libraries = [], [], []
    eigen = load_build_info().eigen_include()   # the markers' projections: an SVD (missing:
    include_dirs = [*include_dirs, *filter(None, [eigen])]     # noted by core_extension)
    return pybind11_extension(
        f'{PACKAGE}.ros._codec', [os.path.relpath(s) for s in info.sources()],
        include_dirs=include_dirs, cxx_std=17,
        extra_compile_args=['-O2', '-g0', '-ffp-contract=off'],
        library_dirs=library_dirs, libraries=libraries,
        extra_link_args=info.link_args(library_dirs))


class BuildExt(build_ext):
    """build_ext that stops first, with one line per missing build dependency."""

    def run(self):
        if MISSING:
            sys.exit('\n'.join(MISSING))
        super().run()


EXTENSIONS = [core_extension(), codec_extension()]
for problem in MISSING:     # also visible while colcon (or pip) only reads the metadata
    print(f'{problem} (needed to build the compiled extensions)', file=sys.stderr)


setup(
    name=PACKAGE,
    version='0.2.0',
    packages=find_packages(exclude=['test', 'test.*']),
    ext_modules=EXTENSIONS,
    cmdclass={'build_ext': BuildExt},
    package_data={PACKAGE: ['model/core/include/uwarm_manip/*.hpp', 'model/_core.pyi']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        *share_tree('config'),
        *share_tree('bags'),
        *share_tree('launch'),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='uwarm_manip developers',
    maintainer_email='uwarm-manip@example.com',
    description='Dynamic manipulability of underwater robot arms, live and from bags.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'uwarm-manip = uwarm_manip.apps.cli:main',
            'manipulability_monitor = uwarm_manip.ros.node:main',
        ],
    },
)
