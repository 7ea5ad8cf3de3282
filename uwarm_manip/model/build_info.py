"""How the compiled core is built: its sources, the Eigen headers and the compiler flags, in one
place for setup.py (the Python extension), the Makefile (`make sanitize`) and the C++ tests.

Plain standard library, no package imports: setup.py loads this file by path before anything is
built. `python3 uwarm_manip/model/build_info.py --cflags | --sources | --sanitize`
prints what a C++ user (or the Makefile) passes to the compiler:

    c++ $(python3 uwarm_manip/model/build_info.py --cflags) my_node.cpp \\
        $(python3 uwarm_manip/model/build_info.py --sources) -o my_node
"""
import argparse
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

# Paths as text: setup.py, the Makefile and the C++ tests take them as strings.
CORE = str(Path(__file__).absolute().parent / 'core')
INCLUDE = str(Path(CORE, 'include'))
BINDINGS = 'bindings.cpp'                # the pybind11 module; everything else is plain C++
EIGEN_SIGNATURE = Path('Eigen', 'Core')
EIGEN_MISSING = ('uwarm_manip: Eigen 3.4 headers not found: install libeigen3-dev (rosdep key '
                 'eigen) or the PyPI wheel cmeel-eigen, or set EIGEN3_INCLUDE_DIR')
CXX_STD = 17
# setup.py's extra_compile_args (Pybind11Extension adds -std=c++17, Python's own CFLAGS -DNDEBUG).
EXTRA_COMPILE_ARGS = ['-O3', '-g0']
# Appended to compile_flags() for the AddressSanitizer / UBSan build (`make sanitize`, the C++
# tests): -O1 as ASan advises, debug information, the first report ends the run, and Eigen's
# own assertions back on (-UNDEBUG): its index checks see what ASan cannot, a coefficient
# beyond a matrix's size but inside its fixed-capacity storage.
SANITIZE_FLAGS = ['-O1', '-g', '-fno-omit-frame-pointer', '-fsanitize=address,undefined',
                  '-fno-sanitize-recover=all', '-UNDEBUG']


def eigen_include() -> str | None:
    """Eigen's include directory: $EIGEN3_INCLUDE_DIR, the system's, else the cmeel-eigen
    wheel's (found through sys.path, not sysconfig: under colcon sysconfig points at the
    install prefix); None when there is none."""
    candidates = [os.environ.get('EIGEN3_INCLUDE_DIR', ''), '/usr/include/eigen3',
                  '/usr/local/include/eigen3']
    candidates += [str(Path(p, 'cmeel.prefix', 'include', 'eigen3')) for p in sys.path]
    for candidate in candidates:
        if candidate and Path(candidate, EIGEN_SIGNATURE).is_file():
            return candidate
    return None


def sources(bindings: bool = False) -> list[str]:
    """The core's translation units (absolute paths, sorted); the pybind11 bindings only when
    asked (setup.py's extension)."""
    found = sorted(Path(CORE, 'src').glob('*.cpp'))
    return [str(s) for s in found if bindings or s.name != BINDINGS]


def include_dirs() -> list[str]:
    """The public header's directory and Eigen's; LookupError when Eigen is missing."""
    eigen = eigen_include()
    if eigen is None:
        raise LookupError(EIGEN_MISSING)
    return [INCLUDE, eigen]


def compile_flags() -> list[str]:
    """Flags of a standalone C++ build with the extension's code generation: C++17, -O3,
    NDEBUG, the include directories."""
    return [f'-std=c++{CXX_STD}', *EXTRA_COMPILE_ARGS, '-DNDEBUG',
            *(f'-I{d}' for d in include_dirs())]


def _sanitize_flags() -> list[str]:
    return SANITIZE_FLAGS


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or '').split('\n\n')[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument('--cflags', dest='what', action='store_const', const=compile_flags,
                      help='compiler flags (standard, optimisation, include directories)')
    what.add_argument('--sources', dest='what', action='store_const', const=sources,
                      help="the core's C++ sources, without the Python bindings")
    what.add_argument('--sanitize', dest='what', action='store_const',
                      const=_sanitize_flags,
                      help='flags to append to --cflags for the AddressSanitizer/UBSan build')
    try:
        chosen: Callable[[], list[str]] = parser.parse_args(argv).what
        words = chosen()
    except LookupError as exc:
        sys.exit(str(exc))
    print(' '.join(words))


if __name__ == '__main__':
    main()
