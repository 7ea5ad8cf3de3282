"""The code keeps its habits: ruff (pycodestyle, pyflakes, bugbear, pyupgrade, simplify,
return, isort, and pathlib in the package; pyproject.toml says which rules and why) over the
package, tests, scripts, benches, launch files and setup.py, and mypy over the package (strict
on description/, files/, model/, inputs/; the bodies of unannotated functions checked
elsewhere). Both are pinned in requirements-test.txt and run from this Python."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(*argv):
    return subprocess.run([sys.executable, '-m', *argv], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


def test_ruff_finds_nothing():
    pytest.importorskip('ruff', reason='ruff is installed by requirements-test.txt')
    result = _run('ruff', 'check', '--no-cache', 'uwarm_manip', 'test', 'scripts', 'bench',
                  'launch', 'setup.py')
    assert result.returncode == 0, result.stdout + result.stderr


def test_mypy_finds_nothing():
    pytest.importorskip('mypy', reason='mypy is installed by requirements-test.txt')
    result = _run('mypy', '--no-incremental', '--cache-dir', os.devnull)
    assert result.returncode == 0, result.stdout + result.stderr
