"""Test-session set-up: which uwarm_manip the tests run against, and DDS isolation.

The package under test: a uwarm_manip on PYTHONPATH other than this source tree — what
`colcon test` sets up from the workspace's install, with the core colcon compiled — else this
source tree (a venv's editable install, or PYTHONPATH=<clone>, with the core built in place).
The source tree is put first or taken off sys.path accordingly (`python -m pytest`, which
colcon runs in the source folder, puts it first), and PYTHONPATH (and PYTHONSAFEPATH, for a
`python -m` started in the source folder) is set the same way for the tests' subprocesses.
The pytest header names the choice.

A random ROS_DOMAIN_ID (1-100) per session and localhost-only discovery, set before anything
imports rclpy, so concurrent test runs on one machine never see each other's topics."""
import importlib.machinery
import os
import random
import sys

import pytest

os.environ['ROS_DOMAIN_ID'] = str(random.SystemRandom().randint(1, 100))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _same(path, other):
    return os.path.realpath(path or os.curdir) == os.path.realpath(other)


def installed_package_dir():
    """The folder of the first uwarm_manip on PYTHONPATH outside this source tree, or None."""
    entries = [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep)
               if p and not _same(p, ROOT)]
    spec = importlib.machinery.PathFinder.find_spec('uwarm_manip', entries)
    if spec is None or not spec.submodule_search_locations:
        return None
    return os.path.dirname(list(spec.submodule_search_locations)[0])


INSTALLED = installed_package_dir()
if INSTALLED is None:
    PACKAGE_PATH = ROOT
    if ROOT not in sys.path:
        sys.path.insert(0, ROOT)
else:
    PACKAGE_PATH = INSTALLED
    sys.path[:] = [p for p in sys.path if not _same(p, ROOT)]
    # and not first in subprocesses started as `python -m uwarm_manip...` with cwd=ROOT
    os.environ['PYTHONSAFEPATH'] = '1'
    if 'uwarm_manip' in sys.modules:        # imported from the source tree before this ran
        raise RuntimeError(f'uwarm_manip was imported from {sys.modules["uwarm_manip"].__file__} '
                           f'before test/conftest.py chose {INSTALLED}')
os.environ['PYTHONPATH'] = os.pathsep.join(
    [PACKAGE_PATH] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep)
                      if p and not _same(p, PACKAGE_PATH) and not _same(p, ROOT)])


def pytest_report_header(config):
    where = 'installed' if INSTALLED else 'source tree'
    return f'uwarm_manip under test: {PACKAGE_PATH} ({where})'


# ---------------------------------------------------------------- no silent skips under `make test`
# The strongest checks skip when their extras are missing (Pinocchio, the compiler and
# sanitizers, ruff and mypy, Chromium). `make test` (and so CI) installs every one of them and
# sets UWARM_NO_SKIPS=1: there a skip means a broken set-up and is reported as a failure. A test
# whose skip depends on the machine rather than on the project's set-up says so with
# @pytest.mark.may_skip (e.g. `chattr +i` on a file system that has no immutable flag).
NO_SKIPS = os.environ.get('UWARM_NO_SKIPS') == '1'


def pytest_configure(config):
    config.addinivalue_line('markers', 'may_skip: a skip that depends on the machine, allowed '
                                       'even under UWARM_NO_SKIPS=1')


def _as_failure(report, what):
    reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
    report.outcome = 'failed'
    report.longrepr = (f'{what} skipped under UWARM_NO_SKIPS=1 (make test installs every test '
                       f'dependency): {reason}')


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if NO_SKIPS and report.skipped and not hasattr(report, 'wasxfail') \
            and item.get_closest_marker('may_skip') is None:
        _as_failure(report, item.nodeid)


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    report = outcome.get_result()
    if NO_SKIPS and report.skipped:
        _as_failure(report, collector.nodeid)


@pytest.fixture(scope='module')
def scheduler(request):
    """The address of a local Dask cluster of one-thread worker processes for the review tests
    of one module: `DASK_WORKERS` of them where the module sets it, else one."""
    from dask.distributed import LocalCluster
    workers = getattr(request.module, 'DASK_WORKERS', 1)
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=':0', silence_logs=50) as cluster:
        yield cluster.scheduler_address
