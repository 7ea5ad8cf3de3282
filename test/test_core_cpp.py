"""The compiled core from C++, without Python (README, "Using the core from C++").

- `examples/evaluate_arm.cpp`, built as the README says (the extension's flags, from
  uwarm_manip/model/build_info.py), prints what `evaluate` gives for the bundled paper arm;
- `examples/stress.cpp` (random arms, singular poses, batches over 1 and 2 threads) runs clean
  under AddressSanitizer + UBSan: any report fails;
- the same driver built with counting allocation hooks: no heap allocation in the 999
  single-sample evaluations after the first.

Builds go to build/cpp-test/, one object per source keyed by the compiler, the flags and the
content of the source and of the core's headers, so they cost time only after a change.
Without g++/c++ every test skips; without sanitizer run-time libraries the sanitizer test skips.
"""
import hashlib
import importlib.util
import math
import os
import platform
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from glob import glob

import numpy as np
import oracles
import pytest

from uwarm_manip import evaluate, load_arm

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _source_build_info():
    """The source tree's uwarm_manip/model/build_info.py, loaded by path as setup.py loads it:
    the C++ sources and examples are in the source tree (an install, e.g. colcon's, ships the
    headers only), also when the tests run against an install (test/conftest.py)."""
    path = os.path.join(ROOT, 'uwarm_manip', 'model', 'build_info.py')
    spec = importlib.util.spec_from_file_location('uwarm_manip_source_build_info', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


build_info = _source_build_info()
BUILD = os.path.join(ROOT, 'build', 'cpp-test')
EXAMPLES = os.path.join(build_info.CORE, 'examples')
EXAMPLE = os.path.join(EXAMPLES, 'evaluate_arm.cpp')
STRESS = os.path.join(EXAMPLES, 'stress.cpp')
LINK_FLAGS = ['-pthread']
COMPILER = shutil.which('g++') or shutil.which('c++')
STRESS_ARMS = 60              # under the sanitizers: about a second

pytestmark = [pytest.mark.skipif(COMPILER is None, reason='no C++ compiler (g++ or c++) on PATH'),
              pytest.mark.skipif(build_info.eigen_include() is None,
                                 reason=build_info.EIGEN_MISSING),
              pytest.mark.timeout(1500)]      # a first build on a loaded machine takes minutes


def _digest(*parts):
    digest = hashlib.sha256()
    for part in parts:
        digest.update(part if isinstance(part, bytes) else str(part).encode())
        digest.update(b'\0')
    return digest.hexdigest()[:16]


def _read(path):
    with open(path, 'rb') as handle:
        return handle.read()


def _run(command, **kwargs):
    return subprocess.run(command, capture_output=True, text=True, **kwargs)


def _compiler_id():
    return COMPILER + _run([COMPILER, '--version']).stdout


def _replace(partial, target, stale_pattern):
    """Move a finished build product into place and delete the older builds it supersedes."""
    for stale in glob(stale_pattern):
        if stale != target and not stale.endswith('.partial'):
            os.remove(stale)
    os.replace(partial, target)


def _object(source, flags):
    """build/cpp-test/<source>-<compiler and flags>-<content>.o, compiled when missing."""
    headers = sorted(glob(os.path.join(build_info.CORE, '**', '*.hpp'), recursive=True))
    stem = f'{os.path.basename(source)}-{_digest(_compiler_id(), *flags)}'
    target = os.path.join(BUILD, f'{stem}-{_digest(_read(source), *map(_read, headers))}.o')
    if not os.path.exists(target):
        partial = f'{target}.{os.getpid()}.partial'
        done = _run([COMPILER, *flags, '-c', source, '-o', partial])
        assert done.returncode == 0, f'{source}: {done.stderr[-3000:]}'
        _replace(partial, target, os.path.join(BUILD, f'{stem}-*.o'))
    return target


def _program(name, driver, flags, link_flags=(), driver_flags=()):
    """`driver` (with `driver_flags` too) and the core's sources compiled with `flags` (in
    parallel, cached) and linked into build/cpp-test/<name>-<objects>."""
    os.makedirs(BUILD, exist_ok=True)
    jobs = [(driver, [*flags, *driver_flags])] + [(s, flags) for s in build_info.sources()]
    with ThreadPoolExecutor(os.cpu_count() or 1) as pool:
        objects = list(pool.map(lambda job: _object(*job), jobs))
    target = os.path.join(BUILD, f'{name}-{_digest(*objects, *flags, *link_flags)}')
    if not os.path.exists(target):
        partial = f'{target}.{os.getpid()}.partial'
        done = _run([COMPILER, *flags, *objects, *link_flags, '-o', partial])
        assert done.returncode == 0, f'linking {name}: {done.stderr[-3000:]}'
        _replace(partial, target, os.path.join(BUILD, f'{name}-*'))
    return target


# ---------------------------------------------------------------------------- the example
def _readme_command():
    """The README's build command of the example, as the argument list the compiler gets (a
    shell function stands in for c++ and prints its arguments)."""
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as handle:
        text = handle.read()
    section = text.split('## Using the core from C++', 1)[1].split('\n## ', 1)[0]
    block = re.search(r'```sh\n(.*?)```', section, re.S).group(1)
    lines = [line for line in block.replace('\\\n', ' ').splitlines()
             if line.strip() and not line.lstrip().startswith('./')]
    script = "c++() { printf '%s\\n' \"$@\"; }\n" + '\n'.join(lines).replace(
        '.venv/bin/python', sys.executable)
    done = _run(['bash', '-c', script], cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return [os.path.abspath(os.path.join(ROOT, word)) if word.endswith('.cpp') else word
            for word in done.stdout.splitlines()]


def test_the_readme_builds_the_example_with_the_extension_flags():
    """The README's command is the example, the core's sources (no bindings) and build_info's
    flags: C++17, -O3, NDEBUG, the core's and Eigen's include directories."""
    flags = build_info.compile_flags()
    assert flags[:4] == ['-std=c++17', '-O3', '-g0', '-DNDEBUG']
    assert not any(s.endswith(build_info.BINDINGS) for s in build_info.sources())
    assert len(build_info.sources(bindings=True)) == len(build_info.sources()) + 1
    assert _readme_command() == [*flags, EXAMPLE, *build_info.sources(), *LINK_FLAGS, '-o',
                                 'evaluate_arm']


@pytest.fixture(scope='module')
def example():
    return _program('evaluate_arm', EXAMPLE, build_info.compile_flags(), LINK_FLAGS)


def _printed_fields(program, state):
    done = _run([program, *(repr(float(v)) for v in state)], timeout=60)
    assert done.returncode == 0, done.stderr
    fields = {}
    for line in done.stdout.splitlines():
        name, values = line.split(':')
        fields[name] = np.array(values.split(), dtype=float)
    return fields


@pytest.mark.parametrize('state', [
    (0.3, 1.1, 0.7, -0.4),
    (-0.6, 0.6, 0.0, 0.0),        # still: max_deceleration undefined (NaN)
    (2.5, -1.9, -1.5, 1.5),
    (0.4, 1e-7, 0.7, 0.7),        # near the stretched singularity
])
def test_the_cpp_example_prints_what_evaluate_gives(example, state):
    """Every printed field equals the Python evaluation of config/arms/paper_2link.yaml to 1e-12
    of the field's largest magnitude (measured: identical, the same code on the same numbers),
    NaN where it is NaN."""
    fields = _printed_fields(example, state)
    assert len(fields) >= 15
    result = evaluate(load_arm(oracles.arm_path('paper_2link.yaml')), state[:2], state[2:])
    for name, printed in fields.items():
        offset, shape = result.fields[name]
        expected = result.values[offset:offset + math.prod(shape)]
        assert printed.shape == expected.shape, name
        assert np.array_equal(np.isnan(printed), np.isnan(expected)), name
        finite = ~np.isnan(expected)
        scale = np.abs(expected[finite]).max(initial=0.0)
        assert np.all(np.abs(printed[finite] - expected[finite]) <= 1e-12 * scale), name
    if state[2:] == (0.0, 0.0):
        assert np.isnan(fields['water/capability/max_deceleration']).all()


def test_the_cpp_example_reports_bad_usage(example):
    done = _run([example, '0.1'], timeout=60)
    assert done.returncode == 2 and done.stderr.startswith('usage:')


# ---------------------------------------------------------------------------- sanitizers
CANARY = r'''
#include <cstring>
int main(int argc, char** argv) {
  if (std::strcmp(argv[1], "address") == 0) {
    int* p = new int[4];
    delete[] p;
    return p[argc];                             // read after free
  }
  int x = 2147483647;
  x += argc - 1;                                // signed overflow
  return x == 0;
}
'''


@pytest.fixture(scope='module')
def sanitizer_flags():
    """build_info's sanitizer flags, once they are shown to work here: a canary program with a
    use after free and a signed overflow must be reported by each sanitizer."""
    flags = build_info.compile_flags() + build_info.SANITIZE_FLAGS
    os.makedirs(BUILD, exist_ok=True)
    source = os.path.join(BUILD, 'canary.cpp')
    with open(source, 'w', encoding='utf-8') as handle:
        handle.write(CANARY)
    canary = os.path.join(BUILD, f'canary-{os.getpid()}.partial')
    done = _run([COMPILER, *flags, source, '-o', canary])
    if done.returncode != 0:
        pytest.skip(f'{COMPILER} cannot build with {" ".join(build_info.SANITIZE_FLAGS)}: '
                    f'{done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "?"}')
    try:
        for kind, report in (('address', 'AddressSanitizer: heap-use-after-free'),
                             ('undefined', 'runtime error: signed integer overflow')):
            run = _run([canary, kind], timeout=60)
            assert run.returncode != 0 and report in run.stderr, (kind, run.stderr[-2000:])
    finally:
        os.remove(canary)
    return flags


def test_stress_driver_is_clean_under_address_and_undefined_behaviour_sanitizers(
        sanitizer_flags):
    driver = _program('stress-sanitized', STRESS, sanitizer_flags, LINK_FLAGS)
    env = dict(os.environ, ASAN_OPTIONS='detect_leaks=1', UBSAN_OPTIONS='print_stacktrace=1')
    done = _run([driver, str(STRESS_ARMS)], env=env, timeout=600)
    assert 'Sanitizer' not in done.stderr and 'runtime error' not in done.stderr, done.stderr
    assert done.returncode == 0, done.stdout + done.stderr
    summary = re.fullmatch(rf'{STRESS_ARMS} arms \((\d+) with fewer joints than task rows\), '
                           r'(\d+) samples \((\d+) with a singular J\), 0 failures\n', done.stdout)
    assert summary, done.stdout
    wide, samples, singular = map(int, summary.groups())
    assert wide > 0 and 0 < singular < samples      # the cases the driver means to cover


# ---------------------------------------------------------------------------- allocations
@pytest.mark.skipif(platform.libc_ver()[0] != 'glibc',
                    reason='the malloc hooks forward to glibc\'s __libc_* functions')
def test_single_sample_evaluation_allocates_nothing():
    """The driver's hooks count every operator new and malloc-family call (and must count a
    deliberate vector, Eigen vector and malloc, or zero would prove nothing); six random arms,
    both drag models, moving bases: 0 allocations in evaluations 2 to 1000."""
    driver = _program('stress-counting', STRESS, build_info.compile_flags(), LINK_FLAGS,
                      driver_flags=['-DUWARM_COUNT_ALLOCATIONS'])
    done = _run([driver], timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    counts = re.findall(r'^arm \d+ \(n \d+, m \d+\): (\d+) allocations in evaluations 2 to 1000$',
                        done.stdout, re.M)
    assert len(counts) == 6 and all(c == '0' for c in counts), done.stdout
