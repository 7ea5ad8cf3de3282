"""Test-session set-up: DDS isolation for every in-process or subprocess ROS node.

A random ROS_DOMAIN_ID (1-100) per session and localhost-only discovery, set before anything
imports rclpy, so concurrent test runs on one machine never see each other's topics."""
import os
import random
import sys

import pytest

os.environ['ROS_DOMAIN_ID'] = str(random.SystemRandom().randint(1, 100))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)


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
