"""setup.py without pybind11: the metadata read colcon's package discovery does still works
(distutils' run_setup, which swallows a sys.exit message) and names what is missing on stderr;
the build then stops with that line before compiling. With only the system's pybind11 headers
(Debian's pybind11-dev has no Python module) the extension is set up from them."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MISSING = 'uwarm_manip: pybind11 not found: install pybind11-dev (rosdep key pybind11-dev)'
# What colcon-python-setup-py runs in a separate interpreter to read a package's setup.py
# (package_identification/python_setup_py.py, _get_setup_information), in short.
METADATA_READ = ("from distutils.core import run_setup; "
                 "d = run_setup('setup.py', script_args=('--dry-run',), stop_after='config'); "
                 "print(d.get_name(), d.get_version())")


@pytest.fixture
def without_pybind11(tmp_path):
    """An environment in which `import pybind11` fails and no system headers are named."""
    if any(os.path.isfile(os.path.join(d, 'pybind11', 'pybind11.h'))
           for d in ('/usr/include', '/usr/local/include')):
        pytest.skip('the system has pybind11 headers: nothing is missing')
    shim = tmp_path / 'shim' / 'pybind11'
    shim.mkdir(parents=True)
    (shim / '__init__.py').write_text("raise ImportError('pybind11 hidden by the test')\n")
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(shim.parent), env.get('PYTHONPATH', '')])
    env.pop('PYBIND11_INCLUDE_DIR', None)
    return env


def run(args, env, tmp_path):
    return subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=120)


def test_the_metadata_read_works_and_names_what_is_missing(without_pybind11, tmp_path):
    process = run(['-c', METADATA_READ], without_pybind11, tmp_path)
    assert process.returncode == 0, process.stderr
    assert process.stdout.split() == ['uwarm_manip', '0.2.0']
    assert MISSING in process.stderr


def test_the_build_stops_with_one_line_before_compiling(without_pybind11, tmp_path):
    build = tmp_path / 'build'
    process = run(['setup.py', '-q', 'build_ext', '-b', str(build), '-t', str(build)],
                  without_pybind11, tmp_path)
    assert process.returncode == 1
    assert process.stderr.strip().splitlines()[-1].startswith(MISSING), process.stderr
    assert 'Traceback' not in process.stderr and not list(build.rglob('*.o'))


def test_system_headers_alone_set_the_extension_up_with_pybind11s_flags(without_pybind11,
                                                                      tmp_path):
    pybind11 = pytest.importorskip('pybind11')     # its headers stand in for the system's
    env = dict(without_pybind11, PYBIND11_INCLUDE_DIR=pybind11.get_include())
    read = METADATA_READ.replace('print(d.get_name(), d.get_version())',
                                 "e = next(x for x in d.ext_modules if x.name.endswith('._core')); "
                                 'print(e.name); print(*e.include_dirs); '
                                 'print(*e.extra_compile_args)')
    process = run(['-c', read], env, tmp_path)
    assert process.returncode == 0, process.stderr
    name, include_dirs, flags = process.stdout.splitlines()
    assert name == 'uwarm_manip.model._core'
    assert pybind11.get_include() in include_dirs.split()
    assert {'-std=c++17', '-fvisibility=hidden'} <= set(flags.split())
    assert MISSING not in process.stderr


def test_headers_older_than_the_core_needs_stop_the_build(without_pybind11, tmp_path):
    # Debian bookworm's pybind11-dev 2.10.3 builds a core whose ellipsoid axes are not unit
    # vectors (checked once by hand): such headers are refused, naming the version and the fix
    old = tmp_path / 'include' / 'pybind11'
    (old / 'detail').mkdir(parents=True)
    (old / 'pybind11.h').write_text('')
    (old / 'detail' / 'common.h').write_text('#define PYBIND11_VERSION_MAJOR 2\n'
                                             '#define PYBIND11_VERSION_MINOR 10\n'
                                             '#define PYBIND11_VERSION_PATCH 3\n')
    env = dict(without_pybind11, PYBIND11_INCLUDE_DIR=str(old.parent))
    build = tmp_path / 'build'
    process = run(['setup.py', '-q', 'build_ext', '-b', str(build), '-t', str(build)], env,
                  tmp_path)
    assert process.returncode == 1
    assert process.stderr.strip().splitlines()[-1] == (
        f'uwarm_manip: pybind11 2.10 (headers in {old.parent}) is older than the 3.0 the core '
        f'needs: pip install pybind11==3.1.0 (requirements-build.txt), or set '
        f'PYBIND11_INCLUDE_DIR')
    assert not list(build.rglob('*.o'))
