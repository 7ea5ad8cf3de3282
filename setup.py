"""ament_python build of uwarm_manip (also installable with pip for a plain venv), with its
compiled evaluation core: a C++17 extension (Eigen 3.4, pybind11), `uwarm_manip.model._core`.

Eigen and pybind11 are build dependencies only: the system's (Debian libeigen3-dev /
pybind11-dev, rosdep keys eigen / pybind11-dev) when present, else the PyPI wheels cmeel-eigen
and pybind11 (pyproject.toml's [build-system]; `make` installs them from requirements-build.txt).
"""
import importlib.util
import os
import sys
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'uwarm_manip'


def share_tree(folder):
    """data_files entries that install every file below `folder` into share/PACKAGE/folder."""
    entries = {}
    for path in glob(os.path.join(folder, '**', '*'), recursive=True):
        if os.path.isfile(path):
            entries.setdefault(os.path.join('share', PACKAGE, os.path.dirname(path)), []).append(path)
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


def core_extension():
    try:
        from pybind11.setup_helpers import ParallelCompile, Pybind11Extension
    except ImportError:
        sys.exit('uwarm_manip: pybind11 not found: install python3-pybind11 / pybind11-dev '
                 '(rosdep key pybind11-dev) or the PyPI wheel pybind11')
    ParallelCompile('UWARM_BUILD_JOBS', default=0).install()     # 0: every core
    info = load_build_info()
    try:
        include_dirs = info.include_dirs()
    except LookupError as exc:
        sys.exit(str(exc))
    return Pybind11Extension(
        f'{PACKAGE}.model._core', [os.path.relpath(s) for s in info.sources(bindings=True)],
        include_dirs=include_dirs, cxx_std=info.CXX_STD,
        extra_compile_args=info.EXTRA_COMPILE_ARGS)


def codec_extension():
    """The compiled message layer, `uwarm_manip.ros._codec`: the monitor's messages serialized
    by the ROS message packages' generated Fast CDR code, linked from the ROS installation
    ($AMENT_PREFIX_PATH) or the ROS 2 wheels of this Python environment."""
    from pybind11.setup_helpers import Pybind11Extension
    info = load_build_info('ros', 'codec')
    try:
        include_dirs, library_dirs, libraries = info.locate()
    except LookupError as exc:
        sys.exit(str(exc))
    return Pybind11Extension(
        f'{PACKAGE}.ros._codec', [os.path.relpath(s) for s in info.sources()],
        include_dirs=include_dirs, library_dirs=library_dirs, libraries=libraries,
        cxx_std=17, extra_compile_args=['-O2', '-g0', '-ffp-contract=off'],
        extra_link_args=info.link_args(library_dirs))


setup(
    name=PACKAGE,
    version='0.2.0',
    packages=find_packages(exclude=['test', 'test.*']),
    ext_modules=[core_extension(), codec_extension()],
    package_data={PACKAGE: ['model/core/include/uwarm_manip/*.hpp']},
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
