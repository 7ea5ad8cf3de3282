"""ament_python build of uwarm_manip (also installable with pip for a plain venv), with its
compiled evaluation core: a C++17 extension (Eigen 3.4, pybind11), `uwarm_manip.model._core`.

Eigen and pybind11 are build dependencies only: the system's (Debian libeigen3-dev /
pybind11-dev, rosdep keys eigen / pybind11-dev) when present, else the PyPI wheels cmeel-eigen
and pybind11 (pyproject.toml's [build-system]; `make` installs them from requirements-build.txt).
"""
import os
import sys
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'uwarm_manip'
CORE = os.path.join(PACKAGE, 'model', 'core')
EIGEN_SIGNATURE = os.path.join('Eigen', 'Core')


def share_tree(folder):
    """data_files entries that install every file below `folder` into share/PACKAGE/folder."""
    entries = {}
    for path in glob(os.path.join(folder, '**', '*'), recursive=True):
        if os.path.isfile(path):
            entries.setdefault(os.path.join('share', PACKAGE, os.path.dirname(path)), []).append(path)
    return sorted(entries.items())


def eigen_include():
    """Eigen's include directory: the system's, else the cmeel-eigen wheel's (found through
    sys.path, not sysconfig: under colcon sysconfig points at the install prefix)."""
    candidates = [os.environ.get('EIGEN3_INCLUDE_DIR', ''), '/usr/include/eigen3',
                  '/usr/local/include/eigen3']
    candidates += [os.path.join(p, 'cmeel.prefix', 'include', 'eigen3') for p in sys.path]
    for candidate in candidates:
        if candidate and os.path.isfile(os.path.join(candidate, EIGEN_SIGNATURE)):
            return candidate
    sys.exit('uwarm_manip: Eigen 3.4 headers not found: install libeigen3-dev (rosdep key '
             'eigen) or the PyPI wheel cmeel-eigen, or set EIGEN3_INCLUDE_DIR')


def core_extension():
    try:
        from pybind11.setup_helpers import ParallelCompile, Pybind11Extension
    except ImportError:
        sys.exit('uwarm_manip: pybind11 not found: install python3-pybind11 / pybind11-dev '
                 '(rosdep key pybind11-dev) or the PyPI wheel pybind11')
    ParallelCompile('UWARM_BUILD_JOBS', default=0).install()     # 0: every core
    return Pybind11Extension(
        f'{PACKAGE}.model._core', sorted(glob(os.path.join(CORE, 'src', '*.cpp'))),
        include_dirs=[os.path.join(CORE, 'include'), eigen_include()],
        cxx_std=17, extra_compile_args=['-O3', '-g0'])


setup(
    name=PACKAGE,
    version='0.2.0',
    packages=find_packages(exclude=['test', 'test.*']),
    ext_modules=[core_extension()],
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
